"""The guide's examples are true: every ```python block of the README and of docs/*.md runs.

Each README block runs alone, in a namespace of its own (a newcomer copies one block). A page of docs/ runs its
blocks in order in one namespace (a page reads as one session). A line ``print(...)  # -> text`` must print
exactly ``text``. A block whose first line is ``# not run: <why>`` is shown, not run (a cluster's set-up, say).
(``make docs`` builds the site with warnings as errors; ``make test`` builds it first.)
"""

from __future__ import annotations

import contextlib
import io
import pathlib
import re

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
PAGES = sorted((ROOT / "docs").glob("*.md"))
BLOCK = re.compile(r"^```python\n(.*?)^```", re.S | re.M)
PROMISE = re.compile(r"#\s*->\s?(.*)$")


def blocks(path: pathlib.Path) -> list[str]:
    return BLOCK.findall(path.read_text(encoding="utf-8"))


def promises(code: str) -> list[str]:
    """What the block says it prints, in order (``# -> text`` at the end of a line)."""
    return [m.group(1).rstrip() for line in code.splitlines() if (m := PROMISE.search(line))]


def run(code: str, namespace: dict, where: str) -> list[str]:
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(code, where, "exec"), namespace)  # noqa: S102 (our own documentation)
    return out.getvalue().splitlines()


def check(code: str, namespace: dict, where: str) -> None:
    if code.startswith("# not run:"):
        return
    printed = run(code, namespace, where)
    expected = promises(code)
    assert len(printed) >= len(expected), f"{where}: printed {printed}, promised {expected}"
    # a block prints its promised lines in order (lines without a promise may print in between)
    position = 0
    for line in expected:
        while position < len(printed) and printed[position].rstrip() != line:
            position += 1
        assert position < len(printed), f"{where}: {line!r} was promised, printed {printed}"
        position += 1


def test_readme_has_three_examples_and_each_runs_alone():
    readme = blocks(ROOT / "README.md")
    assert len(readme) == 3
    for k, code in enumerate(readme):
        assert promises(code), f"README block {k + 1} promises no output"
        check(code, {}, f"README.md, block {k + 1}")


@pytest.mark.parametrize("page", PAGES, ids=[p.name for p in PAGES])
def test_a_guide_page_runs_as_written(page):
    found = blocks(page)
    if not found:
        pytest.skip(f"{page.name} has no Python examples")
    namespace: dict = {}
    for k, code in enumerate(found):
        check(code, namespace, f"{page.name}, block {k + 1}")


def test_the_promise_checker_catches_a_wrong_line():
    with pytest.raises(AssertionError, match="promised"):
        check("print(1 + 1)  # -> 3\n", {}, "example")
    check("print(1 + 1)  # -> 2\nprint('x')\n", {}, "example")
