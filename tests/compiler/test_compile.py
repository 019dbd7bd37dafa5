"""cgalab.compile end to end: tracing, the thesis's applyVersor, emitters, the JIT, library algorithms."""

from __future__ import annotations

import math
import os
import shutil
import subprocess
import threading

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import cgalab
from cgalab import CGA, cga
from cgalab.algebra.numeric import checks_apply, is_symbolic
from cgalab.compiler import TracingError, compile, jit, multivector, trace
from cgalab.compiler.passes import count_operations
from cgalab.errors import BatchShapeError, CGAError

RNG = np.random.default_rng(11)
QUATERNION = ("1", "e3^e2", "e1^e3", "e2^e1")  # w + x i + y j + z k (eq. 3.12)
HAS_CC = jit.find_compiler() is not None
needs_cc = pytest.mark.skipif(not HAS_CC, reason="no C compiler")


@pytest.fixture(scope="module", autouse=True)
def private_cache(tmp_path_factory):
    """Builds go to a fresh cache folder, so that these tests also exercise cold builds."""
    old = os.environ.get("CGALAB_CACHE")
    os.environ["CGALAB_CACHE"] = str(tmp_path_factory.mktemp("cgalab_cache"))
    yield
    if old is None:
        del os.environ["CGALAB_CACHE"]
    else:
        os.environ["CGALAB_CACHE"] = old


# ------------------------------------------------------------------ the thesis's applyVersor (sec. 7.3.1)
def test_apply_versor_compiles_to_its_three_closed_form_coefficients():
    """Rotating the yz-plane e1 by a quaternion: three coefficients, quadratic in V, and nothing else."""
    f = compile(lambda v: cga.apply(v, cga.e1), inputs={"v": multivector(CGA, QUATERNION)}, backend="numpy")
    assert f.graph.outputs[0].blades == ("e1", "e2", "e3")
    counts = count_operations(f.graph)
    assert set(counts) <= {"multiplications", "additions", "negations"}
    assert counts["multiplications"] <= 12  # the thesis's version: 4 squares, 4 products, 4 doublings
    w, x, y, z = RNG.standard_normal((4, 100))
    out = f(np.stack([w, x, y, z], axis=-1)).to_array()
    # R e1 ~R for R = w + x i + y j + z k is the first column of the rotation matrix
    expected = np.stack([w * w + x * x - y * y - z * z, 2 * (x * y + w * z), 2 * (x * z - w * y)], axis=-1)
    np.testing.assert_allclose(out, expected, atol=1e-13)


def test_types_report_the_specialised_multivectors():
    """The blade sets seen while tracing are the Gaigen 2 types of sec. 7.3.1 (originSphere = e0, einf)."""
    from cgalab.kinematics import arm7

    f = arm7._compiled(False, "numpy")
    seen = {blades for _, blades in f.types}
    assert ("einf", "e0") in seen  # S2 = e0 - d1^2/2 einf, the thesis's originSphere
    assert ("e1", "e2", "e3", "einf", "e0") in seen  # points and spheres
    assert any(len(b) == 10 for b in seen)  # bivectors: the circle S1 ^ S2


# ------------------------------------------------------------------ random expression graphs
OPS = [
    ("add", lambda a, b: a + b), ("sub", lambda a, b: a - b), ("mul", lambda a, b: a * b),
    ("div", lambda a, b: a / (b * b + 1.0)), ("sqrt", lambda a, b: np.sqrt(a * a + 0.5)),
    ("sin", lambda a, b: np.sin(a)), ("cos", lambda a, b: np.cos(b)), ("atan2", lambda a, b: np.arctan2(a, b)),
    ("select", lambda a, b: cgalab.algebra.numeric.where(a > b, a, b * 2.0)),
    ("sign", lambda a, b: cgalab.algebra.numeric.sign(a - b)), ("abs", lambda a, b: np.abs(a) + 0.0 * b),
    ("clip", lambda a, b: cgalab.algebra.numeric.clip(a, -0.5, 0.5)), ("const", lambda a, b: a * 0.0 + 1.5),
]


