"""Clifford algebras from a signature, with an optional change of basis (thesis sec. 2.3-2.7).

``Algebra(p, q, r)`` is the geometric algebra of a space with p vectors squaring to +1, q to -1 and r to 0.
The optional ``basis`` expresses the user's basis vectors in that orthogonal basis, which is how the
conformal algebra gets its null vectors einf = e- + e+ and e0 = (e- - e+)/2 (eq. 2.14). Blades are numbered
in the dense order of CONVENTIONS.md: by grade, then by the positions of their vectors
(1; e1, e2, e3, einf, e0; e1^e2, e1^e3, e1^einf, ... for CGA).

The ready-made algebras are :data:`G3` (Table 2.2), :data:`P3` (Table 2.3, e0^2 = 1) and :data:`CGA`
(Table 2.4). Creating an algebra computes no tables: they are built on first use and cached.
"""

from __future__ import annotations

import itertools
import weakref
from collections.abc import Iterable, Mapping, Sequence
from functools import cached_property
from typing import Any

import numpy as np

from cgalab.algebra import tables
from cgalab.algebra.bladeset import BladeSet
from cgalab.algebra.kernels import BilinearKernel, SandwichKernel, build_bilinear, build_sandwich
from cgalab.algebra.multivector import MultiVector
from cgalab.errors import BatchShapeError, NotInvertibleError, OperandTypeError, ParameterError, UnknownBladeError

PRODUCTS = (
    "geometric",
    "outer",
    "left_contraction",
    "right_contraction",
    "scalar_product",
    "hestenes_inner",
    "commutator",
    "anticommutator",
    "regressive",
)

#: every algebra of this process by its description, so that an unpickled one is the one already here
_ALGEBRAS: weakref.WeakValueDictionary[tuple[Any, ...], Algebra] = weakref.WeakValueDictionary()


