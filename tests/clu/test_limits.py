"""Every limit of a script run holds for all of its work, and every failure is a ScriptError with a position.

Issue 13: deep or long syntax (``^^`` chains, ``else if`` chains, sums of thousands of terms, parentheses),
numbers out of range (``1e999 % 2``, ``x(1e999)``, ``Grade(e1, nan)``, inputs of 10^400), values that double
until the host runs out of memory, and printing or classifying that ran past the deadline.
"""

from __future__ import annotations

import gc
import time

import pytest

from cgalab import clu
from cgalab.clu import ScriptError
from cgalab.clu.limits import Budget, HeldList, flat_size
from cgalab.viewer.server import evaluate


def error_of(source: str, **options) -> ScriptError:
    with pytest.raises(ScriptError) as caught:
        clu.run(source, **options)
    return caught.value


# ---------------------------------------------------------------------------------------------- deep syntax
@pytest.mark.parametrize("source, line", [
    ("a = " + " ^^ ".join(["1"] * 494) + ";", 1),
    ("x = 1;\nif (x == 0) { a = 0; }" + "".join(f" else if (x == {k}) {{ a = {k}; }}" for k in range(1, 1000)), 2),
    ("a = 1;\nb = " + " + ".join(["a"] * 5000) + ";", 2),
    ("a = " + "(" * 300 + "1" + ")" * 300 + ";", 1),
    ("a = " + "-" * 600 + "1;", 1),
    ("l = " + "[" * 400 + "]" * 400 + ";", 1),
])
def test_deep_or_long_syntax_is_refused_where_it_is(source, line):
    error = error_of(source)
    assert "nests" in error.message and error.line == line and error.column > 1
    assert str(error).count("\n") == 2 and len(str(error).splitlines()[1]) < 200  # a window of a long line


def test_an_error_on_a_long_line_points_at_its_real_column():
    source = "a = 1;\nb = " + " + ".join(["a"] * 150) + " + c(1);"
    error = error_of(source)
    assert (error.line, error.column) == (2, source.splitlines()[1].index("c") + 1)
    shown, caret = str(error).splitlines()[1:]
    assert shown[caret.index("^")] == "c"


def test_long_chains_within_the_limit_still_run():
    assert clu.run("a = " + " + ".join(["1"] * 150) + ";").variables["a"] == 150
    assert clu.run("a = " + "(" * 90 + "2" + ")" * 90 + ";").variables["a"] == 2


def test_macros_nested_in_deep_expressions_are_located():
    # each call is deep in an expression, the calls nest: the stack runs out before the macro depth limit
    deep = "-" * 180 + "F(_P(1) - 1)"
    error = error_of(f"F = {{ if (_P(1) > 0) {{ {deep} }} else {{ 0 }} }}\nx = F(29);")
    assert "nests too deeply" in error.message and error.line == 1 and 20 < error.column <= 200


# ---------------------------------------------------------------------------------------------- numbers
@pytest.mark.parametrize("source, words", [
    ("a = 1e999 % 2;", "finite"),
    ("n = 1e999 - 1e999; a = n % 2;", "finite"),
    ("a = 2 % 1e999;", "finite"),
    ("l = [1, 2]; a = l(1e999);", "l(inf)"),
    ("l = [1, 2]; a = l(1e999 - 1e999);", "l(nan)"),
    ("DefVarsN3(); a = Grade(e1, 1e999 - 1e999);", "whole number"),
    ("DefVarsN3(); a = Grade(e1, 1e999);", "whole number"),
    ("DefVarsN3(); a = Grade(e1, 2.5);", "whole number"),
    ("a = 1e308 ^^ 2;", "finite"),
])
def test_numbers_out_of_range_are_script_errors(source, words):
    error = error_of(source)
    assert words in error.message and error.line == 1 and error.column > 1


@pytest.mark.parametrize("value, words", [(10**400, "too large"), (1j, "number"), ([1, 2], "number"),
                                          (True, "number"), (None, "number")])
