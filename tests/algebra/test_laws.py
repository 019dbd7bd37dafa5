"""Algebraic laws, checked with hypothesis on random multivectors of random types."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings, strategies as st
from hypothesis.extra.numpy import arrays
from oracle import ALGEBRAS, CGA_PERMUTED, NONDEGENERATE, algebra_ids

from cgalab.algebra import CGA
from cgalab.errors import NotInvertibleError

finite = st.floats(-4, 4, allow_nan=False, allow_infinity=False, width=64)


@st.composite
def multivectors(draw, alg, grades=None):
    """A multivector on a random non-empty subset of the blades of ``grades`` (default: all)."""
    candidates = [i for i in range(alg.size) if grades is None or alg.grade_of_index[i] in grades]
    chosen = draw(st.lists(st.sampled_from(candidates), min_size=1, max_size=len(candidates), unique=True))
    values = draw(arrays(np.float64, len(chosen), elements=finite))
    return alg.multivector(values, blades=chosen)


def close(a, b, tol=1e-9):
    scale = max(1.0, float(np.max(np.abs(a.to_dense()))), float(np.max(np.abs(b.to_dense()))))
    return np.allclose(a.to_dense(), b.to_dense(), rtol=0, atol=tol * scale)


algebras = pytest.mark.parametrize("alg", ALGEBRAS, ids=algebra_ids)


@algebras
@settings(max_examples=40, deadline=None)
@given(data=st.data())
def test_associativity(alg, data):
    a, b, c = (data.draw(multivectors(alg)) for _ in range(3))
    assert close((a * b) * c, a * (b * c))
    assert close((a ^ b) ^ c, a ^ (b ^ c))


@algebras
@settings(max_examples=40, deadline=None)
@given(data=st.data())
def test_distributivity(alg, data):
    a, b, c = (data.draw(multivectors(alg)) for _ in range(3))
    assert close(a * (b + c), a * b + a * c)
    assert close((b + c) ^ a, (b ^ a) + (c ^ a))
    assert close(a | (b + c), (a | b) + (a | c))


@algebras
@settings(max_examples=40, deadline=None)
@given(data=st.data())
def test_vectors(alg, data):
    """a ^ a = 0 (eq. 2.1) and uv = u . v + u ^ v (eq. 2.2), with u . v = (uv + vu) / 2 (eq. 2.3-2.4)."""
    u, v = data.draw(multivectors(alg, {1})), data.draw(multivectors(alg, {1}))
    assert close(u ^ u, u * 0)
    assert close(u * v, (u | v) + (u ^ v))
    assert close(u | v, (u * v + v * u) / 2)
    assert close(u ^ v, (u * v - v * u) / 2)


@algebras
@settings(max_examples=40, deadline=None)
@given(data=st.data())
def test_reverse_of_product(alg, data):
    a, b = data.draw(multivectors(alg)), data.draw(multivectors(alg))
    assert close(~(a * b), ~b * ~a)
    assert close(~~a, a)
    assert close((a * b).conjugate(), b.conjugate() * a.conjugate())
    assert close((a * b).involution(), a.involution() * b.involution())


@pytest.mark.parametrize("alg", NONDEGENERATE, ids=algebra_ids)
@settings(max_examples=40, deadline=None)
@given(data=st.data())
def test_inverse(alg, data):
    a = data.draw(multivectors(alg))
    try:
        inv = a.inverse()
    except NotInvertibleError:
        assume(False)
    assume(np.max(np.abs(inv.to_dense())) < 1e4)  # stay away from near-singular elements
    one = alg.scalar(1.0)
    assert close(a * inv, one, 1e-7)
    assert close(inv * a, one, 1e-7)


@pytest.mark.parametrize("alg", [CGA, CGA_PERMUTED], ids=algebra_ids)
@settings(max_examples=60, deadline=None)
@given(
    rotation=arrays(np.float64, 3, elements=st.floats(-3, 3)),
    translation=arrays(np.float64, 3, elements=st.floats(-5, 5)),
    twist=arrays(np.float64, 3, elements=st.floats(-2, 2)),
)
def test_exp_log_of_random_motors(alg, rotation, translation, twist):
    """exp(log(M)) = M for motors M = exp(rotation about an offset axis + translation) composed with a screw."""
    e = {name: alg.blade(name) for name in ("e1^e2", "e1^e3", "e2^e3", "e1^einf", "e2^einf", "e3^einf")}
    b1 = rotation[0] * e["e1^e2"] + rotation[1] * e["e1^e3"] + rotation[2] * e["e2^e3"]
    b2 = translation[0] * e["e1^einf"] + translation[1] * e["e2^einf"] + translation[2] * e["e3^einf"]
    b3 = twist[0] * e["e2^e3"] + twist[1] * e["e3^einf"] + twist[2] * e["e1^einf"]
    motor = (b1 + b2).exp() * b3.exp()
    angle = abs((b1 + b2).grade(2).prune().norm())
    assume(abs(abs(motor.scalar()) - 0) > 1e-6 or angle < 1.0)
    log = motor.log()
    assert close(log.exp(), motor, 1e-8)
