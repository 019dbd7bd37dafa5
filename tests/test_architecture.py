"""The layering of the package and the promise that importing it is cheap."""

from __future__ import annotations

import ast
import pathlib
import re
import subprocess
import sys

import pytest

SRC = pathlib.Path(__file__).resolve().parents[1] / "src" / "cgalab"
# Each layer may import only the layers listed for it (and itself). errors and files (atomic writes) are shared
# by all.
SHARED = {"errors", "files"}
ALLOWED = {
    "errors": set(),
    "files": set(),
    "algebra": SHARED,
    "cga": SHARED | {"algebra", "compiler"},
    "fit": SHARED | {"algebra", "cga", "compiler"},
    "kinematics": SHARED | {"algebra", "cga", "compiler"},
    "compiler": SHARED | {"algebra"},
    "clu": SHARED | {"algebra", "cga", "compiler"},
    "viewer": SHARED | {"algebra", "cga", "compiler", "clu"},
}


def layer_of(path: pathlib.Path) -> str:
    relative = path.relative_to(SRC)
    return relative.parts[0].removesuffix(".py")


def imported_layers(path: pathlib.Path) -> set[str]:
    tree = ast.parse(path.read_text())
    found = set()
    for node in ast.walk(tree):
        names = []
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [node.module]
        for name in names:
            parts = name.split(".")
            if parts[0] == "cgalab" and len(parts) > 1:
                found.add(parts[1])
    return found


@pytest.mark.parametrize("path", sorted(SRC.rglob("*.py")), ids=lambda p: str(p.relative_to(SRC)))
def test_layers_import_only_downwards(path):
    layer = layer_of(path)
    if layer not in ALLOWED:
        return  # top-level modules (cli, __init__, __main__) may import anything
    illegal = imported_layers(path) - ALLOWED[layer] - {layer}
    assert not illegal, f"{path.relative_to(SRC)} ({layer}) imports {sorted(illegal)}"


def test_import_is_cheap_and_builds_nothing():
    code = (
        "import time; t = time.perf_counter(); import cgalab; dt = time.perf_counter() - t\n"
        "from cgalab.algebra import CGA, G3, P3\n"
        "assert not CGA.bilinear_kernels and not CGA._tables and not G3._tables and not P3._tables\n"
        "import sys; assert 'clifford' not in sys.modules and 'scipy' not in sys.modules\n"
        "print(dt)"
    )
    seconds = float(subprocess.run([sys.executable, "-c", code], check=True, capture_output=True,
                                   text=True).stdout)
    assert seconds < 1.0  # numpy dominates; cgalab itself adds a few milliseconds


# The idioms that answered "is this value symbolic?" before cgalab.algebra.numeric.is_symbolic (issue 14); the
# compiler may still test for its own node class where it reads a node's fields.
SYMBOLIC_IDIOMS = re.compile(r"dtype\s*[!=]=\s*object|hasattr\([^)]*[\"']select[\"']\)")
COMPILER_CLASS = re.compile(r"isinstance\([^)]*\bTraced\b")


def test_one_predicate_says_whether_a_value_is_symbolic():
    found = []
    for path in sorted(SRC.rglob("*.py")):
        if path == SRC / "algebra" / "numeric.py":
            continue  # where is_symbolic is defined
        for number, line in enumerate(path.read_text().splitlines(), 1):
            if SYMBOLIC_IDIOMS.search(line) or (layer_of(path) != "compiler" and COMPILER_CLASS.search(line)):
                found.append(f"{path.relative_to(SRC)}:{number}: {line.strip()}")
    assert not found, "use cgalab.algebra.numeric.is_symbolic or checks_apply:\n" + "\n".join(found)
