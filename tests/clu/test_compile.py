"""CLUScripts through the compiler: free variables become inputs, ``?`` values outputs (cgalab compile FILE.clu)."""

from __future__ import annotations

import pathlib
import shutil
import subprocess

import numpy as np
import pytest

from cgalab import cga, clu
from cgalab.clu import ScriptError
from cgalab.clu.compile import compile_script, free_variables
from cgalab.clu.parser import parse
from cgalab.kinematics import arm7

EXAMPLES = pathlib.Path(__file__).resolve().parents[2] / "examples"
RNG = np.random.default_rng(4)


def test_free_variables_in_order_of_use():
    program = parse("""
        a = x + 1;  M = { q = _P(1); q * y }  b = M(a) + e1 + Time;
        if (b > 0) { c = z; } ?r = c + a;
    """)
    assert free_variables(program) == ["x", "y", "z"]


@pytest.mark.parametrize("backend", ["c", "numpy"])
def test_the_arm_ik_script_compiles_and_agrees(backend):
    kernel = compile_script((EXAMPLES / "arm_ik.clu").read_text(), name=f"arm7_clu_{backend}", backend=backend)
    assert {leaf.name for leaf in kernel.graph.inputs} == {"px", "py", "pz", "phi", "d1", "d2"}
    assert [leaf.name for leaf in kernel.graph.outputs] == ["Qe", "Qs"]
    n = 500
    direction = RNG.standard_normal((n, 3))
    target = direction / np.linalg.norm(direction, axis=1, keepdims=True) * RNG.uniform(0.2, 0.9, (n, 1))
    phi = RNG.uniform(-np.pi, np.pi, n)
    out = kernel(px=target[:, 0], py=target[:, 1], pz=target[:, 2], phi=phi, d1=0.5, d2=0.45)
    expected = arm7.solve(target, phi, 0.5, 0.45)
    np.testing.assert_allclose(cga.to_quaternion(out["Qs"]), expected.shoulder, atol=1e-9)
    np.testing.assert_allclose(cga.to_quaternion(out["Qe"]), expected.elbow, atol=1e-9)
    for k in range(3):  # and the interpreted script, entry by entry
        run = clu.run((EXAMPLES / "arm_ik.clu").read_text(), inputs={
            "px": target[k, 0], "py": target[k, 1], "pz": target[k, 2], "phi": phi[k], "d1": 0.5, "d2": 0.45})
        np.testing.assert_allclose(out["Qs"][k].values, run.variables["Qs"].values, atol=1e-12)


def test_an_if_on_the_inputs_becomes_a_select():
    kernel = compile_script("if (x > 1) { y = 2*x; v = e1; } else { y = -x; v = e2^e3; } ?y; ?w = v*x;",
                            backend="numpy")
    assert kernel.operations().get("selects", 0) >= 1
    out = kernel(x=np.array([0.5, 3.0]))
    np.testing.assert_allclose(out["y"], [-0.5, 6.0])
    assert out["w"][0] == 0.5 * (cga.e2 ^ cga.e3) and out["w"][1] == 3.0 * cga.e1


def test_modulo_and_exp_of_inputs_compile():
    kernel = compile_script("?m = x % 360; ?r = exp(-x*RadPerDeg/2*(e1^e2));", backend="numpy")
    x = np.array([-30.0, 10.0, 400.0])
    out = kernel(x=x)
    np.testing.assert_allclose(out["m"], [330.0, 10.0, 40.0])
    for k in range(3):
        np.testing.assert_allclose(out["r"][k].values, clu.run("?r = exp(-x*RadPerDeg/2*(e1^e2));",
                                                               inputs={"x": x[k]}).values[0][1].values, atol=1e-15)


def test_scripts_that_cannot_be_compiled_say_why():
    with pytest.raises(ScriptError, match="prints nothing"):
        compile_script("a = x + 1;")
    with pytest.raises(ScriptError, match="cannot be compiled"):
        compile_script("?a = x % y;")
    with pytest.raises(ScriptError, match="only one branch"):
        compile_script("if (x > 0) { y = 1; } ?z = x;")
    with pytest.raises(ScriptError, match="inside an if"):
        compile_script("if (x > 0) { ?y = 1; } else { ?y = 2; }")


def test_cgalab_compile_writes_c_that_compiles(tmp_path, capsys):
    from cgalab.cli import main

    out = tmp_path / "arm.c"
    assert main(["compile", str(EXAMPLES / "arm_ik.clu"), "--target", "c", "-o", str(out)]) == 0
    assert "wrote" in capsys.readouterr().out
    assert "arm_ik_batch" in out.read_text()
    assert main(["compile", str(EXAMPLES / "arm_ik.clu"), "--target", "js"]) == 0
    assert "function arm_ik(" in capsys.readouterr().out
    compiler = shutil.which("gcc") or shutil.which("clang")
    if compiler:
        subprocess.run([compiler, "-std=c99", "-Wall", "-Werror", "-fopenmp-simd", "-c", str(out),
                        "-o", str(tmp_path / "arm.o")],
                       check=True)
