"""Kernels: one product for one pair of blade sets, derived from the algebra's tables and cached.

A kernel is a sparse bilinear map ``out[k] = sum c[i, j, k] a[i] b[j]`` restricted to the blades its
operands can hold; result blades whose terms are all structurally zero are dropped, so ``point ^ point`` never
touches the 22 other blades. The one term table is run in two ways:

* ``generic``: straight-line Python generated from the terms (``a0*b1 - 0.5*a3*b4``), registered with
  ``linecache`` so tracebacks show it. It uses only ``+``, ``-``, unary ``-`` and ``*``, so it runs on
  floats, NumPy arrays and symbolic expression nodes alike (the compiler traces algorithms through it). It
  is generated on first use, and it is also the fastest route for two single multivectors of a small kernel.
* the array route: an unbatched operand is folded into a matrix (``M[j, k] = sum_i a_i c[i, j, k]``,
  gathered along the few non-zero terms of each entry), and the other operand, batched or not, is multiplied
  by it. A rotor applied to 10**6 points is one (5, 5) @ (5, N) product. Two batched operands run the
  straight-line code on their coefficient rows, in place (one output array and one temporary: memory stays
  bounded however large the batch).

Coefficient arrays have the blades on the first axis, ``(n_blades,) + batch_shape``: each blade's
coefficients are one contiguous row, so straight-line code over rows is vectorised NumPy.

A sandwich V X ~V gets its own fused kernel, quadratic in V: the pairwise products v_i v_l are computed once
and the result is bilinear in (pairs, X), run by the same evaluator.
"""

from __future__ import annotations

import linecache
from typing import TYPE_CHECKING, Any

import numpy as np

from cgalab.algebra.numeric import is_symbolic
from cgalab.algebra.tables import snap
from cgalab.errors import BatchShapeError

if TYPE_CHECKING:
    from cgalab.algebra.algebra import Algebra
    from cgalab.algebra.bladeset import BladeSet

# Kernels with at most this many terms run their straight-line code on two single float multivectors.
_SMALL_KERNEL_TERMS = 48


def broadcast_batch(left: tuple[int, ...], right: tuple[int, ...]) -> tuple[int, ...]:
    """The common batch shape of two operands, or a :class:`BatchShapeError` naming both."""
    try:
        return np.broadcast_shapes(left, right)
    except ValueError:
        raise BatchShapeError(
            f"batch shapes {left} and {right} do not broadcast (left operand {left}, right operand {right})"
        ) from None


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


def _unpack(symbols: list[str], operand: str) -> str:
    return f"    {', '.join(symbols)}, = {operand}\n" if symbols else ""


class Source:
    """What is needed to generate a kernel's straight-line code; generated and compiled on first use."""

    __slots__ = (
        "name",
        "doc",
        "args",
        "prelude",
        "left_syms",
        "right_syms",
        "out_names",
        "_text",
        "_function",
        "_rows_function",
    )

    def __init__(
        self,
        name: str,
        doc: str,
        args: tuple[str, str],
        prelude: str,
        left_syms: list[str],
        right_syms: list[str],
        out_names: tuple[str, ...],
    ):
        self.name, self.doc, self.args, self.prelude = name, doc, args, prelude
        self.left_syms, self.right_syms, self.out_names = left_syms, right_syms, out_names
        self._text: str | None = None
        self._function = None
        self._rows_function = None

    def _terms(self, tensor: np.ndarray) -> list[list[tuple[float, int, int]]]:
        terms: list[list[tuple[float, int, int]]] = [[] for _ in self.out_names]
        for i, j, k in zip(*np.nonzero(tensor)):
            terms[k].append((float(tensor[i, j, k]), int(i), int(j)))
        for blade_terms in terms:  # a positive term first saves a negation in the in-place form
            blade_terms.sort(key=lambda term: term[0] < 0)
        return terms

    def text(self, tensor: np.ndarray) -> str:
        if self._text is None:
            lines = [
                f"def {self.name}({self.args[0]}, {self.args[1]}):\n",
                f'    """{self.doc}"""\n',
                self.prelude,
                "    return [\n",
            ]
            for blade_terms, blade in zip(self._terms(tensor), self.out_names):
                monomials = [(c, f"{self.left_syms[i]}*{self.right_syms[j]}") for c, i, j in blade_terms]
                lines.append(f"        {_format_terms(monomials)},  # {blade}\n")
            lines.append("    ]\n")
            self._text = "".join(lines)
        return self._text

    def function(self, tensor: np.ndarray):
        """The straight-line function ``f(a, b) -> list`` (any coefficient type)."""
        if self._function is None:
            self._function = _compile(self.name, self.text(tensor), {})
        return self._function

    def rows_text(self, tensor: np.ndarray) -> str:
        """The same terms as in-place NumPy calls on coefficient rows: ``f(a, b, out, t)`` fills ``out``.

        The same sums as :meth:`text`, written with ``out=`` so that a batch allocates no temporary per term
        (at 10**5 entries and more, allocating the temporaries costs more than the arithmetic).
        """
        lines = [
            f"def {self.name}__rows({self.args[0]}, {self.args[1]}, out, t):\n",
            f'    """{self.doc}, in place on rows"""\n',
            self.prelude,
        ]
        for k, (blade_terms, blade) in enumerate(zip(self._terms(tensor), self.out_names)):
            target = f"out[{k}]"
            lines.append(f"    # {blade}\n")
            for n, (c, i, j) in enumerate(blade_terms):
                into = target if n == 0 else "t"
                lines.append(f"    _mul({self.left_syms[i]}, {self.right_syms[j]}, out={into})\n")
                if abs(c) != 1.0:
                    lines.append(f"    _mul({into}, {abs(c)!r}, out={into})\n")
                if n == 0 and c < 0:
                    lines.append(f"    _neg({target}, out={target})\n")
                elif n:
                    lines.append(f"    {'_add' if c > 0 else '_sub'}({target}, t, out={target})\n")
        return "".join(lines)

    def rows_function(self, tensor: np.ndarray):
        if self._rows_function is None:
            helpers = {"_mul": np.multiply, "_add": np.add, "_sub": np.subtract, "_neg": np.negative}
            self._rows_function = _compile(f"{self.name}__rows", self.rows_text(tensor), helpers)
        return self._rows_function


