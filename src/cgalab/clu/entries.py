"""Entries of values: CLUCalc's call operator on a value that is no macro, ``X(a1, a2, ...)``.

CLUCalc 4.3 (``CCLUCodeBase::OpFuncCall`` and ``GetObjectElements`` in CLUCodeBase_Operators.cpp) reads

- a **list** ``L(i)`` (from 1), ``L(i, j)`` = ``L(i)(j)``, ``L("key")`` (the value of the pair ``["key", v]`` in
  L; reading a key that is missing adds the pair ``["key", 0]``, as CLUCalc does);
- a **string** ``s(i)`` (its i-th character), ``s(i, j)`` (the characters i to j), ``s("sub")`` (the list of
  the positions where "sub" starts);
- a **matrix** ``M(i)`` (row i, a 1 x n matrix), ``M(i, j)`` (the entry), ``M(i, j, r, c)`` (the r x c matrix
  from row i, column j);
- a **multivector** ``X(k)``: the k-th coefficient in CLUCalc's order of the blades (:data:`CLUCALC_BLADES`:
  E3 ``1, e1, e2, e3, e23, e31, e12, I``, P3 and N3 as its e3ga, pga and confga bases list them; N3's base is
  ``e+``, ``e-``, with einf = e+ + e- and e0 = (e- - e+)/2, so ``VecN3(x, y, z)(5)`` is the e+ coefficient).

One argument that is a list is an index list: ``X([i, j])`` is ``X(i, j)``, and a list of index lists gives the
list of what each picks, ``s([[5, 9], [1]])`` (``GetObjectElements`` with ``bInList``; named entries are not
added then). An entry of a matrix or a multivector can be assigned, ``M(1, 2) = 5``, ``X(2) = 1``
(:func:`replaced`: the variable gets the changed value; values are never changed in place).
"""

from __future__ import annotations

from functools import cache
from typing import Any

import numpy as np

from cgalab.algebra import CGA, G3, P3, MultiVector
from cgalab.clu import values
from cgalab.clu.errors import ScriptError
from cgalab.clu.limits import Budget, HeldList

#: CLUCalc's blade order of each space, each blade a product of orthogonal basis vectors (CLU/e3ga.cxx, pga.cxx,
#: confga.cxx); P3's e4 is cgalab's P3 ``e0``, N3's ``p`` and ``m`` are e+ and e-
CLUCALC_BLADES = {
    "E3": ("", "1", "2", "3", "23", "31", "12", "123"),
    "P3": ("", "1", "2", "3", "4", "23", "31", "12", "41", "42", "43", "234", "314", "124", "321", "1234"),
    "N3": (
        "",
        "1",
        "2",
        "3",
        "p",
        "m",
        "23",
        "31",
        "12",
        "1p",
        "2p",
        "3p",
        "1m",
        "2m",
        "3m",
        "pm",
        "23p",
        "31p",
        "12p",
        "23m",
        "31m",
        "12m",
        "1pm",
        "2pm",
        "3pm",
        "123",
        "123p",
        "123m",
        "23pm",
        "31pm",
        "12pm",
        "123pm",
    ),
}
_SPACES = (("E3", G3), ("P3", P3), ("N3", CGA))


class Place:
    """Where an entry is read: the node's text and position, for the errors, and the run's budget."""

    def __init__(self, label: str, line: int, column: int, budget: Budget | None = None, base: str = ""):
        self.label, self.line, self.column, self.budget = label, line, column, budget
        self.base = base or label  # the text of what is indexed: ``L`` of ``L(2)``

    def error(self, message: str) -> ScriptError:
        return ScriptError(f"{self.label}: {message}", self.line, self.column)

    def pace(self) -> None:
        if self.budget is not None:
            self.budget.pace(self.line, self.column)


def read(value: Any, keys: list[Any], where: Place) -> Any:
    """``value(keys...)``, CLUCalc's ``OpFuncCall`` on a value that is no macro."""
    if not keys:
        raise where.error("an entry needs an index")
    if len(keys) == 1 and isinstance(keys[0], list):
        index = keys[0]
        return _elements(value, index, bool(index) and isinstance(index[0], list), where)
    return _elements(value, keys, False, where)


