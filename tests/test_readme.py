"""``cgalab demo`` prints the thesis's worked examples, as the README says (its examples: tests/test_docs.py)."""

import contextlib
import io
import pathlib

README = pathlib.Path(__file__).resolve().parents[1] / "README.md"


def test_demo_prints_the_worked_examples():
    from cgalab.cli import main

    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(["demo"]) == 0
    text = out.getvalue()
    assert "T S ~T = 4e1 + 7einf + e0" in text
    assert "a sphere of radius 1.41421 at [4.0, 0.0, 0.0]" in text
    assert "circle, centre [0.5, 0.0, 0.0], radius 0.866025" in text
    assert "P(0.5, sqrt(3)/2, 0) | Z = 0 " in text
    assert "[0.5, -0.866025, 0.0]" in text and "[0.5, 0.866025, 0.0]" in text