def _compile(name: str, text: str, namespace: dict[str, Any]):
    filename = f"<cgalab kernel {name}>"
    exec(compile(text, filename, "exec"), namespace)  # noqa: S102 - generated from tables, not user text
    linecache.cache[filename] = (len(text), None, text.splitlines(True), filename)
    return namespace[name]


def _fold_indices(tensor: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Gather form of ``M[j, k] = sum_i x_i tensor[i, j, k]``: per layer l, an index and a coefficient array."""
    counts = np.count_nonzero(tensor, axis=0)
    layers = int(counts.max()) if counts.size else 0
    index = np.zeros((layers,) + tensor.shape[1:], dtype=np.intp)
    coef = np.zeros((layers,) + tensor.shape[1:])
    filled = np.zeros(tensor.shape[1:], dtype=np.intp)
    for i, j, k in zip(*np.nonzero(tensor)):
        layer = filled[j, k]
        index[layer, j, k] = i
        coef[layer, j, k] = tensor[i, j, k]
        filled[j, k] += 1
    return index, coef


def _fold(x: np.ndarray, index: np.ndarray, coef: np.ndarray) -> np.ndarray:
    layers = x.take(index)  # one gather for all layers: numpy's per-call cost dominates at these sizes
    np.multiply(layers, coef, out=layers)
    matrix = layers[0]
    for layer in range(1, len(layers)):
        matrix += layers[layer]
    return matrix


class Evaluator:
    """A bilinear map given as a tensor of shape (nA, nB, nO), evaluated on coefficient arrays (..., nA/nB)."""

    __slots__ = ("tensor", "source", "n_left", "n_right", "n_out", "small", "_by_left", "_by_right")

    def __init__(self, tensor: np.ndarray, source: Source):
        self.tensor = tensor
        self.source = source
        self.n_left, self.n_right, self.n_out = tensor.shape
        self.small = np.count_nonzero(tensor) <= _SMALL_KERNEL_TERMS
        self._by_left: tuple[np.ndarray, np.ndarray] | None = None  # gather forms, built on first use
        self._by_right: tuple[np.ndarray, np.ndarray] | None = None

    def fold_left(self, a: np.ndarray) -> np.ndarray:
        """The matrix M[j, k] = sum_i a_i c[i, j, k] of an unbatched left operand."""
        if self._by_left is None:
            self._by_left = _fold_indices(self.tensor)
        return _fold(a, *self._by_left)

    def fold_right(self, b: np.ndarray) -> np.ndarray:
        """The matrix M[i, k] = sum_j b_j c[i, j, k] of an unbatched right operand."""
        if self._by_right is None:
            self._by_right = _fold_indices(self.tensor.transpose(1, 0, 2))
        return _fold(b, *self._by_right)

    @property
    def generic(self):
        """The straight-line function ``f(a, b) -> list`` over coefficient sequences."""
        return self.source.function(self.tensor)

    def __call__(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Evaluate on coefficient arrays of shapes (nA, *batch) and (nB, *batch); returns (nO, *batch)."""
        if is_symbolic(a) or is_symbolic(b):
            return self.run_generic(a, b)
        if self.n_out == 0:
            return np.zeros((0,) + broadcast_batch(a.shape[1:], b.shape[1:]), dtype=np.result_type(a, b))
        if a.ndim == 1:
            if b.ndim == 1:
                if self.small:
                    return np.array(self.generic(a.tolist(), b.tolist()))
                return np.dot(b, self.fold_left(a))
            return _contract(self.fold_left(a), b)
        if b.ndim == 1:
            return _contract(self.fold_right(b), a)
        return self.run_generic(a, b)

    def run_generic(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Evaluate with the straight-line code over coefficient rows (object arrays, sparse batched kernels)."""
        if is_symbolic(a) or is_symbolic(b):
            return run_rows(self.generic, self.n_out, a, b)
        return run_rows_in_place(self.source.rows_function(self.tensor), self.n_out, a, b)


def per_blade(vector: np.ndarray, values: np.ndarray) -> np.ndarray:
    """A per-blade vector ``(k,)`` shaped to broadcast against ``(k, *batch)`` coefficients."""
    return vector.reshape(vector.shape + (1,) * (values.ndim - 1))


def lift(values: np.ndarray, batch_ndim: int) -> np.ndarray:
    """``(k, *batch)`` padded on the left of the batch to ``batch_ndim`` axes, for NumPy broadcasting."""
    extra = batch_ndim - (values.ndim - 1)
    if extra <= 0:
        return values
    return values.reshape(values.shape[:1] + (1,) * extra + values.shape[1:])


def _contract(matrix: np.ndarray, x: np.ndarray) -> np.ndarray:
    """sum_j matrix[j, k] x[j, ...]: (nO, *batch) from an (n, nO) matrix and (n, *batch) coefficients."""
    if x.ndim == 2:
        return matrix.T @ x
    return np.tensordot(matrix, x, axes=([0], [0]))


def run_rows_in_place(function, n_out: int, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Run a ``__rows`` kernel: numeric rows in, one preallocated ``(n_out, *batch)`` array out."""
    shape = broadcast_batch(a.shape[1:], b.shape[1:])
    dtype = np.result_type(a, b)
    out = np.empty((n_out,) + shape, dtype=dtype)
    function(lift(a, len(shape)), lift(b, len(shape)), out, np.empty(shape, dtype=dtype))
    return out


def run_rows(generic, n_out: int, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Run straight-line code on coefficient rows and collect the ``(n_out, *batch)`` result."""
    shape = broadcast_batch(a.shape[1:], b.shape[1:])
    ndim = len(shape)
    dtype = object if is_symbolic(a) or is_symbolic(b) else np.result_type(a, b)
    result = np.empty((n_out,) + shape, dtype=dtype)
    if n_out:
        for k, value in enumerate(generic(lift(a, ndim), lift(b, ndim))):
            result[k] = value
    return result


class BilinearKernel:
    """Product ``product`` of a ``left``-typed and a ``right``-typed multivector, giving ``out``-typed ones."""

    __slots__ = ("name", "product", "left", "right", "out", "evaluate")

    def __init__(self, name: str, product: str, left: BladeSet, right: BladeSet, out: BladeSet, evaluate: Evaluator):
        self.name, self.product, self.left, self.right, self.out = name, product, left, right, out
        self.evaluate = evaluate

    @property
    def source(self) -> str:
        """The generated straight-line code, with the operand and result blades in comments."""
        return self.evaluate.source.text(self.evaluate.tensor)

    @property
    def generic(self):
        """The generated straight-line function ``f(a, b) -> list`` over coefficient sequences."""
        return self.evaluate.generic

    def __call__(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return self.evaluate(a, b)

    def __repr__(self) -> str:
        return f"<BilinearKernel {self.name}: {self.left} x {self.right} -> {self.out}>"


def _restrict(block: np.ndarray, algebra: Algebra) -> tuple[BladeSet, np.ndarray]:
    """Keep the result blades (first axis of ``block``) with any non-zero term; tensor as (nA, nB, nO)."""
    out_indices = np.flatnonzero(np.any(block.reshape(len(block), -1), axis=1)).tolist()
    tensor = np.ascontiguousarray(np.moveaxis(block[out_indices], 0, -1))
    return algebra.blade_set(out_indices), tensor


def build_bilinear(algebra: Algebra, product: str, left: BladeSet, right: BladeSet) -> BilinearKernel:
    block = algebra.table(product)[:, list(left.indices)][:, :, list(right.indices)]
    out, tensor = _restrict(block, algebra)
    name = f"{product}__{left.key}__{right.key}"
    left_syms = [f"a{i}" for i in range(len(left))]
    right_syms = [f"b{j}" for j in range(len(right))]
    doc = f"{algebra.name} {product} product: ({', '.join(left.names)}) x ({', '.join(right.names)})"
    source = Source(
        name, doc, ("a", "b"), _unpack(left_syms, "a") + _unpack(right_syms, "b"), left_syms, right_syms, out.names
    )
    return BilinearKernel(name, product, left, right, out, Evaluator(tensor, source))


class SandwichKernel:
    """V X ~V for a ``versor``-typed V and an ``operand``-typed X, fused into one kernel quadratic in V."""

    __slots__ = ("name", "versor", "operand", "out", "evaluate", "_first", "_second", "_source")

    def __init__(
        self,
        name: str,
        versor: BladeSet,
        operand: BladeSet,
        out: BladeSet,
        evaluate: Evaluator,
        first: np.ndarray,
        second: np.ndarray,
        source: Source,
    ):
        self.name, self.versor, self.operand, self.out = name, versor, operand, out
        self.evaluate = evaluate
        self._first, self._second = first, second
        self._source = source

    @property
    def source(self) -> str:
        """The generated straight-line code: pair products of V, then sums of pairs times X."""
        return self._source.text(self.evaluate.tensor)

    @property
    def generic(self):
        """The generated straight-line function ``f(v, x) -> list``."""
        return self._source.function(self.evaluate.tensor)

    def __call__(self, v: np.ndarray, x: np.ndarray) -> np.ndarray:
        if is_symbolic(v) or is_symbolic(x):
            return run_rows(self.generic, len(self.out), v, x)
        if v.ndim == 1 and x.ndim == 1 and self.evaluate.small and len(self.out):
            return np.array(self.generic(v.tolist(), x.tolist()))
        if v.ndim > 1 and x.ndim > 1 and len(self.out):
            return run_rows_in_place(self._source.rows_function(self.evaluate.tensor), len(self.out), v, x)
        return self.evaluate(v[self._first] * v[self._second], x)

    def __repr__(self) -> str:
        return f"<SandwichKernel {self.name}: {self.versor} on {self.operand} -> {self.out}>"


def build_sandwich(algebra: Algebra, versor: BladeSet, operand: BladeSet) -> SandwichKernel:
    """out_k = sum c[k, i, j, l] v_i x_j v_l with c from two geometric products and the reverse of V."""
    gp = algebra.table("geometric")
    vi = list(versor.indices)
    first = gp[:, vi][:, :, list(operand.indices)]  # (m, i, j): V_i X_j
    second = gp[:, :, vi] * algebra.reverse_signs[vi]  # (k, m, l): (.)_m ~V_l
    full = np.einsum("mij,kml->kijl", first, second)
    pairs = [(i, l) for i in range(len(vi)) for l in range(i, len(vi))]  # noqa: E741 (the docstring's index l)
    stacked = np.zeros((algebra.size, len(pairs), len(operand)))
    for p, (i, l) in enumerate(pairs):  # noqa: E741 (the docstring's index l)
        stacked[:, p] = full[:, i, :, l] + (full[:, l, :, i] if i != l else 0.0)
    stacked = snap(stacked)
    stacked[np.abs(stacked) < 1e-12] = 0.0  # v_i v_l + v_l v_i terms that cancel exactly
    used = np.flatnonzero(np.any(stacked.transpose(1, 0, 2).reshape(len(pairs), -1), axis=1)).tolist()
    pairs = [pairs[p] for p in used]
    out, tensor = _restrict(stacked[:, used], algebra)
    name = f"sandwich__{versor.key}__{operand.key}"
    v_syms = [f"v{i}" for i in range(len(vi))]
    x_syms = [f"x{j}" for j in range(len(operand))]
    pair_syms = [f"p{n}" for n in range(len(pairs))]
    prelude = (
        _unpack(v_syms, "v")
        + _unpack(x_syms, "x")
        + "".join(f"    p{n} = v{i}*v{l}\n" for n, (i, l) in enumerate(pairs))  # noqa: E741 (the docstring's index l)
    )
    doc = f"{algebra.name} sandwich V X ~V: V ({', '.join(versor.names)}), X ({', '.join(operand.names)})"
    source = Source(name, doc, ("v", "x"), prelude, pair_syms, x_syms, out.names)
    first_idx = np.array([i for i, _ in pairs], dtype=np.intp)
    second_idx = np.array([l for _, l in pairs], dtype=np.intp)  # noqa: E741 (the docstring's index l)
    # the evaluator's own straight-line code would take pairs, not v: it is never used on its own
    return SandwichKernel(name, versor, operand, out, Evaluator(tensor, source), first_idx, second_idx, source)