def _elements(value: Any, keys: list[Any], in_list: bool, where: Place) -> Any:
    if in_list and keys and isinstance(keys[0], list):  # a list of index lists: what each one picks
        found = HeldList()
        for k, key in enumerate(keys):
            where.pace()
            if not isinstance(key, list):
                raise where.error(f"entry {k + 1} of the index list is no list of indices")
            found.append(_elements(value, key, True, where))
        return found
    if not keys:
        raise where.error("an entry needs an index")
    if isinstance(value, list):
        return _list_entry(value, keys, not in_list, where)
    if isinstance(value, str):
        return _string_entry(value, keys, where)
    if isinstance(value, MultiVector):
        if len(keys) != 1:
            raise where.error("a multivector's coefficient takes one index")
        return coefficient(value, keys[0], where)
    matrices = values._matrices()
    if matrices is not None and isinstance(value, matrices.Matrix):
        return _matrix_entry(matrices, value, keys, where)
    if isinstance(value, values.Macro):
        raise where.error("call a macro with its arguments")
    raise where.error(f"{values.describe(value)} has no entries (only a list, string, matrix or multivector has)")


def _list_entry(value: Any, keys: list[Any], add_missing: bool, where: Place) -> Any:
    """CLUCalc's ``GetVarListElement``: each key one level deeper, a number from 1 or a pair's name."""
    for position, key in enumerate(keys):
        where.pace()
        if not isinstance(value, list):
            raise where.error(f"index {position + 1} reaches into {values.describe(value)}, not a list")
        if isinstance(key, str):
            for pair in value:
                if isinstance(pair, list) and len(pair) == 2 and pair[0] == key:
                    value = _deref(pair[1])
                    break
            else:
                if not (add_missing and len(keys) == 1):
                    raise where.error(f"the list has no entry named {key!r}")
                value.append(HeldList([key, 0.0]))  # CLUCalc adds the named entry it is asked for
                value = 0.0
            continue
        value = _deref(value[position_of(key, len(value), where) - 1])
    return value


def _string_entry(text: str, keys: list[Any], where: Place) -> Any:
    if len(keys) == 1 and isinstance(keys[0], str):
        key = keys[0]
        return HeldList(float(k + 1) for k in range(len(text)) if key and text.startswith(key, k))
    if len(keys) == 1:
        return text[position_of(keys[0], len(text), where, "the string has {size} characters") - 1]
    if len(keys) == 2:
        first, last = (position_of(k, len(text), where, "the string has {size} characters") for k in keys)
        return text[first - 1 : last]
    raise where.error("a string takes one index, two (from, to) or a string")


def _matrix_entry(matrices: Any, m: Any, keys: list[Any], where: Place) -> Any:
    rows, cols = m.shape
    if len(keys) == 1:
        i = position_of(keys[0], rows, where, "the matrix has {size} rows")
        return matrices.Matrix(m.array[i - 1 : i, :])
    if len(keys) == 2:
        return float(
            m.array[
                position_of(keys[0], rows, where, "the matrix has {size} rows") - 1,
                position_of(keys[1], cols, where, "the matrix has {size} columns") - 1,
            ]
        )
    if len(keys) == 4:
        i, j, r, c = (_whole(k, where) for k in keys)
        if not (1 <= i and 1 <= j and r >= 1 and c >= 1 and i + r - 1 <= rows and j + c - 1 <= cols):
            raise where.error(f"the {r} x {c} block from row {i}, column {j} is not inside the {rows} x {cols} matrix")
        return matrices.Matrix(m.array[i - 1 : i - 1 + r, j - 1 : j - 1 + c])
    raise where.error("a matrix takes one index (a row), two (an entry) or four (row, column, rows, columns)")


def coefficient(x: MultiVector, key: Any, where: Place) -> float:
    """The ``key``-th coefficient of ``x`` (from 1) in CLUCalc's order of its space's blades."""
    blade, norm = _blade(x, key, where)
    return (x * ~blade).scalar() / norm


