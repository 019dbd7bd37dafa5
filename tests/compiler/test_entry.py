"""The CPython entry point of a compiled kernel (compiler/emit_cpython.py): one entry per call without ctypes.

It is only ever a shortcut: for the inputs it takes, the same bits and types as the general path (which runs the
same ``NAME_batch`` on one entry); for anything else None, so that the general path broadcasts, converts or raises.
"""

from __future__ import annotations

import sys
import tracemalloc

import numpy as np
import pytest

from cgalab import compile
from cgalab.algebra import CGA
from cgalab.compiler import jit, multivector
from cgalab.errors import ParameterError

needs_gcc = pytest.mark.skipif(not jit.find_compiler(), reason="no C compiler")
needs_headers = pytest.mark.skipif(jit.python_includes() is None, reason="no Python.h / NumPy headers")
pytestmark = [needs_gcc, needs_headers]


def mixed(x, s, m):
    """Outputs of every kind: an array, one number, a boolean, a boolean array, nested in a dict and a tuple."""
    return {"scaled": x * s, "length": np.sqrt(np.sum(x * x)), "first": x[0] > s,
            "pair": (m @ x, np.stack([x[0] > 0.0, x[1] > 0.0, x[2] > 0.0]))}


@pytest.fixture(scope="module")
def kernel():
    return compile(mixed, inputs={"x": "vector", "s": "scalar", "m": (3, 3)}, backend="c", name="entry_mixed")


def general(kernel, *args):
    """The general path's answer for one entry: a batch of one (broadcast, ctypes, NAME_batch), unbatched."""
    batched = kernel(*(np.asarray(a)[None] for a in args))
    return {"scaled": batched["scaled"][0], "length": batched["length"][0], "first": batched["first"][0],
            "pair": (batched["pair"][0][0], batched["pair"][1][0])}


def leaves(value):
    return [value["scaled"], value["length"], value["first"], *value["pair"]]


def test_one_entry_gives_the_general_paths_bits_and_types(kernel):
    rng = np.random.default_rng(5)
    for _ in range(20):
        x, s, m = rng.normal(size=3), float(rng.normal()), rng.normal(size=(3, 3))
        fast, slow = kernel(x, s, m), general(kernel, x, s, m)
        assert kernel._entry is not None  # the first one-entry call looked the entry point up
        for a, b in zip(leaves(fast), leaves(slow)):
            assert type(a) is type(b) and np.shape(a) == np.shape(b)
            assert np.array_equal(a, b)
    assert type(fast["length"]) is np.float64 and type(fast["first"]) is np.bool_
    assert fast["pair"][1].dtype == bool and fast["scaled"].flags.writeable


@pytest.mark.parametrize("args", [
    ([1.0, 2.0, 3.0], 2.0, np.eye(3)),  # a list
    (np.ones(3, dtype=np.float32), 2.0, np.eye(3)),  # another dtype
    (np.ones((1, 3)), 2.0, np.eye(3)),  # a batch of one: the answer has a batch axis
    (np.ones(6)[::2], 2.0, np.eye(3)),  # not contiguous
    (np.ones(3).astype(">f8"), 2.0, np.eye(3)),  # not in native byte order
    (np.ones(3), "2", np.eye(3)),  # not a number
    (np.ones(3), 2 ** 2000, np.eye(3)),  # an int beyond float
    (np.ones(3), 2.0),  # too few
])
def test_what_is_not_one_entry_of_float64_is_declined_and_the_general_path_answers(kernel, args):
    entry = kernel.entry()
    assert entry(*args) is None
    if len(args) == 3 and not isinstance(args[1], str) and not (isinstance(args[1], int) and args[1] > 1e308):
        result = kernel(*args)  # the general path: converted or broadcast as ever
        assert np.array_equal(np.asarray(result["scaled"]).reshape(-1, 3)[0], np.asarray(args[0], float).ravel()[:3] * 2)


def test_python_ints_numpy_scalars_and_zero_d_arrays_are_numbers(kernel):
    entry, x, m = kernel.entry(), np.array([1.0, -2.0, 3.0]), np.eye(3)
    expected = entry(x, 2.0, m)
    for s in (2, np.float64(2.0), np.array(2.0)):
        assert all(np.array_equal(a, b) for a, b in zip(entry(x, s, m), expected))


