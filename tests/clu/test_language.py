"""The language: precedence and associativity, statements, macros, control flow, limits, and its error messages."""

from __future__ import annotations

import json
import math

import pytest

from cgalab import cga, clu
from cgalab.algebra import CGA
from cgalab.clu import ScriptError, values
from cgalab.clu.interpreter import unparse
from cgalab.clu.parser import parse


def value(expression: str, **inputs):
    return clu.run(f"?x = {expression};", inputs=inputs).values[0][1]


def tree(expression: str) -> str:
    return unparse(parse(expression + ";")[0].expression)


@pytest.mark.parametrize("expression, grouped", [
    ("a^b.c", "((a^b).c)"),            # the outer product binds tighter than the inner one
    ("a.b^c", "(a.(b^c))"),
    ("a.b.c", "((a.b).c)"),            # left-associative
    ("a.b*c", "((a.b) * c)"),          # inner before the geometric product
    ("a*b^c", "(a * (b^c))"),
    ("a*b+c*d", "((a * b) + (c * d))"),
    ("a-b-c", "((a - b) - c)"),        # left-associative
    ("a/b*c", "((a / b) * c)"),
    ("*a^b", "(*a^b)"),                # unary binds tightest: (*a)^b
    ("-a*b", "(-a * b)"),
    ("~a*b", "(~a * b)"),
    ("!a.b", "(!a.b)"),
    ("-a^^2", "(-a ^^ 2)"),            # ... also than the power (CLUCalc: -2^^2 is 4)
    ("a^^b^^c", "((a ^^ b) ^^ c)"),    # left-associative, as CLUCalc's
    ("a%b+c", "((a % b) + c)"),
    ("a*b%c", "(a * (b % c))"),        # % binds tighter than * (2*3 % 4 is 6)
    ("a^^b%c", "(a ^^ (b % c))"),      # ... and than ^^
    ("!!a==b", "!!(a == b)"),          # logical not is looser than the comparisons
    ("!!a&&b", "(!!a && b)"),          # ... and tighter than and
    ("a&b|c", "((a & b) | c)"),        # meet and join: one level, between * and -
    ("a*b&c", "((a * b) & c)"),
    ("a&b-c", "((a & b) - c)"),      # tighter than -
    ("a-b+c", "((a - b) + c)"),
    ("a+b-c", "(a + (b - c))"),        # - binds tighter than + (the same value)
    ("0~n+1", "(0 ~ (n + 1))"),        # the step list is looser than +
    ("a<b~c", "(a < (b ~ c))"),
    ("a||b<<c", "((a || b) << c)"),
    ("a.*b+c", "((a .* b) + c)"),
    ("a..b*c", "((a .. b) * c)"),
    ("a.^b.b", "((a .^ b).b)"),
    ("a+b<c*d", "((a + b) < (c * d))"),
    ("a<b&&c>d||e", "(((a < b) && (c > d)) || e)"),
    ("a==b&&c!=d", "((a == b) && (c != d))"),
])
def test_precedence_and_associativity(expression, grouped):
    assert tree(expression) == grouped


def test_each_operator_of_the_grammar_has_one_entry_in_the_operator_tables():
    from cgalab.clu import operators

    plain = set(operators.BINARY) - set(operators.POINTWISE) - set(values.INTERPRETED)
    assert set(values.BINARY) == plain
    assert set(operators.POINTWISE.values()) - {"<<"} <= set(values.BINARY)
    assert set(values.UNARY) == set(operators.PREFIX)
    with pytest.raises(values.OperandError, match="unknown operator '@'"):
        values.binary("@", 1.0, 2.0)


