"""The languages' table (compiler/targets.py): every operation of the graph has a form in every target, and each
form computes what the graph's reference (graph.evaluate_op, NumPy's IEEE semantics) computes, NaN, infinities
and signed zeros included."""

from __future__ import annotations

import json
import shutil
import subprocess

import numpy as np
import pytest

from cgalab.compiler import emit_js, jit
from cgalab.compiler.graph import OPS, Builder, Graph, Leaf, Op, evaluate_op
from cgalab.compiler.program import Program
from cgalab.compiler.runners import CRunner, NumpyRunner
from cgalab.compiler.targets import COMPUTED, TARGETS
from cgalab.errors import NotSupportedError

# every pairing of these, as the operands of each operation (and the first as select's condition)
SPECIAL = np.array([0.0, -0.0, 1.0, -1.0, 0.5, -2.5, 3.0, np.inf, -np.inf, np.nan])


def one_op(op: Op) -> Graph:
    """A graph of ``op`` on the inputs a, b, c (as many as it takes), its result the output."""
    builder = Builder(share=False, fold=False, identities=False)
    names = ["a", "b", "c"][:op.arity]
    node = builder.op(op, *(builder.input(name, ()) for name in names))
    return Graph(builder.nodes, [Leaf(name, (), (k,)) for k, name in enumerate(names)], [Leaf("out", (), (node,))],
                 name=f"single_{op.value}")


def operands(arity: int) -> list[np.ndarray]:
    grid = np.meshgrid(*([SPECIAL] * arity), indexing="ij")
    return [g.ravel() for g in grid]


BOOLEAN_OPERANDS = (Op.AND, Op.OR, Op.NOT)  # (and select's condition): booleans, 0 / 1 in the graph
TRANSCENDENTAL = (Op.SIN, Op.COS, Op.TAN, Op.ASIN, Op.ACOS, Op.ATAN, Op.ATAN2, Op.EXP, Op.LOG, Op.POW)


def cases(op: Op) -> tuple[list[np.ndarray], np.ndarray]:
    """(the operands, the reference's results): booleans as 0 / 1 where the operation takes them."""
    args = operands(op.arity)
    flags = [op in BOOLEAN_OPERANDS or (op == Op.SELECT and k == 0) for k in range(op.arity)]
    args = [(a != 0).astype(float) if flag else a for a, flag in zip(args, flags)]
    reference = [a != 0 if flag else a for a, flag in zip(args, flags)]
    return args, np.asarray(evaluate_op(op, *reference), dtype=float)


def same(got: np.ndarray, want: np.ndarray, op: Op) -> None:
    """Equal, NaN where the reference is NaN, signed zeros alike; the transcendental functions to 1 ulp."""
    got = np.asarray(got, dtype=float)
    if op in TRANSCENDENTAL:  # (libm's, libmvec's and V8's may differ from NumPy's in the last bit)
        np.testing.assert_allclose(got, want, rtol=3e-16, atol=0, equal_nan=True, err_msg=str(op))
        return
    assert np.array_equal(got, want, equal_nan=True), op
    numbers = ~np.isnan(want)
    assert np.array_equal(np.signbit(got[numbers]), np.signbit(want[numbers])), f"{op}: signed zeros"


def test_every_operation_has_a_form_in_every_target_and_the_enum_is_the_table():
    assert {op.value for op in Op} == set(OPS) and all(OPS[op] == (op.arity, op.dtype) for op in Op)
    for target in TARGETS.values():
        missing = [op.value for op in COMPUTED if op not in target.forms]
        assert not missing, f"{target.name} has no form for {missing}"
        for op in COMPUTED:  # a form names exactly its arguments
            assert all(f"{{{k}}}" in target.forms[op] for k in range(op.arity)), (target.name, op)
            assert f"{{{op.arity}}}" not in target.forms[op], (target.name, op)
    with pytest.raises(NotSupportedError, match="C emitter has no form for operation 'cube'"):
        TARGETS["c"].expression("cube", ["t0"])


@pytest.mark.parametrize("op", COMPUTED, ids=str)
def test_numpy_and_c_forms_compute_the_reference(op):
    program = Program(one_op(op), one_op(op))
    args, want = cases(op)
    batches = [a.shape for a in args]
    same(NumpyRunner(program).batch(args, batches, args[0].shape)[0], want, op)
    if jit.find_compiler():
        same(CRunner(program).batch(args, batches, args[0].shape)[0], want, op)


def _js(value: float) -> object:
    return None if np.isnan(value) else "-0" if value == 0 and np.signbit(value) else \
        float(value) if np.isfinite(value) else ("inf" if value > 0 else "-inf")


@pytest.mark.skipif(shutil.which("node") is None, reason="no Node.js")
def test_javascript_forms_compute_the_reference(tmp_path):
    lines = ["const decode = v => v === null ? NaN : v === 'inf' ? Infinity : v === '-inf' ? -Infinity : "
             "v === '-0' ? -0 : v;",
             "const encode = v => typeof v === 'boolean' ? +v : Number.isNaN(v) ? null : v === Infinity ? 'inf' : "
             "v === -Infinity ? '-inf' : Object.is(v, -0) ? '-0' : v;",
             "const results = {};"]
    wanted = {}
    for op in COMPUTED:
        graph = one_op(op)
        args, wanted[op.value] = cases(op)
        flags = [op in BOOLEAN_OPERANDS or (op == Op.SELECT and k == 0) for k in range(op.arity)]
        columns = json.dumps([[_js(v) for v in a] for a in args])
        inputs = ", ".join(f"{'decode(c[{k}][i]) !== 0' if flag else f'decode(c[{k}][i])'}".format(k=k)
                           for k, flag in enumerate(flags))
        lines += [emit_js.emit(graph),
                  f"{{ const c = {columns}; results[{json.dumps(op.value)}] = "
                  f"c[0].map((_, i) => encode({graph.name}({inputs}).out)); }}"]
    lines.append("console.log(JSON.stringify(results));")
    script = tmp_path / "forms.js"
    script.write_text("\n".join(lines))
    printed = json.loads(subprocess.run(["node", str(script)], check=True, capture_output=True, text=True).stdout)
    decode = {None: np.nan, "inf": np.inf, "-inf": -np.inf, "-0": -0.0}
    for op in COMPUTED:
        got = np.array([decode[v] if v is None or isinstance(v, str) else v for v in printed[op.value]], float)
        same(got, wanted[op.value], op)
