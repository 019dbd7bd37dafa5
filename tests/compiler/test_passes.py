"""Each optimisation pass on its own, on small graphs, against the graph's reference interpreter."""

from __future__ import annotations

import numpy as np
import pytest

from cgalab.compiler import passes
from cgalab.compiler.graph import Builder, Graph, Leaf, Traced

RNG = np.random.default_rng(3)


def raw_graph(fn, n_inputs=3):
    """Trace fn(x0, x1, ...) on scalars with every simplification off (what the passes must do)."""
    builder = Builder(share=False, fold=False, identities=False)
    xs = [Traced(builder, builder.input(f"x{k}", ())) for k in range(n_inputs)]
    out = fn(*xs)
    outs = out if isinstance(out, tuple) else (out,)
    nodes = tuple(o.index if isinstance(o, Traced) else builder.const(o) for o in outs)
    inputs = [Leaf(f"x{k}", (), (k,)) for k in range(n_inputs)]
    return Graph(builder.nodes, inputs, [Leaf("out", (len(nodes),), nodes)])


def values(n_inputs=3, size=50):
    return {f"x{k}": RNG.uniform(0.5, 2.0, size) for k in range(n_inputs)}


def assert_same(before, after):
    v = values(len(before.inputs))
    for a, b in zip(before.evaluate(v), after.evaluate(v)):
        np.testing.assert_allclose(np.broadcast_to(b, np.shape(a)), a, rtol=1e-13, atol=1e-13)


def ops(graph):
    return [n.op for n in graph.nodes if n.op not in ("input", "const")]


def test_fold_constants():
    g = raw_graph(lambda x, y, z: x * (Traced.__add__(Traced(x.builder, x.builder.const(2.0)), 3.0)))
    folded = passes.eliminate_dead(passes.fold_constants(g))
    assert ops(folded) == ["mul"]
    assert_same(g, folded)


def test_eliminate_zeros():
    g = raw_graph(lambda x, y, z: x * 0.0 + y * 1.0 - 0.0 * z + (-z) * -1.0)
    simpler = passes.eliminate_dead(passes.eliminate_zeros(g))
    assert sorted(ops(simpler)) == ["add"]  # y + z
    assert_same(g, simpler)


def test_eliminate_common_sorts_commutative_arguments():
    g = raw_graph(lambda x, y, z: (x * y + z, y * x + z))
    shared = passes.eliminate_dead(passes.eliminate_common(g))
    assert ops(shared) == ["mul", "add"]
    assert shared.outputs[0].nodes[0] == shared.outputs[0].nodes[1]


def test_eliminate_dead_keeps_only_what_outputs_need():
    g = raw_graph(lambda x, y, z: (np.sqrt(x * y), x + z)[1])
    live = passes.eliminate_dead(g)
    assert ops(live) == ["add"]
    assert [n.op for n in live.nodes].count("input") == 3  # the interface stays


def test_simplify_polynomials_cancels_and_collects():
    # (x + y)^2 - (x - y)^2 = 4 x y: expanded, collected, cancelled
    g = raw_graph(lambda x, y, z: (x + y) * (x + y) - (x - y) * (x - y))
    simple = passes.eliminate_dead(passes.simplify_polynomials(g))
    assert ops(simple).count("mul") == 2 and "add" not in ops(simple) and "sub" not in ops(simple)
    assert_same(g, simple)


def test_simplify_polynomials_to_zero_and_through_atoms():
    g = raw_graph(lambda x, y, z: (np.sqrt(z) * x - x * np.sqrt(z), np.sqrt(x * y - y * x + z)))
    simple = passes.eliminate_dead(passes.simplify_polynomials(g))
    assert ops(simple) == ["sqrt"]  # the first output is 0, the second sqrt(z)
    assert_same(g, simple)


def test_simplify_polynomials_keeps_cheaper_factored_forms():
    # (x+1)^6 has 7 terms expanded: more work than the product, so it is left as it is
    g = raw_graph(lambda x, y, z: ((x + 1) * (x + 1)) * ((x + 1) * (x + 1)) * ((x + 1) * (x + 1)))
    g = passes.eliminate_common(g)
    simple = passes.eliminate_dead(passes.simplify_polynomials(g))
    assert len(ops(simple)) <= len(ops(passes.eliminate_dead(g)))
    assert_same(g, simple)


@pytest.mark.parametrize("fn, expected", [
    (lambda x, y, z: x ** 3, {"square", "mul"}),
    (lambda x, y, z: x * 2.0, {"add"}),
    (lambda x, y, z: x / 4.0, {"mul"}),
    (lambda x, y, z: 1.0 / np.sqrt(x), {"rsqrt"}),
    (lambda x, y, z: (x / z, y / z), {"recip", "mul"}),
    (lambda x, y, z: (-x) * (-y), {"mul"}),
])
def test_reduce_strength(fn, expected):
    g = passes.eliminate_dead(raw_graph(fn))
    reduced = passes.eliminate_dead(passes.reduce_strength(g))
    assert set(ops(reduced)) == expected
    assert_same(g, reduced)


def test_optimize_and_count_operations():
    g = raw_graph(lambda x, y, z: (x * y + 0.0 * z) / np.sqrt(x * x + y * y))
    best = passes.optimize(g)
    assert_same(g, best)
    counts = passes.count_operations(best)
    assert counts["square roots"] == 1 and counts["multiplications"] == 3 and "divisions" in counts


def _same_bits(before, after, v):
    """The two graphs give the same IEEE values, signed zeros included (a NaN's sign means nothing)."""
    for a, b in zip(before.evaluate(v), after.evaluate(v)):
        a, b = np.broadcast_to(a, np.shape(a)), np.broadcast_to(b, np.shape(a))
        assert np.array_equal(a, b, equal_nan=True)
        numbers = ~np.isnan(a)
        assert np.array_equal(np.signbit(a[numbers]), np.signbit(b[numbers]))


@pytest.mark.parametrize("fn, left", [
    (lambda x, y, z: x + -y, {"sub"}),
    (lambda x, y, z: -x + y, {"sub"}),
    (lambda x, y, z: x - -y, {"add"}),
    (lambda x, y, z: -x - -y, {"sub"}),
    (lambda x, y, z: (-x) * y + z, {"mul", "sub"}),
    (lambda x, y, z: (-x) * (-y) - z, {"mul", "sub"}),
    (lambda x, y, z: z - (-x) ** 2, {"square", "sub"}),
    (lambda x, y, z: -x - y, {"neg", "sub"}),  # kept: -(x + y) is -0 where x + y cancels, -x - y is +0
])
def test_absorb_negations_keeps_every_bit(fn, left):
    g = passes.eliminate_dead(passes.reduce_strength(passes.eliminate_dead(raw_graph(fn))))
    absorbed = passes.eliminate_dead(passes.absorb_negations(g))
    assert set(ops(absorbed)) == left
    zeros = np.array([0.0, -0.0, 1.0, -1.0, 2.5, np.inf, -np.inf, np.nan])  # every pairing, cancellations too
    x, y, z = np.meshgrid(zeros, zeros, zeros, indexing="ij")
    _same_bits(g, absorbed, {"x0": x.ravel(), "x1": y.ravel(), "x2": z.ravel()})
    _same_bits(g, absorbed, values())
