"""The Python examples of the documentation, run as written: every ``python`` block of
README.md and docs/*.md, the blocks of one page in order in one namespace, in a fresh
directory. A block preceded by ``<!-- not run: REASON -->`` is skipped.

After a page's blocks ran, each number of its prose followed by
``<!-- check python: FILE KEY [×FACTOR] [±TOL] [≤] -->`` is compared with the value KEY (a
dotted path) of the JSON file FILE that the blocks wrote, to the precision the number is
written with: the Python blocks' form of the ``check:`` markers that tests/docs.rs evaluates
for the shell blocks, with the same fields."""

import json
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

CHECK = re.compile(r"<!-- check python: (.*?) -->")
NUMBER = re.compile(r"(?<![\w.])[-+−]?\d+(?:[ ,]\d{3}(?!\d))*(?:\.\d+)?(?:e[-+−]?\d+)?")


def checks(text):
    """(line, number as written, marker fields) of each checked number outside code blocks."""
    out, fenced = [], False
    for n, line in enumerate(text.splitlines(), 1):
        if line.lstrip().startswith("```"):
            fenced = not fenced
        if fenced:
            continue
        start = 0
        for m in CHECK.finditer(line):
            numbers = NUMBER.findall(line[start : m.start()])
            out.append((n, numbers[-1] if numbers else None, m.group(1).split()))
            start = m.end()
    return out


def written_value(w):
    """The value of a number as written and half a unit of its last digit."""
    s = w.replace("−", "-").replace(",", "").replace(" ", "")
    mantissa, _, exponent = s.partition("e")
    decimals = len(mantissa.partition(".")[2])
    return float(s), 0.5 * 10.0 ** (int(exponent or 0) - decimals)


def json_value(v, key):
    """The number at the dotted path ``key`` (list indices, ``len`` for a length)."""
    for part in key.split("."):
        if isinstance(v, list):
            v = len(v) if part == "len" else v[int(part)]
        else:
            v = v[part]
    return float(v)


def check_numbers(name, text):
    """One message per checked number of the page that the files in the current directory
    do not give."""
    failures = []
    for line, written, fields in checks(text):
        if written is None:
            failures.append(f"{name}:{line}: no number before the marker")
            continue
        file, *rest = fields
        factor, tol, at_most, key = 1.0, None, False, []
        for w in rest:
            if w == "≤":
                at_most = True
            elif w.startswith("×"):
                factor = float(w[1:])
            elif w.startswith("±") and w.endswith("%"):
                tol = ("relative", float(w[1:-1]) / 100)
            elif w.startswith("±"):
                tol = ("absolute", float(w[1:]))
            else:
                key.append(w)
        stated, half = written_value(written)
        try:
            value = factor * json_value(json.loads(pathlib.Path(file).read_text()), " ".join(key))
        except (OSError, KeyError, IndexError, ValueError, TypeError) as e:
            failures.append(f"{name}:{line}: {file} {' '.join(key)}: {e!r}")
            continue
        allowed = half if tol is None else tol[1] * abs(stated) if tol[0] == "relative" else tol[1]
        if not (value <= stated if at_most else abs(value - stated) <= allowed * (1 + 1e-9)):
            failures.append(f"{name}:{line}: says {written}, {file} {' '.join(key)} gives {value}")
    return failures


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
    failures = check_numbers(page.name, page.read_text())
    assert not failures, "\n".join(failures)


def test_a_broken_block_fails(tmp_path):
    page = "```python\nimport muav\nmuav.Scenario.builtin('no-such-scenario')\n```\n"
    ((line, code, reason),) = python_blocks(page)
    assert (line, reason) == (1, None)
    with pytest.raises(ValueError):
        exec(compile(code, "page.md:1", "exec"), {})


def test_a_drifted_number_fails(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    pathlib.Path("r.json").write_text(json.dumps({"returns": [-30.04, -101.93], "steps": 1000}))
    page = """\
The hover returns −30.0 <!-- check python: r.json returns.0 --> in
1 000 <!-- check python: r.json steps --> steps, to 1 %: −30 <!-- check python: r.json returns.0 ±1% -->;
drifted: −100.9 <!-- check python: r.json returns.1 -->, a key it lacks
1 <!-- check python: r.json no_such_key -->, a bound −101.9 <!-- check python: r.json returns.1 ≤ -->.
"""
    failures = check_numbers("page.md", page)
    assert [int(f.split(":")[1]) for f in failures] == [3, 4], failures
    assert written_value("−14.5761") == (-14.5761, 0.5e-4)
    assert written_value("1.1e-4")[1] == 0.5e-5
