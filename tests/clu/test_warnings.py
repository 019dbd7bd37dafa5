"""A name read before anything is assigned to it is 0, as CLUCalc reads it, and the run says so: a misspelt name
shows up in ``Result.warnings``, on ``cgalab run``'s stderr and in ``--json``."""

from __future__ import annotations

import json

from cgalab import clu
from cgalab.cli import main
from cgalab.clu.interpreter import MAX_WARNINGS


def test_a_name_read_before_it_is_assigned_is_zero_and_warned_about_once():
    result = clu.run("width = 2; ?area = widht * 3; ?again = widht;")
    assert result.prints == [("area", "0"), ("again", "0")]  # CLUCalc: the name became a variable, 0
    assert len(result.warnings) == 1 and "line 1: 'widht' is read before anything is assigned" in result.warnings[0]
    assert clu.run("x = 1; ?y = x;").warnings == []
    assert clu.run("?y = a;", inputs={"a": 2.0}).warnings == []  # an input is assigned


def test_warnings_are_bounded():
    source = "".join(f"?v{k} = w{k};" for k in range(3 * MAX_WARNINGS))
    assert len(clu.run(source).warnings) == MAX_WARNINGS


def test_cgalab_run_prints_the_warnings_on_stderr_and_in_json(tmp_path, capsys):
    script = tmp_path / "typo.clu"
    script.write_text("?y = xx + 1;\n")
    assert main(["run", str(script)]) == 0
    captured = capsys.readouterr()
    assert captured.out.strip() == "y = 1" and "warning: line 1: 'xx'" in captured.err
    assert main(["run", str(script), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["warnings"][0].startswith("line 1: 'xx'")