def test_operators_on_multivectors():
    e1, e2, e3, einf = cga.e1, cga.e2, cga.e3, cga.einf
    assert value("e1.einf^e1") == -einf and value("e1^einf.e1") == -einf  # the two examples
    assert value("e1*e2") == e1 * e2 and value("e1^e2") == e1 ^ e2
    assert value("(e1+e2).(e1^e2)") == (e1 + e2).hestenes_inner(e1 ^ e2)
    assert value("2.e1") == 0.0 and value("e1.3") == 0.0  # Hestenes: zero with a scalar
    assert value("*e1") == e1.dual() and value("~(e1^e2)") == -(e1 ^ e2) and value("!(2*e1)") == 0.5 * e1
    assert value("(e1^e2)/(e1^e2)") == 1.0
    assert value("e1*e1") == 1.0 and isinstance(value("e1*e1"), float)  # scalars come back as numbers
    assert value("7 % 3") == 1.0 and value("-7 % 3") == 2.0 and value("2^^10") == 1024.0
    assert value("1 < 2") == 1.0 and value("2 <= 1") == 0.0 and value("1 && 0") == 0.0 and value("0 || 3") == 1.0
    assert value("abs(-3) + sqrt(16) + atan2(1, 1)") == pytest.approx(7 + math.pi / 4)
    assert value("abs(3*e1 + 4*e2)") == pytest.approx(5.0)
    assert value("VecN3(1, 2, 3)") == cga.point([1, 2, 3])
    assert value("SphereN3(1, 2, 3, 2)") == cga.sphere([1, 2, 3], 2.0)
    assert value("SphereN3(VecN3(1, 2, 3), 2)") == cga.sphere([1, 2, 3], 2.0)
    assert value("TranslatorN3(4, 0, 0)") == cga.translator([4, 0, 0])
    assert value("RotorN3(0, 0, 1, Pi/2)") == cga.rotor([0, 0, 1], math.pi / 2)
    ep, em = value("ep"), value("em")
    assert (ep * ep) == CGA.scalar(1.0) and (em * em) == CGA.scalar(-1.0) and ep + em == einf
    assert value("I") == cga.I and value("id") == 1.0 and value("e") == einf and value("nb") == cga.e0
    assert value("Grade(e1 + e1^e2, 2)") == e1 ^ e2 and value("Scalar(2 + e3)") == 2.0
    assert value("Normalize(3*e3)") == e3


def test_statements_macros_and_control_flow():
    script = """
    Square = { _P(1) * _P(1) }
    Norm2 = { x = _P(1); y = _P(2); x*x + y*y }      // x and y are local to the macro
    x = 10;
    ?s = Square(3);
    ?n = Norm2(3, 4);
    ?x;
    Bump = { ::counter = ::counter + _P(1); ::counter }
    counter = 0;
    Bump(2); Bump(3);
    ?counter;
    i = 0; total = 0;
    loop { i = i + 1; if (i > 5) { break; } total = total + i; }
    ?total;
    if (total == 15) { ?ok = 1; } else if (total > 15) { ?ok = 2; } else { ?ok = 3; }
    /* a block
       comment */
    ?list = [1, 2, 3];
    ?second = list(2);
    """
    prints = dict(clu.run(script).prints)
    assert prints == {"s": "9", "n": "25", "x": "10", "counter": "5", "total": "15", "ok": "1",
                      "list": "[1, 2, 3]", "second": "2"}


def test_colours_modes_and_the_scene():
    script = """
    :Red; :p = VecN3(1, 0, 0);
    :Color(0, 0.5, 1, 0.5); :s = SphereN3(0, 0, 0, 1);
    :OPNS; :c = VecN3(1,0,0)^VecN3(0,1,0)^VecN3(-1,0,0);
    SetMode(N3_IPNS, N3_WIRE, N3_HIDE_IMAG);
    :im = e0 + 0.5*einf;
    :3;            // a number is not drawn
    """
    scene = clu.run(script).scene
    assert [(d["kind"], d["name"], d["representation"]) for d in scene] == [
        ("point", "p", "IPNS"), ("sphere", "s", "IPNS"), ("circle", "c", "OPNS"), ("sphere", "im", "IPNS")]
    assert scene[0]["color"] == [1.0, 0.0, 0.0, 1.0] and scene[1]["color"] == [0.0, 0.5, 1.0, 0.5]
    assert scene[2]["radius"] == pytest.approx(1.0) and scene[3]["real"] is False
    assert scene[3]["style"] == "WIRE" and scene[3]["imaginary"] == "HIDE"
    json.dumps(clu.run(script).to_json())  # plain JSON


def test_free_variables_are_inputs():
    result = clu.run("?y = 2*pwx + pwy;", inputs={"pwx": 1.5, "pwy": "VecN3(0, 1, 0)"})
    assert result.values[0][1] == 3.0 + cga.point([0, 1, 0])
    # a name given no input is CLUCalc's: a variable that reads 0 (CCodeLabel::Apply); GAALOP's inputs are required
    assert clu.run("?y = 2*pwx + 1;").values[0][1] == 1.0
    with pytest.raises(ScriptError, match="unknown identifier 'pwx'"):
        clu.run("?y = 2*pwx;", dialect="gaalop")


