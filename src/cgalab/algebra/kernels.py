"""Kernels: one product for one pair of blade sets, derived from the algebra's tables and cached.

A kernel is a sparse bilinear map ``out[k] = sum c[i, j, k] a[i] b[j]`` restricted to the blades its
operands can hold; result blades whose terms are all structurally zero are dropped, so ``point ^ point`` never
touches the 22 other blades. The same data is run in two ways:

* ``generic``: straight-line Python generated from the terms (``a0*b1 - 0.5*a3*b4``), registered with
  ``linecache`` so tracebacks show it. It uses only ``+``, ``-``, unary ``-`` and ``*``, so it runs on
  floats, NumPy arrays and symbolic expression nodes alike (the compiler traces algorithms through it).
* the numeric path: the same coefficients as a small dense tensor, contracted with NumPy's matmul, which is
  what makes float and batched evaluation fast (an unbatched operand is folded into a matrix first, so a
  rotor applied to 10**6 points is one (N, 5) @ (5, 5) product).

A sandwich V X ~V gets its own fused kernel, quadratic in V: the pairwise products v_i v_l are computed once
and the result is bilinear in (pairs, X), run by the same evaluator.
"""

from __future__ import annotations

import linecache
import math
from typing import TYPE_CHECKING, Any

import numpy as np

from cgalab.errors import BatchShapeError

if TYPE_CHECKING:
    from cgalab.algebra.algebra import Algebra
    from cgalab.algebra.bladeset import BladeSet

# Above this many elements, the outer-product route for two batched operands would allocate too much and
# the straight-line code (one array operation per term) is used instead.
_OUTER_PRODUCT_LIMIT = 1 << 22


def _format_terms(terms: list[tuple[float, str]]) -> str:
    """``[(1.0, 'a0*b0'), (-0.5, 'a1*b2')]`` -> ``'a0*b0 - 0.5*a1*b2'``."""
    parts = []
    for n, (coef, monomial) in enumerate(terms):
        magnitude = abs(coef)
        body = monomial if magnitude == 1.0 else f"{magnitude!r}*{monomial}"
        if coef < 0:
            parts.append(f"-{body}" if n == 0 else f" - {body}")
        else:
            parts.append(body if n == 0 else f" + {body}")
    return "".join(parts)


def _compile(name: str, source: str):
    filename = f"<cgalab kernel {name}>"
    namespace: dict[str, Any] = {}
    exec(compile(source, filename, "exec"), namespace)  # noqa: S102 - generated from tables, not user text
    linecache.cache[filename] = (len(source), None, source.splitlines(True), filename)
    return namespace[name]


def _unpack(symbols: list[str], operand: str) -> str:
    if not symbols:
        return ""
    return f"    {', '.join(symbols)}, = {operand}\n"