def test_checked_declines_what_is_not_finite(kernel):
    checked, x, m = kernel.entry(checked=True), np.array([1.0, 2.0, 3.0]), np.eye(3)
    assert checked(x, 2.0, m) is not None
    for bad in (np.array([1.0, np.nan, 3.0]), np.array([np.inf, 0.0, 0.0])):
        assert checked(bad, 2.0, m) is None and kernel.entry()(bad, 2.0, m) is not None
    assert checked(x, float("nan"), m) is None


def test_an_entry_point_keeps_no_references_and_leaks_nothing(kernel):
    entry, x, m = kernel.entry(), np.array([1.0, 2.0, 3.0]), np.eye(3)
    before = sys.getrefcount(x), sys.getrefcount(m)
    result = entry(x, 2.0, m)
    assert (sys.getrefcount(x), sys.getrefcount(m)) == before
    arrays = [k for k, value in enumerate(result) if isinstance(value, np.ndarray)]
    assert len(arrays) == 3
    assert [sys.getrefcount(result[k]) for k in arrays] == [2, 2, 2]  # the tuple's (and the argument's) alone
    for _ in range(100):
        entry(x, 2.0, m)
    tracemalloc.start()
    first = tracemalloc.take_snapshot()
    for _ in range(20000):
        entry(x, 2.0, m)
    grown = sum(stat.size_diff for stat in tracemalloc.take_snapshot().compare_to(first, "filename"))
    tracemalloc.stop()
    assert grown < 20000  # 20,000 calls of 5 outputs each: a leak would be megabytes


def test_multivector_inputs_take_the_general_path():
    vector = multivector(CGA, ("e1", "e2", "e3"))
    f = compile(lambda v: v * 2.0, inputs={"v": vector}, backend="c", name="entry_doubled")
    v = CGA.multivector([1.0, 2.0, 3.0], blades=("e1", "e2", "e3"))
    assert f(v).isclose(v * 2.0)  # a MultiVector is no entry of float64: declined, then the rows path
    assert f.entry()(v) is None
    coefficients = np.array([1.0, 2.0, 3.0])
    assert np.array_equal(f.entry()(coefficients)[0], coefficients * 2.0)  # its coefficients are one


def test_without_the_headers_there_is_no_entry_point_and_calls_still_work(monkeypatch):
    monkeypatch.setattr(jit, "python_includes", lambda: None)
    f = compile(lambda x: x * 3.0, inputs={"x": "vector"}, backend="c", name="entry_headless")
    assert f.entry() is None
    assert np.array_equal(f(np.array([1.0, 2.0, 3.0])), [3.0, 6.0, 9.0])
    assert np.array_equal(f(np.ones((70, 3))), np.full((70, 3), 3.0))  # the loops through ctypes
    assert "Python.h" not in f.runner.library_source()


def test_the_loops_part_function_refuses_arrays_it_could_overrun(kernel):
    """``part`` (how the runner calls every batch) checks what it is given: no misuse writes out of bounds."""
    module = kernel.runner._module(frozenset(), "batch")
    x, s, m = np.ones((4, 3)), np.ones(4), np.ones((4, 3, 3))
    outputs = [np.empty((4, 3)), np.empty(4), np.empty(4), np.empty((4, 3)), np.empty((4, 3))]
    module.part(0, 4, x, s, m, *outputs)
    assert np.array_equal(outputs[0], x)
    for bad in ([np.ones((3, 3)), s, m, *outputs],  # too short for stop = 4
                [x.astype(np.float32), s, m, *outputs],  # not float64
                [np.ones((4, 6))[:, ::2], s, m, *outputs],  # not contiguous
                [x, s, m, *outputs[:-1], np.empty((4, 3))[::-1]]):  # a reversed output
        with pytest.raises(ValueError, match="part: an array"):
            module.part(0, 4, *bad)
    readonly = np.empty((4, 3))
    readonly.flags.writeable = False
    with pytest.raises(ValueError, match="writable"):
        module.part(0, 4, x, s, m, *outputs[:-1], readonly)
    with pytest.raises(TypeError, match="arguments"):
        module.part(0, 4, x)
    with pytest.raises(ValueError, match="stop < start"):
        module.part(3, 1, x, s, m, *outputs)