def program(steps):
    def fn(x):
        values = [x[0], x[1], x[2]]
        for op, i, j in steps:
            values.append(dict(OPS)[op](values[i % len(values)], values[j % len(values)]))
        return np.array(values[-3:], dtype=object)
    return fn


steps_strategy = st.lists(st.tuples(st.sampled_from([o for o, _ in OPS]), st.integers(0, 50), st.integers(0, 50)),
                          min_size=1, max_size=25)


@settings(max_examples=40, deadline=None)
@given(steps_strategy)
def test_random_graphs_agree_with_numpy(steps):
    fn = program(steps)
    x = RNG.uniform(-2, 2, (64, 3))
    with np.errstate(all="ignore"):
        expected = np.stack(np.broadcast_arrays(*[np.asarray(v, dtype=float) for v in _columns(fn, x)]), axis=-1)
    f = compile(fn, inputs={"x": "vector"}, backend="numpy", name="random_graph")
    got = f(x)
    np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-12)
    raw = np.stack([np.broadcast_to(v, (64,)) for v in f.traced.evaluate({"x": x})], axis=-1)
    np.testing.assert_allclose(raw, expected, rtol=1e-12, atol=1e-12)


def _columns(fn, x):
    """fn evaluated on numbers, entry by entry (the reference: plain NumPy semantics)."""
    rows = [np.asarray(fn(row), dtype=float) for row in x]
    return list(np.array(rows).T)


@needs_cc
@settings(max_examples=8, deadline=None)
@given(steps_strategy)
def test_random_graphs_compiled_c_agrees(steps):
    fn = program(steps)
    x = RNG.uniform(-2, 2, (37, 3))  # not a multiple of the vector width: the loop's remainder runs too
    f_c = compile(fn, inputs={"x": "vector"}, backend="c", name="random_graph")
    f_np = compile(fn, inputs={"x": "vector"}, backend="numpy", name="random_graph")
    np.testing.assert_allclose(f_c(x), f_np(x), rtol=1e-12, atol=1e-12)


# ------------------------------------------------------------------ library algorithms, compiled
ALGORITHMS = {
    "point": (lambda x: cga.point(x), {"x": "vector"}, lambda: (RNG.standard_normal((50, 3)),)),
    "sphere_meet": (lambda a, b: cga.point(a) ^ cga.point(b) ^ cga.e0 ^ cga.einf,
                    {"a": "vector", "b": "vector"}, lambda: RNG.standard_normal((2, 50, 3))),
    # sec. 6.2.3: a point of sphere ^ sphere ^ plane (NaN where they do not meet: allclose treats NaN as equal)
    "dissect": (lambda a, b: cga.down(cga.dissect(cga.sphere(a, 1.5) ^ cga.sphere(b, 1.2) ^ cga.plane([0, 0, 1], 0.1),
                                                  strict=False)[1]),
                {"a": "vector", "b": "vector"}, lambda: RNG.standard_normal((2, 50, 3))),
    "motor": (lambda p, phi, t: cga.apply(cga.translator(t) * cga.rotor([0, 0, 1], phi), cga.point(p)),
              {"p": "vector", "phi": "scalar", "t": "vector"},
              lambda: (RNG.standard_normal((50, 3)), RNG.uniform(0, 6, 50), RNG.standard_normal((50, 3)))),
}


@pytest.mark.parametrize("backend", ["numpy", pytest.param("c", marks=needs_cc)])
@pytest.mark.parametrize("name", sorted(ALGORITHMS))
def test_library_algorithms_compiled_agree_with_interpreted(name, backend):
    fn, inputs, make = ALGORITHMS[name]
    args = make()
    f = compile(fn, inputs=inputs, backend=backend, name=name)
    got, expected = f(*args), fn(*args)
    if isinstance(expected, cgalab.MultiVector):
        assert set(got.type.names) <= set(expected.type.names)
        got, expected = got.to_dense(), expected.to_dense()
    np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("backend", ["numpy", pytest.param("c", marks=needs_cc)])
