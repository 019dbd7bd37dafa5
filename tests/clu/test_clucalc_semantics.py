"""CLUCalc 4.3's semantics that its example scripts rely on: values side by side (its stack machine), names never
assigned, references to oneself, entries of matrices, multivectors and strings, and the include directive.
Every expected value is worked out by hand from CLUCalc's source (cited in the modules under test)."""

import os

import pytest

from cgalab import clu
from cgalab.algebra import CGA, G3, P3
from cgalab.clu import ScriptError


def printed(source: str, **options) -> list[str]:
    return [text for _, text in clu.run(source, **options).prints]


# ------------------------------------------------------------------------------------------ values side by side
def test_lists_side_by_side_are_entries_of_their_own():
    # CCodeCreateVarList takes every value its brackets pushed: a missing comma between lines still separates
    script = "L = [\n [1],\n [1, 2]\n [3] [4, 5]\n];\n?Size(L); ?L(3); ?L(4)(2);"
    assert printed(script) == ["4", "[3]", "5"]
    assert printed("?Size([1 2 3]); F = { Size(_P) }; ?F(4 9, 2);") == ["3", "3"]  # in an argument list too


def test_empty_items_add_nothing():
    assert printed("?[1, 2,]; ?[, 1,, 2]; ?Size([,]);") == ["[1, 2]", "[1, 2]", "0"]


def test_a_print_ends_at_the_semicolon_not_at_the_line():
    # KeyTest1's ?"text" followed by a blank line and DefVarsE3(); : both run, DefVarsE3 leaves no value
    result = clu.run('?"Move the box"\n\nDefVarsE3();\n?e1 * e1;')
    assert [text for _, text in result.prints] == ["Move the box", "1"]


def test_an_operator_takes_the_values_on_top_of_the_stack():
    # x = a b: '=' pops b and a, so a gets b and x is only read (made, 0)
    variables = clu.run("a = 1; b = 5; x = a b;").variables
    assert (variables["a"], variables["b"], variables["x"]) == (5.0, 5.0, 0.0)
    # CLUCalc has no [] indexing: _u = _P[1] assigns [1] to _P and leaves _u as it was (0)
    assert printed("F = { _u = _P[1]; [_u, _P] }; ?F(7);") == ["[0, [1]]"]
    assert printed("?2 * 3 4 + 1;") == ["13"]  # 2, 3, 4; * takes 3 and 4; + takes 12 and 1: 2, 13


def test_a_constant_cannot_take_a_value_and_the_error_says_why():
    with pytest.raises(ScriptError, match=r"1 cannot be assigned to: values written side by side.*missing\?") as e:
        clu.run("x = 1\ny = 2;")
    assert (e.value.line, e.value.column) == (1, 3)


def test_the_gaalop_dialect_ends_statements_at_the_line_instead():
    assert printed("a = 1\n?b = a + 1", dialect="gaalop") == ["2"]


# ------------------------------------------------------------------------------------------ names
def test_a_name_never_assigned_reads_zero_and_becomes_a_variable():
    # KeyTest2: dx is assigned only on a key event; on the first run it reads 0
    result = clu.run("if (ExecMode & EM_KEYDOWN) { dx = 1; } x = 2 + 3*dx; L = [\"a\", IntroFunc];")
    assert result.variables["x"] == 2.0 and result.variables["dx"] == 0.0 and result.variables["L"] == ["a", 0.0]
    # inside a macro it is the macro's own
    result = clu.run("F = { y = q + 1; y }; z = F();")
    assert result.variables["z"] == 1.0 and "q" not in result.variables
    with pytest.raises(ScriptError, match="unknown function 'nothing'"):
        clu.run("a = nothing(1);")


def test_a_reference_to_oneself_is_no_reference():
    # Robot2: Robot -> _P(1) inside a macro called with the script's Robot (CLUCalc: "an element always
    # references itself")
    script = "D = { R -> _P(1); R(1) = R(1) + 1; R(1) }; R = [5]; ?D(R); ?R;"
    assert printed(script) == ["6", "[6]"]
    result = clu.run("a = 1; b -> a; a -> b; b = 7; c -> b; c = 9;")
    assert result.variables["a"] == 9.0 and result.variables["b"] == 9.0 and result.variables["c"] == 9.0


# ------------------------------------------------------------------------------------------ entries
def test_matrix_entries_as_clucalc_indexes_them():
    script = "M = Matrix([[1,2,3],[4,5,6],[7,8,9]]); ?M(1); ?M(1,2); ?M(2,2,2,2); ?M(1,2,3,1);" \
             "?M([[[1],[3]], [1,2], [2,2,2,2]]);"
    assert printed(script) == ["[[1, 2, 3]]", "2", "[[5, 6], [8, 9]]", "[[2], [5], [8]]",
                               "[[[[1, 2, 3]], [[7, 8, 9]]], 2, [[5, 6], [8, 9]]]"]
    with pytest.raises(ScriptError, match="block from row 2"):
        clu.run("M = Matrix([[1,2],[3,4]]); x = M(2, 1, 2, 1);")