def replaced(value: Any, keys: list[Any], new: Any, where: Place) -> Any:
    """``value`` with its entry ``keys`` set to ``new``: a matrix's entry (i, j) or a multivector's coefficient
    (CLUCalc's pointer to the entry, ``M(i, j) = v``, ``X(k) = v``); None where ``value`` is neither."""
    if len(keys) == 1 and isinstance(keys[0], list):
        keys = list(keys[0])
    if isinstance(value, MultiVector):
        if len(keys) != 1:
            raise where.error("a multivector's coefficient takes one index")
        blade, norm = _blade(value, keys[0], where)
        change = values.scalar(new, f"{where.label} = ...") - coefficient(value, keys[0], where)
        return value + change * blade
    matrices = values._matrices()
    if matrices is not None and isinstance(value, matrices.Matrix):
        if len(keys) != 2:
            raise where.error("a matrix's entry is assigned with two indices, M(i, j) = v")
        rows, cols = value.shape
        i = position_of(keys[0], rows, where, "the matrix has {size} rows")
        j = position_of(keys[1], cols, where, "the matrix has {size} columns")
        array = value.array.copy()
        array[i - 1, j - 1] = values.scalar(new, f"{where.label} = ...")
        return matrices.Matrix(array)
    return None


def position_of(key: Any, size: int, where: Place, has: str = "the list has {size} entries") -> int:
    """``key`` as a position 1 .. ``size``, or the error that says why not."""
    if not isinstance(key, float) or not key.is_integer() or not 1 <= key <= size:
        raise ScriptError(
            f"{where.base}({values.as_text(key)}): index {values.as_text(key)} is not a whole number "
            f"1 .. {size} ({has.format(size=size)})",
            where.line,
            where.column,
        )
    return int(key)


def _whole(key: Any, where: Place) -> int:
    if not isinstance(key, float) or not key.is_integer():
        raise where.error(f"index {values.as_text(key)} is not a whole number")
    return int(key)


def _blade(x: MultiVector, key: Any, where: Place) -> tuple[MultiVector, float]:
    for space, algebra in _SPACES:
        if x.algebra is algebra:
            blades = _blades(space)
            k = position_of(key, len(blades), where, f"{space} has {{size}} blades")
            return blades[k - 1]
    raise where.error("a coefficient by index is read from an E3, P3 or N3 multivector")


@cache
def _blades(space: str) -> tuple[tuple[MultiVector, float], ...]:
    """The blades of ``space`` in CLUCalc's order, each with <B ~B>, the norm that reads its coefficient."""
    algebra = dict(_SPACES)[space]
    if space == "N3":
        half = 0.5 * algebra.einf
        vectors = {"1": algebra.e1, "2": algebra.e2, "3": algebra.e3, "p": half - algebra.e0, "m": half + algebra.e0}
    else:
        names = algebra.vector_names
        vectors = {str(k + 1): algebra.blade(name) for k, name in enumerate(names)}
    found = []
    for word in CLUCALC_BLADES[space]:
        blade = algebra.scalar(1.0)
        for letter in word:
            blade = blade * vectors[letter]
        found.append((blade, float(np.asarray((blade * ~blade).scalar()))))
    return tuple(found)


# ---------------------------------------------------------------------------------------------------- slots
class Ref:
    """A reference (``b -> a``): the slot ``key`` of ``container``, a scope (dict) or a list."""

    __slots__ = ("container", "key")

    def __init__(self, container: Any, key: Any):
        self.container, self.key = container, key

    def get(self) -> Any:
        try:
            value = self.container[self.key]
        except (KeyError, IndexError):
            return 0.0  # CLUCalc: a reference to what no longer exists reads 0
        return value.get() if isinstance(value, Ref) else value

    def set(self, value: Any) -> None:
        put(self.container, self.key, value)


def put(container: Any, key: Any, value: Any) -> None:
    """Store ``value`` in a slot, through the reference the slot holds, if any."""
    present = container.get(key) if isinstance(container, dict) else container[key]
    if isinstance(present, Ref):
        present.set(value)
    else:
        container[key] = value


def final_slot(container: Any, key: Any) -> tuple[Any, Any]:
    """The slot that holds the value of the slot (``container``, ``key``), following the references in it."""
    while True:
        try:
            present = container[key]
        except (KeyError, IndexError):
            return container, key
        if not isinstance(present, Ref):
            return container, key
        container, key = present.container, present.key


def _deref(value: Any) -> Any:
    return value.get() if isinstance(value, Ref) else value