def test_arm7_compiled_agrees_with_interpreted(backend):
    from cgalab.kinematics import arm7

    n = 20000
    d1, d2 = 1.0, 0.8
    direction = RNG.standard_normal((n, 3))
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    wrist = direction * RNG.uniform(0.1, 1.9, n)[:, None]  # about 10% out of reach: NaN with valid False
    phi = RNG.uniform(0, 2 * np.pi, n)
    ref = arm7.solve(wrist, phi, d1, d2, backend="interpreted")
    got = arm7.solve(wrist, phi, d1, d2, backend=backend)
    np.testing.assert_array_equal(got.valid, ref.valid)
    for field in ("shoulder", "elbow", "elbow_point", "elbow_angle"):
        a, b = np.asarray(getattr(ref, field)), np.asarray(getattr(got, field))
        np.testing.assert_array_equal(np.isnan(a), np.isnan(b))
        error = np.abs(a - b).reshape(n, -1).max(axis=1)[ref.valid]
        # the trig-free half angles sqrt((1 -+ c)/2) amplify rounding where c is near 1, and a nearly stretched
        # arm's elbow circle is tiny (arm7's docstring: about 1e-8 there): 99.9% of entries agree to 1e-12
        assert np.quantile(error, 0.999) < 1e-12 and error.max() < 1e-8, field
    _, reached = arm7.forward(np.nan_to_num(got.shoulder), np.nan_to_num(got.elbow), d1, d2)
    assert np.abs(reached - wrist)[got.valid].max() < 1e-10


# ------------------------------------------------------------------ the C: standalone, warnings as errors
@needs_cc
@pytest.mark.skipif(not shutil.which("gcc"), reason="no gcc")
def test_a_pad_that_is_not_a_power_of_two_dividing_a_block_is_refused_at_build(tmp_path):
    """The blocks' entry counts are masked to whole groups of CGALAB_PAD (emit_c._WHOLE_GROUPS): a pad for which
    the mask is wrong stops the build with a message, never computes wrong entries."""
    f = compile(lambda x: x * 2.0, inputs={"x": "vector"}, name="pad_checked")
    source = tmp_path / "pad.c"
    source.write_text(f.source("c"))
    for pad, builds in ((3, False), (16, True), (128, False), (4, True)):
        done = subprocess.run(["gcc", "-std=c99", "-O0", f"-DCGALAB_PAD={pad}", "-c", str(source), "-o",
                               str(tmp_path / "pad.o")], capture_output=True, text=True)
        assert (done.returncode == 0) == builds, (pad, done.stderr)
        assert builds or "power of two that divides" in done.stderr


def test_emitted_c_is_strict_c99_and_runs_standalone(tmp_path):
    f = compile(lambda v: cga.apply(v, cga.e1), inputs={"v": multivector(CGA, QUATERNION)}, name="apply_versor")
    source = tmp_path / "apply_versor.c"
    source.write_text(f.source("c") + """
#include <stdio.h>
int main(void) {
    const double v[8] = {0.6, 0.0, 0.8, 0.0,   1.0, 2.0, 3.0, 4.0};
    double out[6];
    apply_versor_batch(2, v, out);
    for (int k = 0; k < 6; k++) printf("%.17g\\n", out[k]);
    return 0;
}
""")
    compilers = [c for c in (shutil.which("gcc"), shutil.which("clang")) if c]
    for cc in compilers:
        for extra in ([], ["-DCGALAB_LIBMVEC", "-fno-builtin-sin", "-fno-builtin-cos"]):
            exe = tmp_path / f"run_{os.path.basename(cc)}{len(extra)}"
            subprocess.run([cc, "-std=c99", "-Wall", "-Wextra", "-Werror", "-O2", "-fopenmp-simd", *extra,
                            str(source), "-o", str(exe), "-lm"], check=True, capture_output=True)
            printed = np.array(subprocess.run([str(exe)], check=True, capture_output=True, text=True)
                               .stdout.split(), dtype=float)
            q = np.array([[0.6, 0.0, 0.8, 0.0], [1.0, 2.0, 3.0, 4.0]])
            expected = cga.apply(CGA.multivector(q, blades=QUATERNION), cga.e1).to_array().ravel()
            np.testing.assert_allclose(printed, expected, atol=1e-14)


