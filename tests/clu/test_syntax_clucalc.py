"""The syntax of CLUCalc 4.3 that real scripts use: each construct with its CLUCalc meaning (issue 18)."""

from __future__ import annotations

import pytest

from cgalab import cga, clu
from cgalab.algebra import subspaces
from cgalab.clu import ScriptError, operators


def prints(source: str, **options) -> dict[str, str]:
    return dict(clu.run(source, **options).prints)


def value(expression: str):
    return clu.run(f"?x = {expression};").values[0][1]


@pytest.mark.parametrize("expression, expected", [
    ("!!(1)", 0.0), ("!!(0)", 1.0), ("!!1 == 2", 1.0),      # logical not, looser than ==
    ("2*3 % 4", 6.0), ("-2^^2", 4.0), ("2^^3^^2", 64.0),   # % before *, - before ^^, ^^ left to right
    ("6 & 3", 2.0), ("6 | 3", 7.0), ("EM_NEW & ExecMode", 1.0), ("ExecMode & EM_CHANGE", 2.0), ("ExecMode & EM_TOOL", 0.0),
    ("true + true", 2.0), ("false", 0.0), ("1 - 2 + 3", 2.0), ("8 / 2 * 2", 8.0),
])
def test_operators_as_clucalc_evaluates_them(expression, expected):
    assert value(expression) == expected


def test_meet_and_join_of_blades_are_the_subspace_ones():
    e1, e2, e3 = cga.e1, cga.e2, cga.e3
    assert value("(e1^e2) & (e2^e3)") == subspaces.meet(e1 ^ e2, e2 ^ e3)
    assert value("(e1^e2) | (e2^e3)") == subspaces.join(e1 ^ e2, e2 ^ e3)
    line = value("(VecN3(0,0,0)^VecN3(1,0,0)^VecN3(0,1,0)^einf) & (VecN3(0,0,0)^VecN3(1,0,0)^VecN3(0,0,1)^einf)")
    assert (line ^ cga.point([5, 0, 0])).coefficient_norm() < 1e-9  # the planes z=0 and y=0 meet in the x axis
    assert (line ^ cga.point([0, 1, 0])).coefficient_norm() > 1e-3


def test_draw_with_a_colour_suffix_sets_the_colour_first():
    scene = clu.run(":A = VecN3(1, 0, 0) : Red;\n:B = VecN3(0, 1, 0) :Blue;\n:VecN3(0, 0, 1);").scene
    assert [d["color"][:3] for d in scene] == [[1, 0, 0], [0, 0, 1], [0, 0, 1]]
    assert [d["name"] for d in scene][:2] == ["A", "B"]
    assert prints("?a = 1 ?b = 2;") == {"b": "2", "a": "1"}  # right to left
    scene = clu.run("P = VecN3(1, 0, 0) ^ VecN3(0, 1, 0) :N3_OPNS;\n:P;").scene
    assert scene[0]["representation"] == "OPNS"


def test_if_else_and_loop_take_one_statement_without_braces():
    assert prints("a = 1; if (a == 1) ?b = 1; else ?b = 2;\nif (a == 2) ?c = 1; else if (a == 1) ?c = 3;") == {
        "b": "1", "c": "3"}
    assert prints("i = 0; loop { if (i >= 5) break; i = i + 1; } ?i;") == {"i": "5"}
    assert prints("F = { if (_P(1) < 0) break; sqrt(_P(1)) }\n?a = F(4); F(-4);") == {"a": "2"}
    # (break outside a loop ends the macro)


def test_entries_are_read_and_assigned_by_index_name_and_index_list():
    source = """
    L = [1, 2, 3, 4]; L(2) = 10; ?L;
    M = [[1, 2], [3, 4]]; M(2)(1) = 30; M(1, 2) = 20; ?M; ?m = M(2)(2); ?n = M(2, 1);
    ?r = [1, 2, 4, 8, 16](2 ~ 4); ?t = M([[2], [1]]); ?u = M([1, 2]);
    S = []; S("name") = "list"; S("size") = 2; ?S; ?k = S("name");
    s = "Hello"; ?c = s(2); ?w = s("l");
    """
    assert prints(source) == {"L": "[1, 10, 3, 4]", "M": "[[1, 20], [30, 4]]", "m": "4", "n": "30",
                              "r": "[2, 4, 8]", "t": "[[30, 4], [1, 20]]", "u": "20",
                              "S": "[[name, list], [size, 2]]", "k": "list", "c": "e", "w": "[3, 4]"}
    with pytest.raises(ScriptError, match=r"L\(5\): index 5 is not a whole number 1 .. 4"):
        clu.run("L = [1, 2, 3, 4]; L(5) = 1;")