def test_the_numpy_backend_and_reductions_have_no_entry_point():
    assert compile(lambda x: x * 3.0, inputs={"x": "vector"}, backend="numpy").entry() is None
    total = compile(lambda x: x * 3.0, inputs={"x": "vector"}, backend="c", reduce=("x",), name="entry_sum")
    assert total.entry() is None
    assert np.array_equal(total(np.ones((4, 3))), [12.0, 12.0, 12.0])


def test_kernel_libraries_are_plain_c_and_one_module_calls_them_all(kernel):
    """The kernel's library has no Python.h (it builds as fast as plain C); one module, built once per interpreter
    and NumPy, calls every kernel's loops through their packed form."""
    source = kernel.runner.library_source()
    assert "Python.h" not in source and "numpy" not in source
    assert "void entry_mixed_batch(size_t n" in source and "void entry_mixed_batch_packed(size_t n" in source
    other = compile(lambda x: x * 2.0, inputs={"x": "vector"}, backend="c", name="entry_other")
    assert np.array_equal(other(np.ones(3)), [2.0, 2.0, 2.0])
    first, second = kernel.runner._module(frozenset(), "batch"), other.runner._module(frozenset(), "batch")
    assert type(first) is type(second) and type(first).__name__ == "Loop"
    with pytest.raises(ParameterError, match="no C function"):
        compile(lambda x: x, inputs={"x": "scalar"}, backend="numpy").c_function()


def test_a_loop_refuses_a_description_it_cannot_honour(kernel):
    loop_type = type(kernel.runner._module(frozenset(), "batch"))
    with pytest.raises(ValueError, match="null address"):
        loop_type(0, False, 1, (((3,), 0, False),), True)
    with pytest.raises(ValueError, match="more inputs than leaves"):
        loop_type(1, False, 2, (((3,), 0, False),), True)
    with pytest.raises(ValueError, match="too many axes or an unknown layout"):
        loop_type(1, False, 1, (((3,), 7, False),), True)
    with pytest.raises(ValueError, match="too many axes"):
        loop_type(1, False, 1, (((1,) * 9, 0, False),), True)
    with pytest.raises(ValueError, match="negative"):
        loop_type(1, False, 1, (((-3,), 0, False),), True)
    with pytest.raises(TypeError):
        loop_type(1, False, 1, ([3], 0, False), True)  # a leaf that is no tuple


@pytest.mark.parametrize("shape", ["tuple", "list", "dict", "bare", "multivector"])
def test_a_one_entry_call_returns_what_fn_returns_in_its_structure(shape):
    point = multivector(CGA, ("e1", "e2", "e3"))
    fns = {"tuple": lambda x: (x * 2.0, (np.sum(x),)), "list": lambda x: [x[0], x * 3.0],
           "dict": lambda x: {"a": x * 2.0, "n": {"sum": np.sum(x)}}, "bare": lambda x: x + 1.0,
           "multivector": lambda x: {"p": CGA.multivector(list(x), blades=("e1", "e2", "e3")) * 2.0, "x": x}}
    f = compile(fns[shape], inputs={"x": "vector"}, backend="c", name=f"entry_shape_{shape}")
    x = np.array([1.0, -2.0, 0.5])
    first, second = f(x), f(x)  # the general path's answer, then the entry point's
    assert f._entry is not None and type(first) is type(second)
    flat_first, flat_second = _flat(first), _flat(second)
    assert len(flat_first) == len(flat_second)
    for a, b in zip(flat_first, flat_second):
        assert type(a) is type(b)
        assert a.isclose(b) if hasattr(a, "isclose") else np.array_equal(a, b)
    if shape == "multivector":
        assert second["p"].type.names == point.blades and second["p"].isclose(CGA.multivector(x * 2.0, blades=point.blades))


def _flat(value):
    if isinstance(value, dict):
        return [leaf for key in value for leaf in [key, *_flat(value[key])]]
    if isinstance(value, (tuple, list)):
        return [leaf for item in value for leaf in _flat(item)]
    return [value]
