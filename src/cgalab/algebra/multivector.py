"""Sparse, typed multivectors (thesis sec. 2.3-2.4; the Gaigen 2 idea of sec. 2.13.2).

A :class:`MultiVector` is an algebra, a :class:`~cgalab.algebra.bladeset.BladeSet` (which blades it can
hold) and its coefficients. Coefficients may be floats, complex numbers, or any objects with ``+ - *``
(object arrays): the kernels are the same for all of them.

Layout: ``values`` has shape ``(len(blades),) + batch_shape``, one contiguous array per blade (structure of
arrays), which is what makes batched kernels fast. The public constructors and :meth:`MultiVector.to_array`
use the NumPy convention instead, batch first and blades on the last axis.

Operators: ``*`` geometric product, ``^`` outer product, ``|`` left contraction (the thesis's inner product,
Table 2.6 ``LC``), ``&`` regressive product, ``~`` reverse, ``+ - /`` and mixing with scalars (``2*A + 1``),
``abs(A)`` the norm sqrt(|<A ~A>_0|).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from contextvars import ContextVar
from typing import TYPE_CHECKING, Any

import numpy as np

from cgalab.algebra.bladeset import BladeSet
from cgalab.algebra.exponential import exp as _exp, log as _log
from cgalab.algebra.forms import DUAL, OUTER, SUM, check as check_form
from cgalab.algebra.inverse import inverse as _inverse, versor_inverse as _versor_inverse
from cgalab.algebra.kernels import broadcast_batch, lift, per_blade
from cgalab.algebra.numeric import checks_apply, is_symbolic
from cgalab.errors import (
    AlgebraMismatchError,
    BatchShapeError,
    CGAError,
    GradeError,
    NotInvertibleError,
    OperandTypeError,
    ParameterError,
    UnknownBladeError,
)

if TYPE_CHECKING:
    from cgalab.algebra.algebra import Algebra

#: While the compiler traces an algorithm, a callback told of every multivector made (its types report).
TYPE_OBSERVER: ContextVar[Callable[[MultiVector], None] | None] = ContextVar("cgalab_type_observer", default=None)

Coefficients = Any  # float, complex, NumPy array, or symbolic object


_BLOCK = 4096  # rows per block of the cache-friendly transposition below


def to_rows(array: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """(..., k) coefficients as contiguous rows (k, ...), transposed block by block (faster than one copy)."""
    k = array.shape[-1]
    batch = array.shape[:-1]
    if out is None:
        out = np.empty((k,) + batch, dtype=array.dtype)
    flat = array.reshape(-1, k)
    target = out.reshape(k, -1)
    for start in range(0, len(flat), _BLOCK):
        target[:, start : start + _BLOCK] = flat[start : start + _BLOCK].T
    return out


def as_coefficients(values: Any, copy: bool = False) -> np.ndarray:
    """Coefficients as an array: integers and booleans become float64, objects stay objects."""
    array = np.array(values) if copy else np.asarray(values)
    if array.dtype.kind in "biu":
        return array.astype(np.float64)
    if array.dtype.kind == "f" and array.dtype != np.float64:
        return array.astype(np.float64)
    if array.dtype.kind not in "fcO":
        raise OperandTypeError(f"coefficients must be numbers or objects with + - *, got dtype {array.dtype}")
    return array


class MultiVector:
    """An element of a geometric algebra, holding only the blades of its type.

    Build multivectors from an algebra (``CGA.e1``, ``CGA.multivector(e1=1, einf=2)``,
    ``CGA.from_dense(array)``) rather than with this constructor, which does no checking.

    Examples
    --------
    >>> from cgalab.algebra import CGA
    >>> e1, e2 = CGA.e1, CGA.e2
    >>> (e1 + e2) ^ (e1 - e2)          # thesis sec. 2.4.1
    -2e1^e2

    ``form`` is the representation the multivector stands for, "standard", "direct", "both" or None (see
    :mod:`cgalab.algebra.forms`): a tag that the operations pass on and that ``repr`` shows.
    """

    __slots__ = ("algebra", "type", "values", "_form")
    __array_ufunc__ = None  # NumPy arrays defer to our reflected operators: array * mv works
    __hash__ = None  # type: ignore[assignment] # equality is within a tolerance

    def __init__(self, algebra: Algebra, type: BladeSet, values: np.ndarray, form: str | None = None):
        self.algebra = algebra
        self.type = type
        self.values = values
        self._form = form
        observer = TYPE_OBSERVER.get()
        if observer is not None:
            observer(self)

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_blades(cls, algebra: Algebra, values: Any, blades: Iterable[str | int] | BladeSet) -> MultiVector:
        """Coefficients (last axis) on the given blades (names with signs, or dense indices); copies them."""
        array = as_coefficients(values, copy=True)
        if isinstance(blades, BladeSet):
            indices, signs = list(blades.indices), None
        else:
            parsed = [algebra.parse_blade(b) if isinstance(b, str) else (int(b), 1.0) for b in blades]
            indices = [i for i, _ in parsed]
            signs = [s for _, s in parsed]
            if any(not 0 <= i < algebra.size for i in indices):
                raise UnknownBladeError(f"blade indices must lie in 0..{algebra.size - 1}, got {indices}")
        if array.ndim == 0 or array.shape[-1] != len(indices):
            raise BatchShapeError(
                f"coefficients of shape {array.shape} do not match {len(indices)} blades "
                f"({', '.join(algebra.blade_names[i] for i in indices)}): the last axis must run over the blades"
            )
        if signs is not None and any(s != 1.0 for s in signs):
            array = array * np.array(signs)
        target = algebra.blade_set(indices)
        rows = to_rows(array)
        if list(target.indices) == indices:  # canonical order, no repeats: a plain transposition
            return cls(algebra, target, rows)
        if len(target) == len(indices):  # a permutation: one gather of rows
            return cls(algebra, target, rows[[indices.index(i) for i in target.indices]])
        out = np.zeros((len(target),) + array.shape[:-1], dtype=array.dtype)
        for row, index in zip(rows, indices):  # repeated blades add up
            out[target.position(index)] += row
        return cls(algebra, target, out)

    @classmethod
    def from_rows(cls, algebra: Algebra, rows: Any, blades: Iterable[str] | BladeSet) -> MultiVector:
        """Coefficients given blade-first, one row per blade (shape ``(len(blades), *batch)``), on canonical blades.

        The structure-of-arrays constructor: rows are used as they are (no copy, no reordering), so ``blades``
        must be canonical names or a BladeSet, listed in the algebra's blade order.
        """
        target = blades if isinstance(blades, BladeSet) else algebra.named_set(tuple(blades))
        array = as_coefficients(np.stack(np.broadcast_arrays(*rows)) if isinstance(rows, (list, tuple)) else rows)
        names = blades.names if isinstance(blades, BladeSet) else tuple(blades)
        if names != target.names or array.shape[:1] != (len(target),):
            raise ParameterError(
                f"from_rows needs {len(target)} rows on canonical blades in order {target.names}, "
                f"got {array.shape[0] if array.ndim else 0} rows on {names}"
            )
        return cls(algebra, target, array)

    @classmethod
    def from_mapping(cls, algebra: Algebra, mapping: Mapping[str, Any]) -> MultiVector:
        """``{'e1': 2, 'e1^einf': array}``: coefficients by blade name, broadcast to a common batch shape."""
        if not mapping:
            return cls(algebra, algebra.blade_set(()), np.zeros((0,)))
        names = list(mapping)
        arrays = [as_coefficients(mapping[name]) for name in names]
        try:
            broadcast = np.broadcast_arrays(*arrays)
        except ValueError:
            shapes = {name: a.shape for name, a in zip(names, arrays)}
            raise BatchShapeError(f"coefficient batch shapes do not broadcast: {shapes}") from None
        return cls.from_blades(algebra, np.stack(broadcast, axis=-1), names)

    @classmethod
    def from_dense(cls, algebra: Algebra, array: Any) -> MultiVector:
        """All 2**n coefficients in the dense (CONVENTIONS) order on the last axis; copies them."""
        values = as_coefficients(array)
        if values.ndim == 0 or values.shape[-1] != algebra.size:
            raise BatchShapeError(
                f"from_dense needs an array of shape (..., {algebra.size}) for {algebra.name}, got {values.shape}"
            )
        return cls(algebra, algebra.blade_set(range(algebra.size)), to_rows(values))

    def _new(self, type: BladeSet, values: np.ndarray, form: str | None = None) -> MultiVector:
        return MultiVector(self.algebra, type, values, form)

    def __reduce__(self) -> tuple[Any, ...]:
        """Pickling and ``copy``: the algebra, the blade set, the coefficients and the form."""
        return (MultiVector, (self.algebra, self.type, self.values, self._form))

    # ------------------------------------------------------------------ form
    @property
    def form(self) -> str | None:
        """The representation this multivector stands for: "standard" (IPNS), "direct" (OPNS), "both" (a null
        vector, such as a conformal point) or None (unknown). Passed on by the operations as
        :mod:`cgalab.algebra.forms` says."""
        return self._form

    def with_form(self, form: str | None) -> MultiVector:
        """The same multivector (sharing its coefficients) tagged with ``form`` (one of the forms, or None)."""
        return MultiVector(self.algebra, self.type, self.values, check_form(form))

    # ------------------------------------------------------------------ inspection
    @property
    def batch_shape(self) -> tuple[int, ...]:
        """Leading batch dimensions: () for a single multivector, (N,) for N of them."""
        return self.values.shape[1:]

    @property
    def blades(self) -> tuple[str, ...]:
        """Names of the blades this multivector can hold."""
        return self.type.names

    @property
    def grades(self) -> frozenset[int]:
        """Grades this multivector can hold."""
        return self.type.grades

    def __getitem__(self, blade: Any) -> Any:
        """``A['e1^einf']``: the coefficient of a blade by name (0 for a blade outside the type).

        Any other key indexes the batch like NumPy: ``points[3]``, ``points[::2]``, ``points[mask]``.
        """
        if not isinstance(blade, str):
            if not self.batch_shape:
                raise OperandTypeError(f"index a single multivector by blade name (e.g. A['e1^einf']), not {blade!r}")
            key = blade if isinstance(blade, tuple) else (blade,)
            if any(k is Ellipsis for k in key) or len(key) > len(self.batch_shape):
                raise BatchShapeError(f"batch index {blade!r} must address the {len(self.batch_shape)} batch axes only")
            return self._new(self.type, self.values[(slice(None),) + key], self._form)
        index, sign = self.algebra.parse_blade(blade)
        position = self.type.position(index)
        if position is None:
            zero = np.zeros(self.batch_shape)
            return zero if self.batch_shape else 0.0
        value = self.values[position]
        return unwrap(value * sign if sign != 1.0 else value)

    def max_abs(self) -> Any:
        """The largest coefficient magnitude of each batch entry (0 for a multivector with no blades)."""
        if not len(self.type):
            return np.zeros(self.batch_shape)
        return np.max(np.abs(self.values), axis=0)

    def coefficient_norm(self) -> Any:
        """The Euclidean norm of each batch entry's coefficients (a size for tolerances, not the GA norm)."""
        if not len(self.type):
            return np.zeros(self.batch_shape)
        if is_symbolic(self.values):
            return np.sqrt(np.sum(np.abs(self.values) ** 2, axis=0))
        if np.iscomplexobj(self.values):
            return np.sqrt(np.einsum("i...,i...->...", self.values, np.conj(self.values)).real)
        return np.sqrt(np.einsum("i...,i...->...", self.values, self.values))

    def coefficients(self) -> dict[str, Coefficients]:
        """``{blade name: coefficient}`` for every blade of the type."""
        return {name: self[name] for name in self.type.names}

    def to_dense(self) -> np.ndarray:
        """Coefficients on all 2**n blades in the dense order, shape ``batch_shape + (2**n,)``."""
        dense = np.zeros(self.batch_shape + (self.algebra.size,), dtype=self.values.dtype)
        dense[..., list(self.type.indices)] = np.moveaxis(self.values, 0, -1)
        return dense

    def to_array(self) -> np.ndarray:
        """Coefficients on this multivector's own blades, shape ``batch_shape + (len(blades),)`` (a copy)."""
        return np.moveaxis(self.values, 0, -1).copy()

    def embed(self, type: BladeSet) -> MultiVector:
        """The same element on a larger blade set (zeros on the new blades)."""
        if type is self.type:
            return self
        missing = [i for i in self.type.indices if i not in type]
        if missing:
            names = ", ".join(self.algebra.blade_names[i] for i in missing)
            raise GradeError(f"cannot embed into {type}: it lacks the blades {names}")
        values = np.zeros((len(type),) + self.batch_shape, dtype=self.values.dtype)
        # every blade is in ``type`` (checked above), so no position is None
        values[[p for i in self.type.indices if (p := type.position(i)) is not None]] = self.values
        return self._new(type, values, self._form)

    def prune(self, tol: float = 1e-12) -> MultiVector:
        """Drop the blades whose coefficients are within ``tol`` of zero in every batch entry."""
        keep = [p for p in range(len(self.type)) if np.any(np.abs(self.values[p]) > tol)]
        return self._new(self.algebra.blade_set(self.type.indices[p] for p in keep), self.values[keep], self._form)

    # ------------------------------------------------------------------ operands
    def _operand(self, other: Any, what: str) -> MultiVector | None:
        if isinstance(other, MultiVector):
            if other.algebra is not self.algebra:
                raise AlgebraMismatchError(
                    f"cannot {what} an element of {self.algebra.name} and one of {other.algebra.name}: "
                    "operands must belong to the same algebra"
                )
            return other
        if isinstance(other, (int, float, complex, np.number, np.ndarray)):
            return None
        if hasattr(other, "__add__") and hasattr(other, "__mul__") and not isinstance(other, (str, bytes, list, tuple)):
            return None  # a symbolic scalar
        raise OperandTypeError(f"cannot {what} a multivector and a {type(other).__name__}")

    def _as_multivector(self, scalar: Any) -> MultiVector:
        values = as_coefficients(scalar)
        return self._new(self.algebra.blade_set((0,)), values[None])

    def _scaled(self, factor: Any) -> MultiVector:
        factor = as_coefficients(factor)
        return self._new(self.type, lift(self.values, factor.ndim) * factor, self._form)

    def _product(self, product: str, other: Any, reflected: bool = False) -> MultiVector:
        algebra = self.algebra
        if other.__class__ is MultiVector and other.algebra is algebra:  # the hot path: no coercion
            left, right = (other, self) if reflected else (self, other)
        else:
            operand = self._operand(other, f"take the {product} product of")
            if operand is None:
                operand = self._as_multivector(other)
            left, right = (operand, self) if reflected else (self, operand)
        kernel = algebra.bilinear_kernels.get((product, left.type.bits, right.type.bits))
        if kernel is None:
            kernel = algebra.bilinear_kernel(product, left.type, right.type)
        if left._form is None and right._form is None:
            form = None
        elif product == "outer":
            form = OUTER.get((left._form, right._form))
        else:
            form = _product_form(product, left, right)
        return MultiVector(algebra, kernel.out, kernel.evaluate(left.values, right.values), form)

    # ------------------------------------------------------------------ products
    def geometric(self, other: Any) -> MultiVector:
        """Geometric product AB (sec. 2.4.3)."""
        if other.__class__ is not MultiVector and self._operand(other, "multiply") is None:
            return self._scaled(other)
        return self._product("geometric", other)

    def outer(self, other: Any) -> MultiVector:
        """Outer product A ^ B (sec. 2.4.1)."""
        if other.__class__ is not MultiVector and self._operand(other, "take the outer product of") is None:
            return self._scaled(other)
        return self._product("outer", other)

    def left_contraction(self, other: Any) -> MultiVector:
        """Left contraction A _| B, the thesis's inner product (Table 2.6 ``LC``): grade s - r part of AB."""
        return self._product("left_contraction", other)

    def right_contraction(self, other: Any) -> MultiVector:
        """Right contraction A |_ B: the grade r - s part of AB."""
        return self._product("right_contraction", other)

    def scalar_product(self, other: Any) -> MultiVector:
        """Scalar product <AB>_0, as a multivector."""
        return self._product("scalar_product", other)

    def hestenes_inner(self, other: Any) -> MultiVector:
        """Hestenes inner product: the grade |r - s| part of AB, zero when either side is a scalar (CLUCalc ``.``)."""
        return self._product("hestenes_inner", other)

    def commutator(self, other: Any) -> MultiVector:
        """Commutator product A x B = (AB - BA) / 2."""
        return self._product("commutator", other)

    def anticommutator(self, other: Any) -> MultiVector:
        """Anticommutator product (AB + BA) / 2."""
        return self._product("anticommutator", other)

    def regressive(self, other: Any) -> MultiVector:
        """Regressive product A v B = comp^-1(comp(A) ^ comp(B)), with comp the right complement.

        Metric-free, so it works in degenerate algebras too; it spans the same blade as
        undual(dual(A) ^ dual(B)) and has the sign convention of clifford's ``vee`` and kingdon's ``&``.
        """
        return self._product("regressive", other)

    gp, op, lc, rc, sp, vee = geometric, outer, left_contraction, right_contraction, scalar_product, regressive

    __mul__ = geometric
    __xor__ = outer
    __or__ = left_contraction
    __and__ = regressive

    def __rmul__(self, other: Any) -> MultiVector:
        if self._operand(other, "multiply") is None:
            return self._scaled(other)
        return self._product("geometric", other, reflected=True)

    def __rxor__(self, other: Any) -> MultiVector:
        if self._operand(other, "take the outer product of") is None:
            return self._scaled(other)
        return self._product("outer", other, reflected=True)

    def __ror__(self, other: Any) -> MultiVector:
        return self._product("left_contraction", other, reflected=True)

    def __rand__(self, other: Any) -> MultiVector:
        return self._product("regressive", other, reflected=True)

    def __pow__(self, exponent: int) -> MultiVector:
        """A**n by repeated squaring for integer n >= 0; A**-n is the inverse to the power n."""
        if not isinstance(exponent, (int, np.integer)) or isinstance(exponent, bool):
            raise OperandTypeError(
                f"multivector powers need an integer exponent, got {exponent!r}; use exp/log otherwise"
            )
        base = self.inverse() if exponent < 0 else self
        exponent = abs(int(exponent))
        result = self._as_multivector(np.ones(self.batch_shape) if self.batch_shape else 1.0)
        while exponent:
            if exponent & 1:
                result = result * base
            exponent >>= 1
            if exponent:
                base = base * base
        return result

    def sandwich(self, operand: MultiVector) -> MultiVector:
        """V X ~V with this multivector as V, in one fused kernel (thesis eq. 2.35, 2.39)."""
        other = self._operand(operand, "apply a versor to")
        if other is None:
            other = self._as_multivector(operand)
        kernel = self.algebra.sandwich_kernel(self.type, other.type)
        return self._new(kernel.out, kernel(self.values, other.values), other._form)

    # ------------------------------------------------------------------ linear operations
    def __add__(self, other: Any) -> MultiVector:
        return self._combine(other, np.add, "add")

    __radd__ = __add__

    def __sub__(self, other: Any) -> MultiVector:
        return self._combine(other, np.subtract, "subtract")

    def __rsub__(self, other: Any) -> MultiVector:
        return (-self) + other

    def _combine(self, other: Any, ufunc: np.ufunc, what: str) -> MultiVector:
        """self + other or self - other, on the union of the two blade sets."""
        if other.__class__ is not MultiVector or other.algebra is not self.algebra:
            operand = self._operand(other, what)
            other = self._as_multivector(other) if operand is None else operand
        a, b = self.values, other.values
        form = None if self._form is None and other._form is None else SUM.get((self._form, other._form))
        ndim = len(broadcast_batch(a.shape[1:], b.shape[1:]))
        if other.type is self.type:
            return self._new(self.type, ufunc(lift(a, ndim), lift(b, ndim)), form)
        union, left, right, only = self.algebra.union_plan(self.type, other.type)
        shape = broadcast_batch(a.shape[1:], b.shape[1:])
        a, b = lift(a, len(shape)), lift(b, len(shape))
        values = np.empty((len(union),) + shape, dtype=np.result_type(a, b))
        values[left] = a
        if np.any(only):  # rows of the right operand that the left one lacks
            values[right[only]] = b[only] if ufunc is np.add else -b[only]
        if not np.all(only):
            shared = right[~only]
            values[shared] = ufunc(values[shared], b[~only])
        return self._new(union, values, form)

    def __neg__(self) -> MultiVector:
        return self._new(self.type, -self.values, self._form)

    def __pos__(self) -> MultiVector:
        return self

    def __truediv__(self, other: Any) -> MultiVector:
        operand = self._operand(other, "divide")
        if operand is None:
            divisor = as_coefficients(other)
            if checks_apply(divisor) and np.any(divisor == 0):
                raise NotInvertibleError("division of a multivector by zero")
            return self._new(self.type, lift(self.values, divisor.ndim) / divisor, self._form)
        return self * operand.inverse()

    def __rtruediv__(self, other: Any) -> MultiVector:
        return self.inverse() * other

    # ------------------------------------------------------------------ unary operations
    def _signed(self, kind: str) -> MultiVector:
        signs = per_blade(self.algebra.sign_vector(kind, self.type), self.values)
        return self._new(self.type, self.values * signs, self._form)

    def reverse(self) -> MultiVector:
        """Reverse ~A: the order of the vectors of each blade reversed, (-1)^(k(k-1)/2) on grade k."""
        return self._signed("reverse")

    def involution(self) -> MultiVector:
        """Grade involution: (-1)^k on grade k."""
        return self._signed("involution")

    def conjugate(self) -> MultiVector:
        """Clifford conjugate: reverse and grade involution together."""
        return self._signed("conjugate")

    __invert__ = reverse
    grade_involution = involution
    clifford_conjugate = conjugate

    def grade(self, *grades: int) -> MultiVector:
        """Grade projection <A>_k (several grades: their sum). ``A.grade(1)`` is the vector part."""
        type, keep = self.algebra.grade_plan(self.type, grades)
        return self._new(type, self.values[keep], self._form)

    def scalar(self) -> Coefficients:
        """The scalar part <A>_0, as a number (or an array for a batch)."""
        return self["1"]

    def dual(self) -> MultiVector:
        """Dual A* = A I^-1 = -A I in CGA (CONVENTIONS.md; the thesis's Maple ``dual``); a direct form becomes a
        standard one and back (:data:`~cgalab.algebra.forms.DUAL`)."""
        return self * self.algebra.pseudoscalar_inverse

    def undual(self) -> MultiVector:
        """Undual A I, the inverse of :meth:`dual` (it flips the form as the dual does)."""
        return self * self.algebra.pseudoscalar

    def norm2(self) -> Coefficients:
        """<A ~A>_0, the squared norm with its sign (0 for null elements such as points)."""
        kernel = self.algebra.bilinear_kernel("scalar_product", self.type, self.type)
        value = kernel(
            self.values, self.values * per_blade(self.algebra.sign_vector("reverse", self.type), self.values)
        )
        if value.shape[0] == 0:
            return np.zeros(self.batch_shape) if self.batch_shape else 0.0
        return unwrap(value[0])

    def norm(self) -> Coefficients:
        """sqrt(|<A ~A>_0|), also ``abs(A)``."""
        return np.sqrt(np.abs(self.norm2()))

    __abs__ = norm

    def normalized(self) -> MultiVector:
        """A copy scaled to norm 1; a :class:`NotInvertibleError` for null elements (norm 0)."""
        norm = self.norm()
        if checks_apply(np.asarray(norm)) and np.any(norm == 0):
            raise NotInvertibleError(f"cannot normalise {self._describe()}: its norm <A ~A>_0 is zero (a null element)")
        return self / norm

    def inverse(self) -> MultiVector:
        """The inverse A^-1 with A A^-1 = 1, for every invertible element (see :mod:`cgalab.algebra.inverse`)."""
        return _inverse(self)

    def versor_inverse(self) -> MultiVector:
        """~A / <A ~A>_0: the inverse of a versor (a product of invertible vectors), keeping the type."""
        return _versor_inverse(self)

    def exp(self) -> MultiVector:
        """exp of a bivector (plus scalar), in closed form (see :mod:`cgalab.algebra.exponential`)."""
        return _exp(self)

    def log(self) -> MultiVector:
        """Bivector B with exp(B) = A, for a rotor or motor A (see :mod:`cgalab.algebra.exponential`)."""
        return _log(self)

    # ------------------------------------------------------------------ comparison and printing
    def isclose(self, other: Any, rtol: float = 1e-9, atol: float = 1e-12) -> Any:
        """Per batch entry: are all coefficients within ``atol + rtol * |other|``? (bool or bool array)"""
        operand = self._operand(other, "compare")
        if operand is None:
            operand = self._as_multivector(other)
        union = self.algebra.blade_set(self.type.indices + operand.type.indices)
        a, b = self.embed(union).values, operand.embed(union).values
        ndim = len(broadcast_batch(a.shape[1:], b.shape[1:]))
        close = np.isclose(lift(a, ndim), lift(b, ndim), rtol=rtol, atol=atol)
        result = np.all(close, axis=0)
        return bool(result) if result.ndim == 0 else result

    def __eq__(self, other: Any) -> bool:
        """True when every coefficient of every batch entry agrees within the default tolerance."""
        try:
            return bool(np.all(self.isclose(other)))
        except CGAError:
            return False

    def __ne__(self, other: Any) -> bool:
        return not self == other

    def __float__(self) -> float:
        if self.batch_shape or any(i != 0 for i in self.type.indices):
            raise OperandTypeError(f"only an unbatched scalar converts to float, not {self._describe()}")
        return float(self.scalar())

    def __bool__(self) -> bool:
        raise OperandTypeError("the truth value of a multivector is ambiguous; compare with == or use isclose()")

    def _describe(self) -> str:
        batch = f" of batch shape {self.batch_shape}" if self.batch_shape else ""
        return f"a multivector on ({', '.join(self.type.names) or '0'}){batch}"

    def __repr__(self) -> str:
        """The terms in thesis notation and the form, ``-0.5einf + e0 (standard form)``; a batch by its type."""
        if self.batch_shape:
            form = f", form={self._form!r}" if self._form is not None else ""
            return (
                f"MultiVector({self.algebra.name}, batch_shape={self.batch_shape}, "
                f"blades=({', '.join(self.type.names)}){form})"
            )
        text = format_terms(self.type.names, self.values)
        return text if self._form is None else f"{text} ({FORM_NAMES[self._form]})"

    def __str__(self) -> str:
        """The terms alone, ``-0.5einf + e0`` (what ``print`` and f-strings show); a batch as ``repr``."""
        if self.batch_shape:
            return repr(self)
        return format_terms(self.type.names, self.values)

    def __format__(self, spec: str) -> str:
        if self.batch_shape or not spec:
            return str(self)
        return format_terms(self.type.names, self.values, spec)