class _Evaluator:
    """A bilinear map given as a tensor of shape (nA, nB, nO), with its generated straight-line twin."""

    __slots__ = ("tensor", "n_left", "n_right", "n_out", "_fold_left", "_fold_right", "_flat", "generic")

    def __init__(self, tensor: np.ndarray, generic):
        self.tensor = tensor
        self.n_left, self.n_right, self.n_out = tensor.shape
        self._fold_left = tensor.reshape(self.n_left, self.n_right * self.n_out)
        self._fold_right = np.ascontiguousarray(tensor.transpose(1, 0, 2)).reshape(
            self.n_right, self.n_left * self.n_out)
        self._flat = tensor.reshape(self.n_left * self.n_right, self.n_out)
        self.generic = generic

    def __call__(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        if a.dtype == object or b.dtype == object:
            return self.run_generic(a, b)
        if a.ndim == 1:
            return b @ (a @ self._fold_left).reshape(self.n_right, self.n_out)
        if b.ndim == 1:
            return a @ (b @ self._fold_right).reshape(self.n_left, self.n_out)
        shape = broadcast_batch(a.shape[:-1], b.shape[:-1])
        width = self.n_left * self.n_right
        count = math.prod(shape)
        if count * width <= _OUTER_PRODUCT_LIMIT:
            pairs = a[..., :, None] * b[..., None, :]
            return pairs.reshape(shape + (width,)) @ self._flat
        # Two large batches: the same contraction in chunks, so memory stays bounded.
        a = np.broadcast_to(a, shape + (self.n_left,)).reshape(count, self.n_left)
        b = np.broadcast_to(b, shape + (self.n_right,)).reshape(count, self.n_right)
        out = np.empty((count, self.n_out), dtype=np.result_type(a, b, self._flat))
        step = max(1, _OUTER_PRODUCT_LIMIT // width)
        for start in range(0, count, step):
            stop = start + step
            pairs = a[start:stop, :, None] * b[start:stop, None, :]
            out[start:stop] = pairs.reshape(-1, width) @ self._flat
        return out.reshape(shape + (self.n_out,))

    def run_generic(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Evaluate with the generated straight-line code: the path for object (symbolic) arrays."""
        return _run_generic(self.generic, self.n_out, a, b)


def broadcast_batch(left: tuple[int, ...], right: tuple[int, ...]) -> tuple[int, ...]:
    """The common batch shape of two operands, or a :class:`BatchShapeError` naming both."""
    try:
        return np.broadcast_shapes(left, right)
    except ValueError:
        raise BatchShapeError(
            f"batch shapes {left} and {right} do not broadcast (left operand {left}, right operand {right})"
        ) from None


def _terms_by_output(tensor: np.ndarray, left_syms: list[str], right_syms: list[str]) -> list[list[tuple[float, str]]]:
    n_left, n_right, n_out = tensor.shape
    result: list[list[tuple[float, str]]] = [[] for _ in range(n_out)]
    for i, j, k in zip(*np.nonzero(tensor)):
        result[k].append((float(tensor[i, j, k]), f"{left_syms[i]}*{right_syms[j]}"))
    return result


def _emit(name: str, doc: str, args: tuple[str, str], prelude: str, tensor: np.ndarray,
          left_syms: list[str], right_syms: list[str], out_names: tuple[str, ...]) -> tuple[str, Any]:
    lines = [f"def {name}({args[0]}, {args[1]}):\n", f'    """{doc}"""\n', prelude, "    return [\n"]
    for terms, blade in zip(_terms_by_output(tensor, left_syms, right_syms), out_names):
        lines.append(f"        {_format_terms(terms)},  # {blade}\n")
    lines.append("    ]\n")
    source = "".join(lines)
    return source, _compile(name, source)


class BilinearKernel:
    """Product ``product`` of a ``left``-typed and a ``right``-typed multivector, giving ``out``-typed ones."""

    __slots__ = ("name", "product", "left", "right", "out", "source", "evaluate")

    def __init__(self, name: str, product: str, left: BladeSet, right: BladeSet, out: BladeSet,
                 source: str, evaluate: _Evaluator):
        self.name, self.product, self.left, self.right, self.out = name, product, left, right, out
        self.source = source
        self.evaluate = evaluate

    @property
    def generic(self):
        """The generated straight-line function ``f(a, b) -> list`` over coefficient sequences."""
        return self.evaluate.generic

    def __call__(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return self.evaluate(a, b)

    def __repr__(self) -> str:
        return f"<BilinearKernel {self.name}: {self.left} x {self.right} -> {self.out}>"


def build_bilinear(algebra: Algebra, product: str, left: BladeSet, right: BladeSet) -> BilinearKernel:
    table = algebra.table(product)
    block = table[:, list(left.indices)][:, :, list(right.indices)]  # (all k, nA, nB)
    out_indices = [k for k in range(algebra.size) if np.any(block[k])]
    out = algebra.blade_set(out_indices)
    tensor = np.ascontiguousarray(block[out_indices].transpose(1, 2, 0)) if out_indices else np.zeros(
        (len(left), len(right), 0))
    name = f"{product}__{left.key}__{right.key}"
    left_syms = [f"a{i}" for i in range(len(left))]
    right_syms = [f"b{j}" for j in range(len(right))]
    doc = f"{algebra.name} {product} product: ({', '.join(left.names)}) x ({', '.join(right.names)})"
    prelude = _unpack(left_syms, "a") + _unpack(right_syms, "b")
    source, fn = _emit(name, doc, ("a", "b"), prelude, tensor, left_syms, right_syms, out.names)
    return BilinearKernel(name, product, left, right, out, source, _Evaluator(tensor, fn))


class SandwichKernel:
    """V X ~V for a ``versor``-typed V and an ``operand``-typed X, fused into one kernel quadratic in V."""

    __slots__ = ("name", "versor", "operand", "out", "source", "_first", "_second", "evaluate", "_generic")

    def __init__(self, name, versor, operand, out, source, first, second, evaluate, generic):
        self.name, self.versor, self.operand, self.out, self.source = name, versor, operand, out, source
        self._first, self._second = first, second
        self.evaluate = evaluate
        self._generic = generic

    @property
    def generic(self):
        """The generated straight-line function ``f(v, x) -> list``."""
        return self._generic

    def __call__(self, v: np.ndarray, x: np.ndarray) -> np.ndarray:
        if v.dtype == object or x.dtype == object:
            return _run_generic(self._generic, len(self.out), v, x)
        pairs = v[..., self._first] * v[..., self._second]
        return self.evaluate(pairs, x)

    def __repr__(self) -> str:
        return f"<SandwichKernel {self.name}: {self.versor} on {self.operand} -> {self.out}>"


def _run_generic(generic, n_out: int, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    shape = broadcast_batch(a.shape[:-1], b.shape[:-1])
    result = np.empty(shape + (n_out,), dtype=object)
    if n_out:
        for k, value in enumerate(generic(np.moveaxis(a, -1, 0), np.moveaxis(b, -1, 0))):
            result[..., k] = value
    return result


def build_sandwich(algebra: Algebra, versor: BladeSet, operand: BladeSet) -> SandwichKernel:
    gp = algebra.table("geometric")
    reverse = algebra.reverse_signs
    vi = list(versor.indices)
    first = gp[:, vi][:, :, list(operand.indices)]  # (m, i, j): V_i X_j
    second = gp[:, :, vi] * reverse[vi]  # (k, m, l): (.)_m ~V_l
    full = np.einsum("mij,kml->kijl", first, second, optimize=True)  # (k, i, j, l)
    n_v = len(vi)
    pairs = [(i, l) for i in range(n_v) for l in range(i, n_v)]
    stacked = np.stack([full[:, i, :, l] + (full[:, l, :, i] if i != l else 0.0) for i, l in pairs], axis=1) \
        if pairs else np.zeros((algebra.size, 0, len(operand)))
    from cgalab.algebra.tables import snap

    stacked = snap(stacked)
    stacked[np.abs(stacked) < 1e-12] = 0.0
    out_indices = [k for k in range(algebra.size) if np.any(stacked[k])]
    out = algebra.blade_set(out_indices)
    tensor = np.ascontiguousarray(stacked[out_indices].transpose(1, 2, 0)) if out_indices else np.zeros(
        (len(pairs), len(operand), 0))
    # drop pairs that never contribute
    used = [p for p in range(len(pairs)) if np.any(tensor[p])]
    tensor = np.ascontiguousarray(tensor[used])
    pairs = [pairs[p] for p in used]
    name = f"sandwich__{versor.key}__{operand.key}"
    v_syms = [f"v{i}" for i in range(n_v)]
    x_syms = [f"x{j}" for j in range(len(operand))]
    pair_syms = [f"p{n}" for n in range(len(pairs))]
    prelude = _unpack(v_syms, "v") + _unpack(x_syms, "x") + "".join(
        f"    p{n} = v{i}*v{l}\n" for n, (i, l) in enumerate(pairs))
    doc = f"{algebra.name} sandwich V X ~V: V ({', '.join(versor.names)}), X ({', '.join(operand.names)})"
    source, fn = _emit(name, doc, ("v", "x"), prelude, tensor, pair_syms, x_syms, out.names)
    first_idx = np.array([i for i, _ in pairs], dtype=np.intp)
    second_idx = np.array([l for _, l in pairs], dtype=np.intp)
    return SandwichKernel(name, versor, operand, out, source, first_idx, second_idx,
                          _Evaluator(tensor, None), fn)
