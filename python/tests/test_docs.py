"""The examples users paste: every ``sh`` and ``python`` block of the README
and of ``docs/*.md`` runs as printed, in order, in a scratch folder of its
own per page (with the repository's ``tests`` folder beside it, as in a
clone), the CLI on the PATH. A ``text`` block whose info string is
``output`` follows a ``sh`` block and holds lines its output must contain.
A block that is not meant to run (installs, the test command itself, a
server, a cluster) is marked by an HTML comment on the line before it:
``<!-- no-run: why -->``, so that the reason shows in the source."""

import os
import pathlib
import re
import subprocess
import sys

import pytest

from conftest import ROOT, cli_binary

PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
FENCE = re.compile(r"^```(\w*)\s*(.*)$")


def blocks(page: pathlib.Path):
    """Each fenced block: language, info string, text, first line, and
    whether it is marked no-run."""
    lines = page.read_text(encoding="utf-8").splitlines()
    out, i, before = [], 0, ""
    while i < len(lines):
        m = FENCE.match(lines[i])
        if not m:
            if lines[i].strip():
                before = lines[i]
            i += 1
            continue
        j = i + 1
        while not lines[j].startswith("```"):
            j += 1
        out.append({
            "lang": m.group(1),
            "info": m.group(2),
            "text": "\n".join(lines[i + 1:j]),
            "line": i + 1,
            "skip": before.strip().startswith("<!-- no-run"),
        })
        before = lines[j]
        i = j + 1
    return out


def test_the_reader_finds_blocks_and_marks():
    page = ROOT / "target" / "docs-reader-check.md"
    page.parent.mkdir(exist_ok=True)
    page.write_text("a\n\n<!-- no-run: x -->\n```sh\nexit 1\n```\n```python\nprint(1)\n```\n")
    found = blocks(page)
    assert [(b["lang"], b["skip"], b["line"]) for b in found] == [("sh", True, 4), ("python", False, 7)]


def run_page(page: pathlib.Path, folder: pathlib.Path) -> int:
    """Runs the page's blocks in `folder`; the number run."""
    (folder / "tests").symlink_to(ROOT / "tests")
    env = dict(os.environ)
    env["PATH"] = f"{cli_binary().parent}{os.pathsep}{env.get('PATH', '')}"
    ran, last_output = 0, None
    for b in blocks(page):
        where = f"{page.relative_to(ROOT)}:{b['line']}"
        if b["lang"] == "text" and b["info"] == "output":
            assert last_output is not None, f"{where}: an output block after no shell block"
            for line in b["text"].splitlines():
                assert line in last_output, f"{where}: {line!r} not in the output:\n{last_output}"
            continue
        if b["skip"] or b["lang"] not in ("sh", "python"):
            continue
        argv = ["bash", "-euo", "pipefail", "-c", b["text"]] if b["lang"] == "sh" \
            else [sys.executable, "-c", b["text"]]
        r = subprocess.run(argv, cwd=folder, env=env, capture_output=True, text=True, timeout=600)
        assert r.returncode == 0, f"{where} failed ({r.returncode}):\n{b['text']}\n{r.stdout}\n{r.stderr}"
        last_output = r.stdout + r.stderr
        ran += 1
    return ran


@pytest.mark.parametrize("page", PAGES, ids=[p.name for p in PAGES])
def test_every_example_of_the_page_runs_as_printed(page, tmp_path):
    run_page(page, tmp_path)


def test_the_readme_and_the_cli_page_have_examples_that_run():
    counts = {p.name: sum(1 for b in blocks(p) if not b["skip"] and b["lang"] in ("sh", "python"))
              for p in PAGES}
    assert counts["README.md"] >= 3 and counts["cli.md"] >= 8, counts
