"""The package is typed: mypy --strict passes on a user script."""

import pathlib
import shutil
import subprocess
import sys

import pytest


def test_mypy_strict_on_an_example():
    if shutil.which("mypy") is None and subprocess.run([sys.executable, "-m", "mypy", "--version"],
                                                        capture_output=True).returncode != 0:
        pytest.skip("mypy is not installed")
    example = pathlib.Path(__file__).with_name("typing_example.py")
    r = subprocess.run([sys.executable, "-m", "mypy", "--strict", "--no-incremental", str(example)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