class Algebra:
    """The geometric algebra of signature (p, q, r), optionally in a non-orthogonal basis.

    Parameters
    ----------
    p, q, r : int
        Numbers of basis vectors squaring to +1, -1 and 0.
    names : sequence of str, optional
        Names of the user's basis vectors, default ``e1 ... en``.
    basis : (n, n) array_like, optional
        Row i gives user vector i in the orthogonal basis (p positive, then q negative, then r null
        vectors). Default: the orthogonal basis itself. Must be invertible.
    name : str, optional
        Short name used in ``repr`` and generated code.

    Examples
    --------
    >>> from cgalab.algebra import Algebra
    >>> sta = Algebra(1, 3, names=("g0", "g1", "g2", "g3"))
    >>> (sta.g0 * sta.g0).scalar()
    1.0
    """

    def __init__(
        self,
        p: int,
        q: int = 0,
        r: int = 0,
        *,
        names: Sequence[str] | None = None,
        basis: Any = None,
        name: str | None = None,
    ):
        if min(p, q, r) < 0 or p + q + r == 0:
            raise ParameterError(f"signature ({p}, {q}, {r}) must be non-negative with at least one vector")
        n = p + q + r
        if n > 8:
            raise ParameterError(f"an algebra of {n} dimensions has {2**n} blades; cgalab supports up to 8 dimensions")
        self.signature = (p, q, r)
        self.dimension = n
        self.name = name or f"Cl({p},{q},{r})"
        self.vector_names: tuple[str, ...] = tuple(names) if names is not None else tuple(f"e{i + 1}" for i in range(n))
        if len(self.vector_names) != n or len(set(self.vector_names)) != n:
            raise ParameterError(f"need {n} distinct vector names, got {self.vector_names}")
        for vname in self.vector_names:
            if not vname.isidentifier() or "^" in vname:
                raise ParameterError(f"vector name {vname!r} must be a Python identifier")
        self.squares = (1.0,) * p + (-1.0,) * q + (0.0,) * r
        self.basis = np.eye(n) if basis is None else np.array(basis, dtype=float)
        if self.basis.shape != (n, n) or abs(np.linalg.det(self.basis)) < 1e-12:
            raise BatchShapeError(f"basis must be an invertible {n}x{n} matrix, got shape {self.basis.shape}")
        self.masks: tuple[int, ...] = tuple(
            sum(1 << i for i in combo) for grade in range(n + 1) for combo in itertools.combinations(range(n), grade)
        )
        self.index_of_mask = {mask: i for i, mask in enumerate(self.masks)}
        self.grade_of_index: tuple[int, ...] = tuple(tables.popcount(m) for m in self.masks)
        self.blade_names: tuple[str, ...] = tuple(self._mask_name(m) for m in self.masks)
        self._blade_sets: dict[tuple[int, ...], BladeSet] = {}
        self._parsed: dict[str, tuple[int, float]] = {}  # cache: blade name -> (index, sign)
        self._named_sets: dict[tuple[str, ...], BladeSet] = {}  # cache: blade names -> their interned set
        self._tables: dict[str, np.ndarray] = {}
        self._sign_vectors: dict[tuple[str, int], np.ndarray] = {}
        self._union_plans: dict[tuple[int, int], tuple[BladeSet, np.ndarray, np.ndarray, np.ndarray]] = {}
        self._grade_plans: dict[tuple[int, tuple[int, ...]], tuple[BladeSet, np.ndarray]] = {}
        self.bilinear_kernels: dict[tuple[str, int, int], BilinearKernel] = {}
        self.sandwich_kernels: dict[tuple[int, int], SandwichKernel] = {}
        self._description = (p, q, r, self.vector_names, tuple(map(tuple, self.basis.tolist())), self.name)
        _ALGEBRAS.setdefault(self._description, self)

    def __reduce__(self) -> tuple[Any, ...]:
        """Pickling: an algebra is restored as this process's algebra of the same signature, basis and names
        (operands must share their algebra object), or built anew where there is none."""
        return (_restore, self._description)

    def __copy__(self) -> Algebra:
        return self

    def __deepcopy__(self, memo: dict[int, Any]) -> Algebra:
        return self

    @classmethod
    def conformal(cls, base: int = 3, *, names: Sequence[str] | None = None, name: str | None = None) -> Algebra:
        """The conformal model of ``base``-dimensional Euclidean space, G(base+1, 1) (thesis sec. 2.7).

        Basis e1 ... e_base, einf, e0 with einf = e- + e+ and e0 = (e- - e+)/2 (eq. 2.14), so that
        einf . e0 = -1 (eq. 2.16). ``Algebra.conformal(3)`` is :data:`cgalab.algebra.CGA`.
        """
        if base < 1:
            raise ParameterError(f"the conformal model needs a base space of dimension >= 1, got {base}")
        n = base + 2
        basis = np.eye(n)
        basis[base, base:] = (1.0, 1.0)  # einf = e+ + e-
        basis[base + 1, base:] = (-0.5, 0.5)  # e0 = (e- - e+) / 2
        vector_names = names if names is not None else (*(f"e{i + 1}" for i in range(base)), "einf", "e0")
        return cls(base + 1, 1, names=vector_names, basis=basis, name=name or f"CGA{base}")

    # ----------------------------------------------------------------- blades and names
    def _mask_name(self, mask: int) -> str:
        if mask == 0:
            return "1"
        return "^".join(self.vector_names[i] for i in range(self.dimension) if mask >> i & 1)

    @property
    def size(self) -> int:
        """Number of blades, 2**n."""
        return len(self.masks)

    @cached_property
    def metric(self) -> np.ndarray:
        """Inner products of the user's basis vectors, e.g. einf . e0 = -1 in CGA (eq. 2.16)."""
        return self.basis @ np.diag(self.squares) @ self.basis.T

    @cached_property
    def grades(self) -> np.ndarray:
        """Grade of each dense blade."""
        return np.array(self.grade_of_index)

    @cached_property
    def odd_bits(self) -> int:
        """The blades of odd grade as a :attr:`BladeSet.bits` mask: ``type.bits & odd_bits == 0`` for an even type."""
        return sum(1 << i for i, grade in enumerate(self.grade_of_index) if grade % 2)

    def parse_blade(self, name: str) -> tuple[int, float]:
        """Dense index and sign of a blade name: ``'einf^e1'`` is ``-1`` times blade ``e1^einf``.

        Raises :class:`UnknownBladeError` for unknown vector names or repeated vectors.
        """
        found = self._parsed.get(name)
        if found is None:
            found = self._parsed[name] = self._parse_blade(name)
        return found

    def _parse_blade(self, name: str) -> tuple[int, float]:
        text = name.strip()
        if text in ("1", ""):
            return 0, 1.0
        mask, sign = 0, 1.0
        for part in text.split("^"):
            part = part.strip()
            if part not in self.vector_names:
                raise UnknownBladeError(
                    f"{name!r} is not a blade of {self.name}: {part!r} is not one of its vectors "
                    f"{', '.join(self.vector_names)}"
                )
            bit = 1 << self.vector_names.index(part)
            if mask & bit:
                raise UnknownBladeError(f"{name!r} repeats the vector {part!r}; the outer product makes it zero")
            sign *= tables.reorder_sign(mask, bit)
            mask |= bit
        return self.index_of_mask[mask], sign

    def blade_set(self, indices: Iterable[int]) -> BladeSet:
        """The interned :class:`BladeSet` of the given dense indices."""
        key = tuple(sorted(set(indices)))
        found = self._blade_sets.get(key)
        if found is None:
            found = self._blade_sets[key] = BladeSet(self, key)
        return found

    def named_set(self, names: tuple[str, ...]) -> BladeSet:
        """The interned :class:`BladeSet` of the blades named (in any order and orientation)."""
        found = self._named_sets.get(names)
        if found is None:
            found = self._named_sets[names] = self.blade_set(self.parse_blade(b)[0] for b in names)
        return found

    def grade_set(self, *grades: int) -> BladeSet:
        """All blades of the given grades, e.g. ``CGA.grade_set(1)`` (vectors) or ``(0, 2)`` (rotors...)."""
        return self.blade_set(i for i, g in enumerate(self.grade_of_index) if g in grades)

    def union_plan(self, left: BladeSet, right: BladeSet) -> tuple[BladeSet, np.ndarray, np.ndarray, np.ndarray]:
        """The blade set of a sum, where each operand's coefficients go in it, and which of the right operand's
        blades the left one lacks (cached)."""
        key = (left.bits, right.bits)
        plan = self._union_plans.get(key)
        if plan is None:
            union = self.blade_set(left.indices + right.indices)
            plan = (
                union,
                np.array([union.position(i) for i in left.indices], dtype=np.intp),
                np.array([union.position(i) for i in right.indices], dtype=np.intp),
                np.array([i not in left for i in right.indices], dtype=bool),
            )
            self._union_plans[key] = plan
        return plan

    def grade_plan(self, type: BladeSet, grades: tuple[int, ...]) -> tuple[BladeSet, np.ndarray]:
        """The blades of ``type`` of the given grades, and their positions in it (cached)."""
        key = (type.bits, grades)
        plan = self._grade_plans.get(key)
        if plan is None:
            keep = [p for p, i in enumerate(type.indices) if self.grade_of_index[i] in grades]
            plan = (self.blade_set(type.indices[p] for p in keep), np.array(keep, dtype=np.intp))
            self._grade_plans[key] = plan
        return plan

    # ----------------------------------------------------------------- tables (built lazily)
    def table(self, product: str) -> np.ndarray:
        """The (2**n, 2**n, 2**n) table of a product: ``table[k, i, j]`` = coefficient of blade k in i o j."""
        found = self._tables.get(product)
        if found is not None:
            return found
        if product not in PRODUCTS:
            raise ParameterError(f"unknown product {product!r}; known: {', '.join(PRODUCTS)}")
        if product == "geometric":
            found = tables.geometric_product(self.squares, self.basis, self.masks)
        elif product == "outer":
            found = tables.outer_product(self.masks)
        elif product == "regressive":
            found = tables.regressive_table(self.table("outer"), self.complement_matrix)
        else:
            found = tables.product_table(product, self.table("geometric"), self.grades)
        self._tables[product] = found
        return found

    @cached_property
    def reverse_signs(self) -> np.ndarray:
        """(-1)^(k(k-1)/2) for each dense blade of grade k."""
        g = self.grades
        return np.where((g * (g - 1) // 2) % 2 == 0, 1.0, -1.0)

    def sign_vector(self, kind: str, type: BladeSet) -> np.ndarray:
        """Signs of ``reverse``, ``involution`` or ``conjugate`` on the blades of ``type`` (cached)."""
        key = (kind, type.bits)
        found = self._sign_vectors.get(key)
        if found is None:
            g = self.grades[list(type.indices)]
            reverse = np.where((g * (g - 1) // 2) % 2 == 0, 1.0, -1.0)
            involution = np.where(g % 2 == 0, 1.0, -1.0)
            found = {"reverse": reverse, "involution": involution, "conjugate": reverse * involution}[kind]
            self._sign_vectors[key] = found
        return found

    @cached_property
    def pseudoscalar_inverse(self) -> MultiVector:
        """I^-1 = I / I^2; a :class:`NotInvertibleError` in a degenerate algebra (r > 0)."""
        square = (self.pseudoscalar * self.pseudoscalar).scalar()
        if square == 0:
            raise NotInvertibleError(
                f"{self.name} is degenerate (signature {self.signature}): its pseudoscalar squares to 0, so the "
                "dual A I^-1 is undefined; use the regressive product (&) or the complement instead"
            )
        return self.pseudoscalar / square

    @cached_property
    def complement_matrix(self) -> np.ndarray:
        """Right complement on dense coefficients: e_A ^ comp(e_A) = pseudoscalar."""
        return tables.complement_matrix(self.masks, self.dimension)

    # ----------------------------------------------------------------- kernels (built lazily)
    def bilinear_kernel(self, product: str, left: BladeSet, right: BladeSet) -> BilinearKernel:
        """The cached kernel of ``product`` for operands of blade sets ``left`` and ``right``."""
        key = (product, left.bits, right.bits)
        kernel = self.bilinear_kernels.get(key)
        if kernel is None:
            kernel = self.bilinear_kernels[key] = build_bilinear(self, product, left, right)
        return kernel

    def sandwich_kernel(self, versor: BladeSet, operand: BladeSet) -> SandwichKernel:
        """The cached kernel of V X ~V for blade sets of V and X."""
        key = (versor.bits, operand.bits)
        kernel = self.sandwich_kernels.get(key)
        if kernel is None:
            kernel = self.sandwich_kernels[key] = build_sandwich(self, versor, operand)
        return kernel

    # ----------------------------------------------------------------- constructors
    def multivector(
        self, values: Any = None, blades: Iterable[str | int] | BladeSet | None = None, **coefficients: Any
    ) -> MultiVector:
        """A multivector from coefficients.

        ``alg.multivector({'e1': 2, 'e1^einf': 1})``, ``alg.multivector([2, 1], blades=['e1', 'e1^einf'])``
        or ``alg.multivector(e1=2, e0=1)``. Coefficients may be NumPy arrays (a batch; the last axis of
        ``values`` runs over ``blades``).
        """
        if isinstance(values, Mapping) or values is None:
            mapping = dict(values or {})
            mapping.update(coefficients)
            return MultiVector.from_mapping(self, mapping)
        if coefficients:
            raise OperandTypeError("pass coefficients either as values with blades, or by name, not both")
        if blades is None:
            raise OperandTypeError("multivector(values) needs the blades the values belong to (or use from_dense)")
        return MultiVector.from_blades(self, values, blades)

    def from_rows(self, rows: Any, blades: Iterable[str] | BladeSet) -> MultiVector:
        """A multivector from blade-first coefficient rows (see :meth:`MultiVector.from_rows`)."""
        return MultiVector.from_rows(self, rows, blades)

    def from_dense(self, array: Any) -> MultiVector:
        """A multivector from an array of shape (..., 2**n) in the dense blade order (CONVENTIONS.md)."""
        return MultiVector.from_dense(self, array)

    def scalar(self, value: Any) -> MultiVector:
        """The scalar ``value`` (a number or an array of a batch) as a multivector."""
        return self.multivector(
            np.asarray(value)[..., None] if not isinstance(value, (int, float)) else [value], blades=[0]
        )

    def vector(self, values: Any) -> MultiVector:
        """A vector from an array of shape (..., n) on the user's basis vectors."""
        return self.multivector(values, blades=self.grade_set(1))

    def blade(self, name: str) -> MultiVector:
        """The basis blade of that name, with its sign: ``CGA.blade('einf^e1') == -CGA.blade('e1^einf')``."""
        index, sign = self.parse_blade(name)
        return self.multivector([sign], blades=[index])

    @cached_property
    def pseudoscalar(self) -> MultiVector:
        """The unit pseudoscalar, the outer product of the basis vectors in order (CGA: e1^e2^e3^einf^e0)."""
        return self.multivector([1.0], blades=[self.size - 1])

    @property
    def I(self) -> MultiVector:  # noqa: E743 - the thesis's name
        """Alias of :attr:`pseudoscalar`."""
        return self.pseudoscalar

    def __getattr__(self, attr: str) -> MultiVector:
        # Basis vectors as attributes: CGA.e1, CGA.einf. Only called when normal lookup fails.
        if attr.startswith("__") or "vector_names" not in self.__dict__:
            raise AttributeError(attr)
        if attr in self.vector_names:
            return self.blade(attr)
        raise AttributeError(f"{self.name} has no basis vector or attribute {attr!r}")

    def __dir__(self) -> list[str]:
        return sorted(set(super().__dir__()) | set(self.vector_names))

    def __repr__(self) -> str:
        p, q, r = self.signature
        return f"Algebra({p}, {q}, {r}, names={self.vector_names!r}, name={self.name!r})"


def _restore(
    p: int, q: int, r: int, names: tuple[str, ...], basis: tuple[tuple[float, ...], ...], name: str
) -> Algebra:
    """The algebra of this description (the unpickling of :meth:`Algebra.__reduce__`)."""
    found = _ALGEBRAS.get((p, q, r, names, basis, name))
    return found if found is not None else Algebra(p, q, r, names=names, basis=basis, name=name)
