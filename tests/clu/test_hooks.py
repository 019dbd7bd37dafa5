"""The interpreter's hooks for the built-ins (issue 18): DefVarsN3 after DefVarsE3, SetMode with a draw mode,
compiling a scene that draws E3 values."""

from __future__ import annotations

from cgalab import clu
from cgalab.algebra import CGA


def test_def_vars_n3_switches_the_names_back_to_cga():
    got = dict(clu.run("DefVarsE3(); DefVarsN3(); ?x = e1; ?y = einf;").values)
    assert got["x"].algebra is CGA and got["y"].algebra is CGA
