"""The user's names cannot break the emitted code: an input named like a global of the target (``np``,
``Math``), a builtin, a temporary or a keyword works on every target; a kernel name no target can carry is an
error when compiling, naming it."""

from __future__ import annotations

import json
import shutil
import subprocess

import numpy as np
import pytest

from cgalab.algebra.numeric import where
from cgalab.compiler import InvalidNameError, compile
from cgalab.errors import CGAError

RNG = np.random.default_rng(5)
needs_node = pytest.mark.skipif(shutil.which("node") is None, reason="no Node.js")
needs_cc = pytest.mark.skipif(shutil.which("gcc") is None and shutil.which("cc") is None, reason="no C compiler")

# globals of the emitted NumPy and JavaScript, builtins, the emitters' own locals, keywords of both languages
VECTORS = ("np", "numpy", "Math", "float", "batch", "t0", "class", "function")
SCALARS = ("math", "Number", "NaN", "Infinity", "bool", "t1", "var", "arguments")


def _shadowing(**values):
    """Every input used, through sqrt, atan2, a comparison and infinite and NaN constants."""
    total = 0.0
    for name in VECTORS:
        total = total + np.sqrt(np.sum(values[name] * values[name], axis=-1) + 1.0)
    for name in SCALARS:
        total = total + np.arctan2(values[name], 2.0) * values[name]
    return {"np": total, "Math": np.minimum(total, np.inf), "float": where(total > 1e300, np.nan, total) + 1.0,
            "t0": total > 3.0}


def _reference(values):
    with np.errstate(invalid="ignore"):
        return _shadowing(**values)


@pytest.fixture(scope="module")
def kernel():
    inputs = {**{name: "vector" for name in VECTORS}, **{name: "scalar" for name in SCALARS}}
    return compile(_shadowing, inputs=inputs, backend="numpy", name="shadowing")


def _values(n=None):
    batch = () if n is None else (n,)
    return {**{name: RNG.standard_normal(batch + (3,)) for name in VECTORS},
            **{name: RNG.standard_normal(batch) for name in SCALARS}}


@pytest.mark.parametrize("backend", ["numpy", pytest.param("c", marks=needs_cc)])
def test_inputs_named_like_globals_builtins_and_keywords_work(backend, tmp_path, monkeypatch):
    monkeypatch.setenv("CGALAB_CACHE", str(tmp_path))
    inputs = {**{name: "vector" for name in VECTORS}, **{name: "scalar" for name in SCALARS}}
    f = compile(_shadowing, inputs=inputs, backend=backend, name="shadowing")
    values = _values(7)
    got, expected = f(**values), _reference(values)
    for key in expected:
        np.testing.assert_allclose(got[key], expected[key], rtol=1e-13)


@needs_node
def test_inputs_named_like_globals_and_reserved_words_work_in_javascript(kernel, tmp_path):
    values = _values()
    arguments = [values[leaf.name].tolist() for leaf in kernel.graph.inputs]
    script = tmp_path / "run.js"
    # as the viewer's page runs it: the source inside a Function body, which returns the kernel
    script.write_text(f"const kernel = new Function({json.dumps(kernel.source('js'))} + '\\nreturn shadowing;')();\n"
                      f"console.log(JSON.stringify(kernel(...{json.dumps(arguments)})));\n")
    printed = json.loads(subprocess.run(["node", str(script)], check=True, capture_output=True, text=True).stdout)
    expected = _reference(values)
    assert set(printed) == set(expected)
    for key in ("np", "Math", "float"):
        np.testing.assert_allclose(printed[key], expected[key], rtol=1e-13)
    assert printed["t0"] == bool(expected["t0"])


@pytest.mark.parametrize("name", ["np", "numpy", "math", "float", "len", "batch", "t0", "_fill"])
def test_kernels_named_like_globals_and_builtins_work(name):
    f = compile(lambda x: np.sqrt(x * x + 1.0) * 2.0, inputs={"x": "vector"}, backend="numpy", name=name)
    x = RNG.standard_normal((4, 3))
    np.testing.assert_allclose(f(x), np.sqrt(x * x + 1.0) * 2.0, rtol=1e-15)
    assert f.source("js").count(f"function {name}(") == 1


@pytest.mark.parametrize("name", ["class", "def", "None", "lambda", "return", "Math", "NaN", "delete", "function",
                                  "a b", "1x", "", "x-y"])
@pytest.mark.parametrize("backend", ["numpy", "c"])
def test_kernel_names_no_target_can_carry_fail_when_compiling(name, backend):
    with pytest.raises(InvalidNameError, match=f"got {name!r}") as caught:
        compile(lambda x: x * 2.0, inputs={"x": "scalar"}, backend=backend, name=name)
    assert isinstance(caught.value, CGAError) and isinstance(caught.value, ValueError)


def test_outputs_of_the_same_name_stay_apart():
    """Two dicts of a tuple may share a key: each output is still its own array, in every target."""
    f = compile(lambda x: ({"a": x + 1.0}, {"a": x * 3.0}), inputs={"x": "scalar"}, backend="numpy", name="twins")
    first, second = f(np.arange(3.0))
    np.testing.assert_array_equal(first["a"], [1.0, 2.0, 3.0])
    np.testing.assert_array_equal(second["a"], [0.0, 3.0, 6.0])
    assert [leaf.name for leaf in f.graph.outputs] == ["a", "a_2"]