GOLDEN = [
    ("?b = a(1) + c;", "line 1, column 6: unknown function 'a'\n    ?b = a(1) + c;\n         ^"),
    ("x = 1;\ny = (x + ;", "line 2, column 10: expected an expression, found ';'\n    y = (x + ;\n             ^"),
    ("x = 1\ny = 2;", "line 1, column 3: 1 cannot be assigned to: values written side by side without an operator "
                     "(here 1 y = 2) are separate values in CLUCalc, and '=' assigns the last one to the one before it "
                     "(a ';' or ',' missing?)\n    x = 1\n      ^"),
    ("p = atan2(1);", "line 1, column 5: atan2 takes 2 arguments, got 1\n    p = atan2(1);\n        ^"),
    ("?x = !einf;", "line 1, column 6: a multivector on (einf) has no inverse: <A ~A>_0 is zero (a null element "
                    "such as einf or a conformal point)\n    ?x = !einf;\n         ^"),
    ("x = 1 / 0;", "line 1, column 7: division by zero\n    x = 1 / 0;\n          ^"),
    ("x = e1 < 2;", "line 1, column 8: the comparison < needs a number, got a multivector of grade [1]"
                    "\n    x = e1 < 2;\n           ^"),
    ("x = 2 $ 3;", "line 1, column 7: unexpected character '$'\n    x = 2 $ 3;\n          ^"),
    ("x = Qzxw(1);", "line 1, column 5: unknown function 'Qzxw'\n    x = Qzxw(1);\n        ^"),
    ("break;", "line 1, column 1: break outside a loop\n    break;\n    ^"),
    ("x = sqrt(-1);", "line 1, column 5: sqrt(-1) is not defined\n    x = sqrt(-1);\n        ^"),
    ("/* open", "line 1, column 1: unterminated comment /* ... */\n    /* open\n    ^"),
    ("M = { _P(2) }\nx = M(1);", "line 1, column 7: _P(2): the macro M was called with 1 argument(s)"
                                 "\n    M = { _P(2) }\n          ^"),
]


@pytest.mark.parametrize("source, message", GOLDEN)
def test_error_messages(source, message):
    with pytest.raises(ScriptError) as caught:
        clu.run(source)
    assert str(caught.value) == message
    assert caught.value.line >= 1 and caught.value.column >= 1


def test_limits_stop_endless_scripts():
    with pytest.raises(ScriptError, match="more than 1000 steps"):
        clu.run("loop { x = 1; }", max_steps=1000)
    with pytest.raises(ScriptError, match="nest deeper than"):
        clu.run("F = { F(1) }\nx = F(1);")
    with pytest.raises(ScriptError, match="longer than"):
        clu.run("loop { x = VecN3(1, 2, 3) ^ VecN3(3, 2, 1); }", time_limit=0.05)
    with pytest.raises(ScriptError, match="nests deeper"):
        clu.run("x = " + "(" * 500 + "1" + ")" * 500 + ";")


def test_no_way_out_of_the_sandbox():
    for source in ('x = open("/etc/passwd");', 'x = eval("1");', "x = __import__(1);"):
        with pytest.raises(ScriptError):
            clu.run(source)
    # names are the script's own variables, never Python's: unknown ones read 0 as in CLUCalc
    assert clu.run("x = __import__; y = e1.__class__;").variables["x"] == 0.0


def test_many_draws_are_classified_in_batches_with_the_same_result():
    from cgalab.clu import scene

    script = """
    i = 0;
    loop { i = i + 1; if (i > 30) { break; }
      :SphereN3(i, 0, 0, 0.5 + 0.01*i); :e3 + i*einf; :SphereN3(0,0,0,1)^SphereN3(1,0,0,0.5*i);
      :SphereN3(0, 0, 0, 1)^SphereN3(5, 0, 0, 1);  // imaginary circles
    }
    """
    batched = clu.run(script).scene
    original = scene.BATCH_FROM
    scene.BATCH_FROM = 10**9  # one at a time
    try:
        single = clu.run(script).scene
    finally:
        scene.BATCH_FROM = original
    assert len(batched) == len(single) == 120
    for a, b in zip(batched, single):
        assert a.keys() <= b.keys() and a["kind"] == b["kind"] and a["real"] == b["real"]
        for key in a:
            if isinstance(a[key], list) and a[key] and isinstance(a[key][0], float):
                assert a[key] == pytest.approx(b[key], abs=1e-12)
            else:
                assert a[key] == b[key] or a[key] == pytest.approx(b[key], abs=1e-12)