def test_a_matrix_entry_is_assigned_without_changing_a_copy():
    result = clu.run("M = Matrix([[1,2],[3,4]]); N = M; M(2,1) = 9; L = [M]; L(1)(1,2) = 0;")
    assert result.variables["M"].array.tolist() == [[1, 2], [9, 4]]
    assert result.variables["N"].array.tolist() == [[1, 2], [3, 4]]
    assert result.variables["L"][0].array.tolist() == [[1, 0], [9, 4]]


def test_multivector_coefficients_in_clucalcs_blade_order():
    # E3: 1, e1, e2, e3, e23, e31, e12, I (e3ga.cxx); e31 = -e13
    x = clu.run("DefVarsE3(); X = 2 + 3*e1 - 4*e3^e1 + 5*e1^e2^e3; ?[X(1), X(2), X(6), X(8), X(4)];")
    assert x.values[0][1] == [2.0, 3.0, -4.0, 5.0, 0.0]
    # P3: ... e41 e42 e43 ... with e4 cgalab's e0; e41 = -e1^e0
    y = clu.run("DefVarsP3(); ?Y = 3*e1^e4 + 2*e3; ?[Y(4), Y(9)];")
    assert y.values[1][1] == [2.0, -3.0]
    # N3 on e+ and e-: VecN3(1, 2, 3) = x + 7 einf + e0 = ... + 6.5 e+ + 7.5 e- (einf = e+ + e-, e0 = (e- - e+)/2)
    assert clu.run("?VecN3(1,2,3)([5]); P = VecN3(1,2,3); ?P(6);").values[0][1] == 6.5
    assert clu.run("P = VecN3(1,2,3); ?P(6);").values[0][1] == 7.5
    with pytest.raises(ScriptError, match="E3 has 8 blades"):
        clu.run("DefVarsE3(); x = e1(9);")


def test_a_coefficient_is_assigned():
    result = clu.run("DefVarsE3(); X = e1 + e2; X(3) = 7; X(5) = 2; DefVarsN3(); P = VecN3(0,0,0); P(5) = 0;")
    assert result.variables["X"] == G3.blade("e1") + 7 * G3.blade("e2") + 2 * G3.blade("e2^e3")
    # the origin e0 = (e- - e+)/2 without its e+ part is e-/2 = einf/4 + e0/2
    assert result.variables["P"] == 0.25 * CGA.einf + 0.5 * CGA.e0
    assert P3.blade("e1") is not None


def test_substrings_and_positions():
    script = 's = "www.Hello-World.de"; ?s(5); ?s(5, 9); ?s([5, 9]); ?s("."); ?s([[5,9], [11,15], [1], ["de"]]);'
    assert printed(script) == ["H", "Hello", "Hello", "[4, 16]", "[Hello, World, w, [17]]"]
    with pytest.raises(ScriptError, match="the string has 3 characters"):
        clu.run('s = "abc"; t = s(2, 4);')


def test_a_missing_named_entry_is_added_when_read():
    assert printed('L = [["a", 1]]; x = L("b"); ?L;') == ["[[a, 1], [b, 0]]"]


# ------------------------------------------------------------------------------------------ includes
def test_an_include_reads_a_file_next_to_the_script(tmp_path):
    (tmp_path / "lib.clu").write_text('Twice = { 2 * _P(1) };\n//# include "more.clu"\n')
    (tmp_path / "more.clu").write_text("Three = 3;")
    script = '// a comment\n//#  include "lib.clu"\n?Twice(Three);'
    assert printed(script, folder=str(tmp_path)) == ["6"]


def test_includes_are_sandboxed_and_bounded(tmp_path):
    (tmp_path / "self.clu").write_text('//# include "self.clu"\n')
    (tmp_path / "bad.clu").write_text("x = (;")
    outside = tmp_path.parent / f"{tmp_path.name}_outside.clu"
    outside.write_text("x = 1;")
    os.symlink(outside, tmp_path / "link.clu")
    cases = [('//# include "self.clu"', "included recursively"),
             ('//# include "../x.clu"', "plain relative name"),
             ('//# include "/etc/passwd"', "plain relative name"),
             ('//# include "link.clu"', "outside the script's folder"),
             ('//# include "none.clu"', "no such file"),
             ('//# include "bad.clu"', 'in the included "bad.clu": expected an expression')]
    for source, words in cases:
        with pytest.raises(ScriptError, match=words):
            clu.run(source, folder=str(tmp_path))
    with pytest.raises(ScriptError, match="no folder"):
        clu.run('//# include "self.clu"')
    chain = [f"c{k}.clu" for k in range(12)]
    for k in range(11):
        (tmp_path / chain[k]).write_text(f'//# include "{chain[k + 1]}"\n')
    (tmp_path / chain[11]).write_text("x = 1;")
    with pytest.raises(ScriptError, match="more than 8 deep"):
        clu.run('//# include "c0.clu"', folder=str(tmp_path))
