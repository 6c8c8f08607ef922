"""Shared fixtures: the repository's test meshes and the built CLI binary."""

import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
MESHES = ROOT / "tests" / "data" / "meshes"


def cli_binary() -> pathlib.Path:
    env = os.environ.get("MESHFILTER_BIN")
    if env:
        return pathlib.Path(env)
    for profile in ("release", "debug"):
        p = ROOT / "target" / profile / "meshfilter"
        if p.exists():
            return p
    raise RuntimeError("build the CLI first (cargo build) or set MESHFILTER_BIN")


@pytest.fixture(scope="session")
def cli():
    binary = cli_binary()

    def run(*args: str) -> subprocess.CompletedProcess:
        return subprocess.run([str(binary), "-q", *map(str, args)], capture_output=True, text=True)

    return run


def model_paths():
    return sorted(p for p in (MESHES / "models").iterdir() if p.suffix in (".obj", ".off", ".ply", ".stl"))
