"""The README's example runs and prints what its comments say."""

import contextlib
import io
import pathlib
import re

README = pathlib.Path(__file__).resolve().parents[1] / "README.md"


def test_readme_example_runs():
    code = "\n".join(re.findall(r"```python\n(.*?)```", README.read_text(), re.S))
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(code, str(README), "exec"), {})  # noqa: S102 - our own README
    first, second, third, fourth, forms, fifth, sixth, seventh, eighth, ninth = out.getvalue().splitlines()
    assert first == "4e1 + 7einf + e0"
    assert second.startswith("(1000000,)")
    assert third.startswith("circle [0.  0.  0.5] 0.866")
    assert fourth == "[1. 1. 0.]"
    assert forms == "direct line point_pair"
    assert fifth == "sphere [-0.5  0.5 -0.5] 2.75"
    assert sixth == "{'additions': 7, 'multiplications': 8}"
    assert seventh == "-0.28e1 - 0.96e3"
    assert eighth == "[('s', 'e1 - 1.5einf + e0')]"
    assert ninth == "sphere 2.0"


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
