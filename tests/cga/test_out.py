"""out= on the batched constructors, down, dissect and classify: the result written into an earlier one's arrays,
equal to a fresh call; a wrong kind, blade set, shape or dtype named in the error."""

from __future__ import annotations

import numpy as np
import pytest

from cgalab import cga
from cgalab.errors import BatchShapeError, ParameterError

RNG = np.random.default_rng(17)
N = 300
X, Y, Z, U = (RNG.normal(size=(N, 3)) for _ in range(4))
R = RNG.uniform(0.5, 2.0, N)

CASES = {
    "point": lambda a, b, c, d, **kw: cga.point(a, **kw),
    "sphere": lambda a, b, c, d, **kw: cga.sphere(a, R, **kw),
    "plane": lambda a, b, c, d, **kw: cga.plane(a, R, **kw),
    "sphere_through": lambda a, b, c, d, **kw: cga.sphere_through(a, b, c, d, **kw),
    "plane_through": lambda a, b, c, d, **kw: cga.plane_through(a, b, c, **kw),
    "circle": lambda a, b, c, d, **kw: cga.circle(cga.sphere(a, 2.0), cga.sphere(b, 2.5), **kw),
    "circle_through": lambda a, b, c, d, **kw: cga.circle_through(a, b, c, **kw),
    "line": lambda a, b, c, d, **kw: cga.line(cga.plane(a, 1.0), cga.plane(b, 2.0), **kw),
    "line_through": lambda a, b, c, d, **kw: cga.line_through(a, b, **kw),
    "point_pair": lambda a, b, c, d, **kw: cga.point_pair(*(cga.sphere(p, 3.0) for p in (a, b, c)), **kw),
    "point_pair_of": lambda a, b, c, d, **kw: cga.point_pair_of(a, b, **kw),
}


@pytest.mark.parametrize("name", sorted(CASES))
@pytest.mark.parametrize("backend", ["interpreted", "c"])
def test_a_constructor_writes_into_an_earlier_result(name, backend):
    make = CASES[name]
    kwargs = {} if name in ("point", "sphere", "plane", "line") else {"backend": backend}
    earlier = make(X, Y, Z, U, **kwargs)
    rows = earlier.values
    written = make(Y, Z, U, X, out=earlier, **kwargs)
    fresh = make(Y, Z, U, X, **kwargs)
    assert written is earlier or written.values is rows
    assert written.values is rows and written.form == fresh.form
    assert np.array_equal(rows, fresh.values)


def test_out_of_another_kind_shape_or_dtype_is_named_and_nothing_is_written():
    earlier = cga.point(X)
    before = earlier.values.copy()
    with pytest.raises(ParameterError, match=r"line_through\(out=...\): out must be a multivector on the blades"):
        cga.line_through(X, Y, out=earlier)
    with pytest.raises(BatchShapeError, match=r"point\(out=...\).*shape \(5, 10\)"):
        cga.point(X[:10], out=earlier)
    with pytest.raises(ParameterError, match="an earlier result"):
        cga.point(X, out=np.empty((5, N)))
    with pytest.raises(ParameterError, match="float64"):
        cga.down(earlier, out=np.empty((N, 3), dtype=np.float32))
    assert np.array_equal(earlier.values, before)
    down = np.empty((N, 3))
    assert cga.down(cga.point(Y), out=down) is down and np.array_equal(down, Y)


def test_dissect_and_classify_write_into_earlier_results():
    first, second = cga.dissect(cga.point_pair_of(X, Y))
    written = cga.dissect(cga.point_pair_of(Z, U), out=(first, second))
    assert written[0] is first and written[1] is second
    assert np.allclose(first.values, cga.point(Z).values) and np.allclose(second.values, cga.point(U).values)
    with pytest.raises(ParameterError, match="tuple of 2"):
        cga.dissect(cga.point_pair_of(Z, U), out=first)

    earlier = cga.classify(cga.circle_through(X, Y, Z))
    center = earlier.center
    again = cga.classify(cga.circle_through(Y, Z, U), out=earlier)
    fresh = cga.classify(cga.circle_through(Y, Z, U))
    assert again is earlier and again.center is center
    assert np.array_equal(center, fresh.center) and np.array_equal(again.kind, fresh.kind)
    assert np.array_equal(again.axis.values, fresh.axis.values)
    with pytest.raises(ParameterError, match="grade 3, the result 2"):
        cga.classify(cga.point_pair_of(X, Y), out=earlier)
    with pytest.raises(ParameterError, match="a batch"):
        cga.classify(cga.sphere([0, 0, 0], 1.0), out=earlier)


def test_out_with_dask_inputs_is_refused():
    da = pytest.importorskip("dask.array")
    with pytest.raises(ParameterError, match="in memory"):
        cga.point(da.from_array(X, chunks=(100, 3)), out=cga.point(X))