#: how ``repr`` names each form
FORM_NAMES = {"standard": "standard form", "direct": "direct form", "both": "both forms"}


def _product_form(product: str, left: MultiVector, right: MultiVector) -> str | None:
    """The form of a product of two multivectors of which at least one has a form (:mod:`cgalab.algebra.forms`).

    (The outer product, :data:`~cgalab.algebra.forms.OUTER`, is read in :meth:`MultiVector._product`.) A
    geometric product with an untagged even operand (a scalar, a rotor, translator or motor: half of a sandwich
    V X ~V) keeps the other's form, one with an untagged pseudoscalar flips it (A I is the undual, A I^-1 the
    dual); every other product has none.
    """
    if product != "geometric" or (left._form is not None and right._form is not None):
        return None
    form, other = (left._form, right) if right._form is None else (right._form, left)
    bits, algebra = other.type.bits, other.algebra
    if bits == 1 << (algebra.size - 1):
        return DUAL[form]
    return None if bits & algebra.odd_bits else form


def unwrap(value: Any) -> Any:
    """A 0-d array or NumPy scalar as a plain Python number, bool, string or object; arrays of a batch unchanged."""
    if isinstance(value, (np.ndarray, np.generic)) and np.ndim(value) == 0:
        return value.item()
    return value


def format_terms(names: tuple[str, ...], values: np.ndarray, spec: str = ".6g") -> str:
    """``4e1 + 7einf + e0`` (thesis notation): unit coefficients are left out, zeros skipped."""
    parts: list[str] = []
    for name, value in zip(names, values):
        if is_symbolic(values):
            parts.append(f"({value})" + ("" if name == "1" else f"*{name}"))
            continue
        if value == 0:
            continue
        if np.iscomplexobj(value):
            text = f"({value:{spec}})"
            parts.append("+ " + (text if name == "1" else text + name))  # the sign is inside the parentheses
            continue
        magnitude = format(abs(float(value)), spec)
        sign = "-" if value < 0 else "+"
        body = magnitude if name == "1" else (name if magnitude == "1" else magnitude + name)
        parts.append(f"{sign} {body}")
    if not parts:
        return "0"
    text = " ".join(parts)
    if is_symbolic(values):
        return " + ".join(parts)
    return text[2:] if text.startswith("+ ") else "-" + text[2:]