@needs_cc
def test_batch_loop_vectorises(tmp_path):
    """gcc reports the arm IK's batch loop as vectorised (SIMD sin/cos/acos, no scalar libm in the loop)."""
    from cgalab.kinematics import arm7

    source = tmp_path / "arm7.c"
    source.write_text(arm7._compiled(False, "c").source("c", uniform=("d1", "d2")))
    flags, libs = jit.build_flags()
    if "gcc" not in os.path.basename(jit.find_compiler()) and not shutil.which("gcc"):
        pytest.skip("the vectorisation report is gcc's")
    done = subprocess.run([shutil.which("gcc"), *flags, "-fopt-info-vec-optimized", str(source), "-o",
                           str(tmp_path / "arm7.so"), *libs], capture_output=True, text=True, check=True)
    assert "loop vectorized" in done.stderr
    if jit.libmvec():
        symbols = subprocess.run(["nm", "-D", str(tmp_path / "arm7.so")], capture_output=True, text=True).stdout
        assert "_ZGV" in symbols and "acos" in symbols  # glibc's vector acos, sin, cos


# ------------------------------------------------------------------ JIT: cache, threads, fallback, names
@needs_cc
def test_jit_caches_by_content_and_is_thread_safe():
    source = compile(lambda x: x * 2.0 + 1.0, inputs={"x": "scalar"}, name="twice_plus_one").source("c")
    first = jit.build(source)
    stamp = first.stat().st_mtime_ns
    assert jit.build(source) == first and first.stat().st_mtime_ns == stamp  # no rebuild
    assert jit.build(source + "\n/* other */\n") != first
    results, errors = [], []

    def work():
        try:
            f = compile(lambda x: x * 3.0 - 1.0, inputs={"x": "scalar"}, name="thrice", backend="c")
            results.append(f(np.arange(5.0)))
        except Exception as error:  # pragma: no cover - reported below
            errors.append(error)

    threads = [threading.Thread(target=work) for _ in range(6)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors and len(results) == 6
    for r in results:
        np.testing.assert_array_equal(r, np.arange(5.0) * 3 - 1)


def test_fallback_to_numpy_without_a_compiler(monkeypatch):
    monkeypatch.delenv("CC", raising=False)
    monkeypatch.setenv("PATH", "")  # neither gcc, cc nor clang
    with pytest.warns(UserWarning, match="no C compiler"):
        f = compile(lambda x: np.sqrt(x), inputs={"x": "scalar"})
    assert f.backend == "numpy"
    np.testing.assert_allclose(f(np.array([4.0, 9.0])), [2.0, 3.0])
    with pytest.raises(jit.CompilerError, match="no C compiler"):
        jit.build("int x;")


def test_compiler_env_is_never_run_through_a_shell(monkeypatch, tmp_path):
    monkeypatch.setenv("CC", f"gcc; touch {tmp_path}/owned")
    assert jit.find_compiler() is None  # not a program: no compiler, rather than a shell command
    assert not (tmp_path / "owned").exists()


@pytest.mark.parametrize("name", ["x; rm -rf /", "_private", "a b", "1x"])
def test_names_must_be_identifiers(name):
    with pytest.raises(CGAError, match="identifiers|identifier"):
        compile(lambda **kw: kw[name] * 2.0, inputs={name: "scalar"}, backend="numpy")


def test_bad_calls_name_the_problem():
    f = compile(lambda x, s: x * s, inputs={"x": "vector", "s": "scalar"}, backend="numpy")
    with pytest.raises(BatchShapeError, match="'x' must have shape"):
        f(np.zeros((4, 2)), 1.0)
    with pytest.raises(CGAError, match="missing inputs"):
        f(np.zeros(3))
    with pytest.raises(CGAError, match="no input 'y'"):
        f(np.zeros(3), 1.0, y=2)
    with pytest.raises(BatchShapeError, match="do not broadcast"):
        f(np.zeros((4, 3)), np.ones(5))
    rotate = compile(lambda q: cga.apply(q, cga.e1), inputs={"q": multivector(CGA, QUATERNION)}, backend="numpy")
    q = CGA.multivector([0.6, 0.0, 0.8, 0.0], blades=QUATERNION)
    np.testing.assert_allclose(rotate(q).to_array(), cga.apply(q, cga.e1).to_array(), atol=1e-15)
    with pytest.raises(CGAError, match=r"blades \['e1'\] outside its declared type"):
        rotate(q + cga.e1)
    with pytest.raises(CGAError, match="not parameters"):
        compile(lambda x: x, inputs={"y": "scalar"})
    with pytest.raises(CGAError, match="unknown spec"):
        compile(lambda x: x, inputs={"x": "matrix"})


def test_python_branches_on_traced_values_are_refused():
    def branchy(x):
        return x if x > 0 else -x

    with pytest.raises(TracingError, match="where"):
        trace(branchy, {"x": "scalar"})


def test_tracing_turns_the_value_checks_off_and_inputs_are_symbolic():
    seen = []

    def kernel(x, p):
        seen.append((checks_apply(np.ones(3)), is_symbolic(x), is_symbolic(p.values)))
        return p * x

    trace(kernel, {"x": "scalar", "p": multivector(CGA, "e1 e2")})
    assert seen == [(False, True, True)]
    assert checks_apply(np.ones(3))  # on again after the trace


def test_batches_and_uniform_inputs_broadcast_like_numpy():
    f = compile(lambda x, s: x * s, inputs={"x": "vector", "s": "scalar"}, name="scale")
    x, s = RNG.standard_normal((2, 5, 3)), RNG.standard_normal(5)
    np.testing.assert_allclose(f(x, s), x * s[:, None])
    np.testing.assert_allclose(f(x, 2.0), x * 2.0)  # s uniform over the batch
    np.testing.assert_allclose(f(np.ones(3), 2.0), 2.0 * np.ones(3))  # no batch at all


# ------------------------------------------------------------------ JavaScript
@pytest.mark.skipif(shutil.which("node") is None, reason="no Node.js")
def test_javascript_agrees(tmp_path):
    from cgalab.algebra.numeric import where

    fn = lambda x, s: where(s > 0, np.sqrt(np.sum(x * x)) * s, np.arctan2(x[0], x[1]))  # noqa: E731
    f = compile(fn, inputs={"x": "vector", "s": "scalar"}, backend="numpy", name="js_kernel")
    script = tmp_path / "run.js"
    script.write_text(f.source("js") + "console.log(JSON.stringify([js_kernel([1, 2, 2], 3).out, "
                                       "js_kernel([1, 2, 2], -1).out]));\n")
    printed = subprocess.run(["node", str(script)], check=True, capture_output=True, text=True).stdout
    np.testing.assert_allclose(eval(printed), [9.0, np.arctan2(1, 2)], rtol=1e-15)  # noqa: S307


# ------------------------------------------------------------------ the command line
def test_cgalab_compile_command(tmp_path, capsys):
    from cgalab.cli import main

    script = tmp_path / "kernels.py"
    script.write_text("from cgalab import CGA, compile, cga\nfrom cgalab.compiler import multivector\n\n"
                      "@compile(inputs={'q': multivector(CGA, '1 e3^e2 e1^e3 e2^e1')}, backend='numpy')\n"
                      "def apply_versor(q):\n    return cga.apply(q, cga.e1)\n")
    for target, marker in (("c", "void apply_versor_batch("), ("numpy", "def apply_versor("),
                           ("js", "function apply_versor(")):
        out = tmp_path / f"out.{target}"
        assert main(["compile", str(script), "--target", target, "-o", str(out)]) == 0
        assert marker in out.read_text()
    assert main(["compile", "arm7", "--target", "c"]) == 0
    assert "void arm7_solve_batch(" in capsys.readouterr().out
    assert main(["compile", str(tmp_path / "missing.py")]) == 2
    assert "No such file" in capsys.readouterr().err


# ---------------------------------------------------------------------------------------------------- reductions
def _moments(x, origin, w):
    y = x - origin
    return {"count": w, "first": w * y, "second": w * np.sum(y * y)}


@pytest.mark.parametrize("backend", ["c", "numpy"])
def test_reduce_sums_over_the_items_of_each_group(backend):
    kernel = cgalab.compile(_moments, inputs={"x": "vector", "origin": "vector", "w": "scalar"},
                            reduce=("x", "w"), backend=backend, name=f"moments_{backend}")
    x = RNG.standard_normal((4, 3, 2500, 3))
    w = RNG.uniform(0, 1, (4, 3, 2500))
    origin = RNG.standard_normal((4, 3, 3))
    y = x - origin[..., None, :]
    expected = {"count": w.sum(-1), "first": np.einsum("...n,...ni->...i", w, y),
                "second": np.einsum("...n,...ni,...ni->...", w, y, y)}
    for per_group in (origin, origin[0, 0]):  # one origin per group, or one for all (uniform)
        got = kernel(x, per_group, w)
        if per_group.ndim == 1:
            y1 = x - per_group
            expected = {"count": w.sum(-1), "first": np.einsum("...n,...ni->...i", w, y1),
                        "second": np.einsum("...n,...ni,...ni->...", w, y1, y1)}
        for key, value in expected.items():
            assert got[key].shape == value.shape
            np.testing.assert_allclose(got[key], value, rtol=1e-12)
    empty = kernel(np.zeros((0, 3)), origin[0, 0], np.zeros(0))
    assert empty["count"] == 0 and np.all(empty["first"] == 0)


def test_reduce_sums_accurately_in_blocks():
    kernel = cgalab.compile(lambda x: x, inputs={"x": "scalar"}, reduce="x", backend="c", name="plain_sum")
    values = RNG.uniform(0, 1, 3 * 10**6) + 1e3
    assert "reduction(+:a0)" in kernel.source("c")
    exact = math.fsum(values)
    assert abs(float(kernel(values)) - exact) <= 1e-14 * exact


def test_reduce_rejects_bad_calls():
    with pytest.raises(CGAError, match="not inputs"):
        cgalab.compile(lambda x: x, inputs={"x": "scalar"}, reduce=("y",))
    kernel = cgalab.compile(lambda x, o: x - o, inputs={"x": "vector", "o": "vector"}, reduce=("x",), backend="c",
                            name="shifted_sum")
    with pytest.raises(BatchShapeError, match="summed over"):
        kernel(np.zeros(3), np.zeros(3))
    with pytest.raises(BatchShapeError, match="do not broadcast"):
        kernel(np.zeros((2, 10, 3)), np.zeros((3, 3)))


def test_a_sphere_of_a_traced_radius_compiles():
    """cga.sphere's radius check is for numbers; a traced radius passes it (it was a bare ValueError)."""
    f = compile(lambda c, r: cga.sphere(c, r), inputs={"c": "vector", "r": "scalar"}, backend="numpy", name="ball")
    got = f(np.array([[1.0, 0.0, 0.0], [0.0, 2.0, 0.0]]), np.array([2.0, 1.0]))
    assert np.all(got.isclose(cga.sphere([[1.0, 0.0, 0.0], [0.0, 2.0, 0.0]], np.array([2.0, 1.0]))))
    with pytest.raises(Exception, match="radius must be >= 0"):
        cga.sphere([0.0, 0.0, 0.0], -1.0)
