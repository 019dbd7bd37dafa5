"""Blade sets: the type of a multivector (the Gaigen 2 specialisation of thesis sec. 2.13.2).

A multivector knows which blades it can hold. A conformal point holds e1, e2, e3, einf, e0 (5 of the 32
blades); a rotor 1, e1^e2, e1^e3, e2^e3. The blade set is the single description of a type: the key of the
kernel cache, the type the compiler reports, and the comment in generated code.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from cgalab.algebra.algebra import Algebra


class BladeSet:
    """An ordered set of blades of one algebra, by dense index (CONVENTIONS order).

    Blade sets are interned by their algebra (``alg.blade_set(indices)``): equal sets are the same object,
    and ``bits`` (bit i set when dense blade i is present) is a cheap cache key.
    """

    __slots__ = ("algebra", "indices", "bits", "grades", "_position")

    def __init__(self, algebra: Algebra, indices: Iterable[int]):
        self.algebra = algebra
        self.indices: tuple[int, ...] = tuple(sorted(set(indices)))
        self.bits: int = sum(1 << i for i in self.indices)
        self.grades: frozenset[int] = frozenset(algebra.grade_of_index[i] for i in self.indices)
        self._position = {index: pos for pos, index in enumerate(self.indices)}

    def __len__(self) -> int:
        return len(self.indices)

    def __iter__(self):
        return iter(self.indices)

    def __contains__(self, index: int) -> bool:
        return index in self._position

    def position(self, index: int) -> int | None:
        """Where dense blade ``index`` sits in this set's coefficient array, or None when absent."""
        return self._position.get(index)

    @property
    def names(self) -> tuple[str, ...]:
        """Blade names in thesis notation, e.g. ``('e1', 'e2', 'e3', 'einf', 'e0')``."""
        return tuple(self.algebra.blade_names[i] for i in self.indices)

    @property
    def key(self) -> str:
        """Deterministic short name used in generated code: ``t`` and the hex of ``bits``."""
        return f"t{self.bits:x}"

    def __repr__(self) -> str:
        return "BladeSet(" + ", ".join(self.names or ("0",)) + ")"

    def __reduce__(self):
        return (self.algebra.blade_set, (self.indices,))