def test_append_copy_and_references():
    source = """
    A = []; A << 1; A << 2 << 3; A << [4, 5]; ?A;
    B = A; B << 6; ?A; ?B;               // = copies a list
    s = "x = "; s << 2 << "!"; ?s;
    a = 1; b -> a; b = 2; ?a;            // a reference
    Incr = { v -> _P(1); v = v + 1; }    // arguments by reference
    x = 1; Incr(x); Incr(x); ?x;
    p = q = 0; ?p; ?q;
    [U, V] = [7, 8]; ?U; ?V;
    """
    assert prints(source) == {"A": "[1, 2, 3, 4, 5]", "B": "[1, 2, 3, 4, 5, 6]", "s": "x = 2!", "a": "2",
                              "x": "3", "p": "0", "q": "0", "U": "7", "V": "8"}


def test_macros_are_values_and_global_macros_are_called_with_colons():
    source = """
    F = { "global" }
    G = { F = { "local" }; [F(), ::F()] }
    ?g = G();
    Twice = { f = _P(1); f(f(_P(2))) }
    Inc = { _P(1) + 1 }
    ?t = Twice(Inc, 1);
    C = []; C("name") = "me"; C("print") = { this -> _P(1); "I am " + this("name") }
    ?c = C("print")(C);
    L = [1, 2, 3]; L(2) = { 10 * _P(1) }; ?l = L(2)(4);
    """
    assert prints(source) == {"g": "[local, global]", "t": "3", "c": "I am me", "l": "40"}


def test_strings_lists_and_point_wise_operators():
    source = r'''
    ?s = "He said \"hi\"" + 1.5 + "!";
    ?l = [1, 2, 3] + 1; ?m = [1, 2] * [10, 20]; ?n = [1, 2, 3] .+ [1, 0, -1];
    ?p = [1, 2] .* [3, 4]; ?q = [2, 4] ./ [2, 2]; ?c = [1, 5] .> [2, 2]; ?d = -[1, 2];
    ?k = 1 ~ 3; ?j = [[1], [2]] .<< [[3], [4]];
    '''
    assert prints(source) == {"s": 'He said "hi"1.5!', "l": "[2, 3, 4]", "m": "[[10, 20], [20, 40]]",
                              "n": "[2, 2, 2]", "p": "[3, 8]", "q": "[1, 2]", "c": "[0, 1]", "d": "[-1, -2]",
                              "k": "[[1], [2], [3]]", "j": "[[1, 3], [2, 4]]"}
    assert value("'(e1 + e1^e2)") == cga.e1.involution() + (cga.e1 ^ cga.e2)
    with pytest.raises(ScriptError, match="point-wise .+ needs two lists of one length"):
        clu.run("x = [1, 2] .+ [1];")


def test_the_docs_table_is_the_parsers_table():
    import pathlib

    docs = (pathlib.Path(__file__).resolve().parents[2] / "docs" / "clu.md").read_text()
    assert operators.markdown() in docs


@pytest.mark.parametrize("source, words", [
    ("1 + 2 = 3;", "left side of '='"),
    ("x -> ;", "expected an expression"),
    ("a = [1, 2]; [b, c] = a(1);", "needs a list of 2 entries"),
    ("x = 3; x(1) = 2;", "only entries of a list"),
    ("x = 1; x << 1; y = x(3);", "x(3): index 3 is not a whole number 1 .. 2"),
])
def test_errors_of_the_new_syntax(source, words):
    with pytest.raises(ScriptError, match=words.replace("(", r"\(").replace(")", r"\)")):
        clu.run(source)


def test_more_of_clucalcs_forms():
    source = '''
    ?s = "two
    lines"; ?c = "Hello"(2);
    A = e1; A << e2; ?n = Size(A);
    ?P = Plot(x*x, [x, 0, 2, 2]);
    ?S = Plot(u + v, [u, 0, 1, 1], [v, 0, 1, 1]);
    ?col = Red + Green; ?half = 0.5 * White;
    '''
    printed = prints(source)
    assert printed["s"] == "two\n    lines" and printed["c"] == "e" and printed["n"] == "2"
    assert printed["P"] == "[0, 1, 4]" and printed["S"] == "[[0, 1], [1, 2]]"
    assert printed["col"] == "Color(1, 1, 0, 2)" and printed["half"] == "Color(0.5, 0.5, 0.5, 0.5)"
    from cgalab.algebra import G3

    e1 = clu.run("DefVarsE3(); ?x = 2*e1 + 1;").values[0][1]
    assert e1.algebra is G3 and e1 == 2 * G3.e1 + 1.0  # a number joins E3, not CGA