def test_bad_inputs_are_script_errors(value, words):
    assert words in error_of("?a = x;", inputs={"x": value}).message


def test_numpy_and_int_inputs_are_numbers():
    import numpy as np

    assert clu.run("?a = x + y;", inputs={"x": np.float32(1.5), "y": 2}).prints == [("a", "3.5")]


# ---------------------------------------------------------------------------------------------- memory
@pytest.mark.parametrize("source", [
    "a = [1]; loop { a << a; }",
    's = "ab"; loop { s = s + s; }',
    "a = [1, 2, 3, 4, 5, 6, 7, 8]; i = 0; l = []; loop { i = i + 1; b = a; a << b; l << [a]; }",
    "D = { L = _P(1); L << L; L }\na = [1];\nloop { a = D(a); }",
])
def test_values_that_double_end_in_a_script_error(source):
    started = time.perf_counter()
    error = error_of(source, max_bytes=16 << 20)
    assert "exceed 16 MB" in error.message and error.line >= 1
    assert time.perf_counter() - started < 5


def test_the_budget_counts_what_is_held_not_all_that_was_built():
    # 200 lists of 1 MB each, each dropped before the next: 200 MB built, 1-2 MB held at a time
    source = "a = [1]; i = 0; loop { a << a; i = i + 1; if (i == 17) { break; } }\n" \
             "k = 0; loop { b = a; k = k + 1; if (k == 200) { break; } }\n?n = k;"
    assert clu.run(source, max_bytes=8 << 20).prints == [("n", "200")]


def test_a_budget_releases_what_python_frees():
    budget = Budget(max_bytes=1 << 20)
    value = budget.track(HeldList([0.0] * 1000), 1, 1)
    assert budget.held == flat_size(value) == 8000
    del value
    gc.collect()
    assert budget.held == 0
    with pytest.raises(ScriptError, match="exceed 1 MB"):
        budget.reserve(2 << 20, 3, 4)


def test_the_cli_reports_a_script_that_exhausts_its_budget(tmp_path, capsys):
    from cgalab.cli import main

    script = tmp_path / "grow.clu"
    script.write_text('s = "ab";\nloop { s = s + s; }\n')
    assert main(["run", str(script)]) == 1
    assert "exceed" in capsys.readouterr().err


# ---------------------------------------------------------------------------------------------- the deadline
def test_printing_a_huge_value_keeps_to_the_deadline():
    # 24 nested calls that double a list: 2^24 leaves to print (17 s before); the text is cut, the time bounded
    source = "D = { [_P(1), _P(1)] }\na = 1;\n" + "a = D(a);\n" * 24 + "?a;"
    started = time.perf_counter()
    try:
        result = clu.run(source, time_limit=0.5)
        assert result.prints[0][1].endswith(" ...")
    except ScriptError as error:
        assert "longer than 0.5 s" in error.message and error.line == 27
    assert time.perf_counter() - started < 2.0


def test_reading_a_long_script_keeps_to_the_deadline():
    source = "a = 1 + 2 * 3;\n" * 60_000  # 900 kB
    started = time.perf_counter()
    error = error_of(source, time_limit=0.2)
    assert "longer than 0.2 s" in error.message and error.line > 1
    assert time.perf_counter() - started < 1.5


def test_the_viewer_request_has_one_deadline_for_parse_handles_run_and_scene():
    source = ":P = VecN3(1, 2, 3);" * 2000  # 40 kB on one line: handles() took 176 s
    started = time.perf_counter()
    response = evaluate(source, {}, 0.0, time_limit=1.0)
    assert time.perf_counter() - started < 3.0
    if response["error"] is None:
        assert len(response["handles"]) == len(response["scene"]) == 2000
    else:
        assert "longer than 1 s" in response["error"]["message"]


def test_a_viewer_run_of_a_value_that_doubles_is_an_error_in_the_page():
    response = evaluate("a = [1];\nloop { a << a; }", {}, 0.0, time_limit=5.0)
    assert "exceed 256 MB" in response["error"]["message"] and response["error"]["line"] == 2
