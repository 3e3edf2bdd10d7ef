"""The Python examples of the documentation, run as written: every ``python`` block of
README.md and docs/*.md, the blocks of one page in order in one namespace, in a fresh
directory. A block preceded by ``<!-- not run: REASON -->`` is skipped."""

import pathlib
import re

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
FENCE = re.compile(r"^```(\S*)[^\n]*\n(.*?)^```", re.M | re.S)


def python_blocks(text):
    """(line, code, not-run reason or None) of each ``python`` block of a page."""
    out = []
    for m in FENCE.finditer(text):
        if m.group(1) != "python":
            continue
        before = [l.strip() for l in text[: m.start()].splitlines() if l.strip()]
        last = before[-1] if before else ""
        reason = None
        if last.startswith("<!-- not run:") and last.endswith("-->"):
            reason = last[len("<!-- not run:") : -len("-->")].strip()
        out.append((text[: m.start()].count("\n") + 1, m.group(2), reason))
    return out


PAGES_WITH_BLOCKS = [p for p in PAGES if python_blocks(p.read_text())]


def test_pages_have_python_blocks():
    assert ROOT / "README.md" in PAGES_WITH_BLOCKS


@pytest.mark.parametrize("page", PAGES_WITH_BLOCKS, ids=lambda p: p.name)
def test_python_blocks_run(page, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    namespace = {"__name__": "__docs__"}
    for line, code, reason in python_blocks(page.read_text()):
        if reason is not None:
            assert reason, f"{page.name}:{line}: 'not run' needs a reason"
            continue
        exec(compile(code, f"{page.name}:{line}", "exec"), namespace)


def test_a_broken_block_fails(tmp_path):
    page = "```python\nimport muav\nmuav.Scenario.builtin('no-such-scenario')\n```\n"
    ((line, code, reason),) = python_blocks(page)
    assert (line, reason) == (1, None)
    with pytest.raises(ValueError):
        exec(compile(code, "page.md:1", "exec"), {})
