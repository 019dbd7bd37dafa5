"""CLUCalc's matrices: the :class:`Matrix` value and its built-ins (NumPy underneath), with CLUCalc 4.3's forms.

- ``Matrix([[a, b], [c, d]])`` (a list of rows), ``Matrix([a, b, c])`` (one column, as CLUCalc's CastToMatrix
  makes it), ``Matrix(rows, cols)`` (zeros),
  ``Matrix(M)`` (a copy); ``IdMatrix(n)``; ``ReshapeMatrix(M, rows, cols)`` (the entries row by row);
  ``ResizeMatrix(M, rows, cols)`` (cut or padded with zeros); ``AddRows``/``AddCols(A, B)`` (B below, beside A);
  ``GetRows(M, first, count)``.
- ``det(M)``, ``inv(M)`` (``inv`` of a multivector is its inverse), ``SVD(M)`` = ``[U, D, V]`` with M = U D V^T
  in CLUCalc's layout (CLU's Matrix::SVD and SVDOrder): U rows x cols, D the cols x cols diagonal of the singular
  values in ascending order, V cols x cols orthogonal (a matrix of fewer rows than columns: U's last columns and
  D's first entries are the zeros);
  ``EigenValues(M)`` = ``[re, im]`` (1 x n matrices) and ``Eigen(M)`` = ``[re, im, re vectors, im vectors]``
  (vectors as columns), in descending order of the real part; ``DiagToRow``/``Diag2Row(M)`` (the diagonal as a
  row), ``RowToDiag``/``Row2Diag(R)`` (a row or column as a diagonal matrix).
- ``MV2Matrix(X[, mask])``: the coefficients of a multivector (a list of them: one column each) as a column over
  all blades of its algebra; ``Matrix2MV(M[, mask])``: back (8 rows: E3, 16: P3, 32: N3; several columns give a
  list); ``GetMVProductMatrix(A, op[, mask])``: the matrix P with MV2Matrix(A op X) = P MV2Matrix(X), op one of
  ``MVOP_GEO``, ``MVOP_INNER``, ``MVOP_OUTER`` (A a list: the rows of each stacked). The blades are in cgalab's
  order (``algebra.blade_names``), not CLUCalc's; a mask is a list over the blades, 0 to leave one out.

A matrix prints as its rows; ``M(i, j)`` is an entry (:func:`index`) and ``M + N``, ``M * N``, ``M * s``,
``M + s``, ``M > s``, ``M && s``, ``M .&& N`` (element-wise, 1 and 0), ``"text" + M`` the matrix operations of
:func:`binary`, ``-M``, ``~M`` (the transpose), ``!M``, ``!!M`` those of :func:`unary` (the interpreter's
operators route matrices here).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from cgalab.algebra import CGA, G3, P3, MultiVector
from cgalab.clu import builtins_session
from cgalab.clu.builtins_session import number
from cgalab.clu.limits import HeldList, HeldStr
from cgalab.clu.values import OperandError, as_text, describe, integer, is_number, simplify


class Matrix:
    """A real matrix of a script (rows x cols, float64)."""

    def __init__(self, array: Any):
        array = np.array(array, dtype=float)
        if array.ndim == 1:
            array = array[None, :]
        if array.ndim != 2:
            raise OperandError("a matrix needs rows of numbers")
        self.array = array

    @property
    def shape(self) -> tuple[int, int]:
        return self.array.shape

    # the run's size budget (cgalab.clu.limits.flat_size) counts a matrix as it counts a batch: its array's bytes
    @property
    def values(self) -> np.ndarray:
        return self.array

    @property
    def batch_shape(self) -> tuple[int, int]:
        return self.array.shape

    def __repr__(self) -> str:
        return (
            "["
            + ", ".join("[" + ", ".join(f"{v:.6g}" if v != 0 else "0" for v in row) + "]" for row in self.array)
            + "]"
        )

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Matrix) and other.shape == self.shape and bool(np.all(other.array == self.array))

    __hash__ = None  # type: ignore[assignment]  # a mutable value compared entry by entry: unhashable

    def map(self, function: Any) -> Matrix:
        return Matrix(np.vectorize(lambda v: float(function(float(v))), otypes=[float])(self.array))

    def fold_rows(self, name: str) -> Any:
        """sum/prod (a column matrix) or min/max (a list) of each row, as CLUCalc's functions of a matrix give."""
        if self.array.size == 0:
            raise OperandError(f"{name} of an empty matrix")
        if name == "sum":
            return Matrix(self.array.sum(axis=1)[:, None])
        if name == "sub":
            return Matrix((self.array[:, 0] - self.array[:, 1:].sum(axis=1))[:, None])
        if name == "prod":
            return Matrix(self.array.prod(axis=1)[:, None])
        return HeldList([float(v) for v in (self.array.min(axis=1) if name == "min" else self.array.max(axis=1))])


def _matrix(value: Any, name: str) -> Matrix:
    if not isinstance(value, Matrix):
        raise OperandError(f"{name} needs a matrix, got {describe(value)}")
    return value


def _reserve(entries: int, name: str) -> None:
    if entries > builtins_session.MAX_ENTRIES:
        raise OperandError(f"{name}: {entries} entries is more than a built-in may make")


def _numbers(row: Any, name: str) -> list[float]:
    if not isinstance(row, list):
        raise OperandError(f"{name} needs rows that are lists of numbers, got {describe(row)}")
    values = []
    for v in row:
        x = number(v, f"{name}'s entry")
        values.append(float(x))
    return values


def make_matrix(*args: Any) -> Matrix:
    """Matrix(rows), Matrix(row), Matrix(rows, cols), Matrix(M): see the module."""
    if len(args) == 2:
        rows, cols = (integer(a, "Matrix's size", 0, builtins_session.MAX_ENTRIES) for a in args)
        _reserve(rows * cols, "Matrix")
        return Matrix(np.zeros((rows, cols)))
    (value,) = args
    if isinstance(value, Matrix):
        return Matrix(value.array.copy())
    if isinstance(value, list):
        if value and all(isinstance(row, list) for row in value):
            table = [_numbers(row, "Matrix") for row in value]
            if len({len(row) for row in table}) > 1:
                raise OperandError("Matrix needs rows of one length")
            _reserve(sum(map(len, table)), "Matrix")
            return Matrix(np.array(table).reshape(len(table), -1))
        _reserve(len(value), "Matrix")
        return Matrix(np.array(_numbers(value, "Matrix")).reshape(-1, 1))
    raise OperandError(f"Matrix takes a list of rows, a list of numbers or a size, got {describe(value)}")


def id_matrix(n: Any) -> Matrix:
    """IdMatrix(n): the n x n identity."""
    size = integer(n, "IdMatrix's size", 1, 4096)
    _reserve(size * size, "IdMatrix")
    return Matrix(np.eye(size))


def reshape_matrix(m: Any, rows: Any, cols: Any) -> Matrix:
    """ReshapeMatrix(M, rows, cols): M's entries, row by row, in rows x cols (the same number of entries)."""
    m = _matrix(m, "ReshapeMatrix")
    r, c = (
        integer(rows, "ReshapeMatrix's rows", 1, m.array.size),
        integer(cols, "ReshapeMatrix's cols", 1, m.array.size),
    )
    if r * c != m.array.size:
        raise OperandError(f"ReshapeMatrix: {m.shape[0]} x {m.shape[1]} entries do not fill {r} x {c}")
    return Matrix(m.array.reshape(r, c))


def resize_matrix(m: Any, rows: Any, cols: Any) -> Matrix:
    """ResizeMatrix(M, rows, cols): M cut to, or padded with zeros to, rows x cols."""
    m = _matrix(m, "ResizeMatrix")
    r, c = (integer(a, "ResizeMatrix's size", 1, builtins_session.MAX_ENTRIES) for a in (rows, cols))
    _reserve(r * c, "ResizeMatrix")
    out = np.zeros((r, c))
    keep_r, keep_c = min(r, m.shape[0]), min(c, m.shape[1])
    out[:keep_r, :keep_c] = m.array[:keep_r, :keep_c]
    return Matrix(out)


def add_rows(a: Any, b: Any) -> Matrix:
    """AddRows(A, B): B's rows below A's."""
    a, b = _matrix(a, "AddRows"), _matrix(b, "AddRows")
    if a.shape[1] != b.shape[1]:
        raise OperandError("AddRows needs matrices with the same number of columns")
    return Matrix(np.vstack([a.array, b.array]))


def add_cols(a: Any, b: Any) -> Matrix:
    """AddCols(A, B): B's columns right of A's."""
    a, b = _matrix(a, "AddCols"), _matrix(b, "AddCols")
    if a.shape[0] != b.shape[0]:
        raise OperandError("AddCols needs matrices with the same number of rows")
    return Matrix(np.hstack([a.array, b.array]))


def get_rows(m: Any, first: Any, count: Any) -> Matrix:
    """GetRows(M, first, count): count rows from row first (from 1)."""
    m = _matrix(m, "GetRows")
    start = integer(first, "GetRows' first row", 1, m.shape[0])
    n = integer(count, "GetRows' count", 1, m.shape[0] - start + 1)
    return Matrix(m.array[start - 1 : start - 1 + n])


def _square(m: Any, name: str) -> np.ndarray:
    m = _matrix(m, name)
    if m.shape[0] != m.shape[1] or m.array.size == 0:
        raise OperandError(f"{name} needs a square matrix, got {m.shape[0]} x {m.shape[1]}")
    if not np.all(np.isfinite(m.array)):
        raise OperandError(f"{name} needs finite entries")
    return m.array


def det(m: Any) -> float:
    """det(M) of a square matrix."""
    return float(np.linalg.det(_square(m, "det")))


def inverse(x: Any) -> Any:
    """inv(M) of a square matrix; inv(X) of a multivector or a number, its inverse."""
    if isinstance(x, Matrix):
        a = _square(x, "inv")
        if abs(np.linalg.det(a)) <= 1e-300 or np.linalg.cond(a) > 1e15:
            raise OperandError("inv: the matrix is singular")
        return Matrix(np.linalg.inv(a))
    if isinstance(x, MultiVector):
        return simplify(x.inverse())
    value = number(x, "inv's argument")
    if value == 0:
        raise OperandError("inv of zero")
    return 1.0 / value


def svd(m: Any) -> HeldList:
    """SVD(M) = [U, D, V], M = U D V^T: see the module."""
    m = _matrix(m, "SVD")
    if m.array.size == 0 or not np.all(np.isfinite(m.array)):
        raise OperandError("SVD needs a non-empty matrix of finite numbers")
    rows, cols = m.shape
    u, s, vt = np.linalg.svd(m.array, full_matrices=True)  # descending; u rows x rows, vt cols x cols
    values = np.zeros(cols)
    values[: len(s)] = s
    left = np.zeros((rows, cols))
    left[:, : min(rows, cols)] = u[:, : min(rows, cols)]
    order = np.argsort(values, kind="stable")  # ascending, as SVDOrder(..., bDescending = false)
    return HeldList([Matrix(left[:, order]), Matrix(np.diag(values[order])), Matrix(vt.T[:, order])])


def _eigen(m: Any, name: str) -> tuple[np.ndarray, np.ndarray]:
    values, vectors = np.linalg.eig(_square(m, name))
    order = np.lexsort((-values.imag, -values.real))
    return values[order], vectors[:, order]


def eigen_values(m: Any) -> HeldList:
    """EigenValues(M) = [re, im] (1 x n matrices)."""
    values, _ = _eigen(m, "EigenValues")
    return HeldList([Matrix(values.real), Matrix(values.imag)])


def eigen(m: Any) -> HeldList:
    """Eigen(M) = [re, im, re vectors, im vectors] (the vectors as columns, unit length)."""
    values, vectors = _eigen(m, "Eigen")
    return HeldList([Matrix(values.real), Matrix(values.imag), Matrix(vectors.real), Matrix(vectors.imag)])


def diag_to_row(m: Any) -> Matrix:
    """DiagToRow(M): M's diagonal as a 1 x n matrix."""
    return Matrix(np.diag(_matrix(m, "DiagToRow").array))


def row_to_diag(m: Any) -> Matrix:
    """RowToDiag(R): a row (or column) as the diagonal of a square matrix."""
    m = _matrix(m, "RowToDiag")
    if 1 not in m.shape:
        raise OperandError(f"RowToDiag needs a row or a column, got {m.shape[0]} x {m.shape[1]}")
    return Matrix(np.diag(m.array.ravel()))


# ------------------------------------------------------------------------------------ multivectors as columns
MVOP_GEO, MVOP_INNER, MVOP_OUTER, MVOP_ADD, MVOP_SUB, MVOP_DUAL, MVOP_REVERSE, MVOP_INVOLUTE = map(float, range(8))


def _coefficients(x: MultiVector) -> np.ndarray:
    return np.array([float(x[n]) if n in x.type.names else 0.0 for n in x.algebra.blade_names])


def _mask(mask: Any, algebra: Any, name: str) -> np.ndarray:
    """The blades a mask keeps (indices into blade_names)."""
    if mask is None:
        return np.arange(algebra.size)
    if not isinstance(mask, list) or len(mask) != algebra.size:
        raise OperandError(f"{name}'s mask must be a list of {algebra.size} entries (one per blade)")
    return np.array([k for k, v in enumerate(mask) if number(v, f"{name}'s mask") != 0], dtype=int)


def _multivectors(value: Any, name: str) -> list[MultiVector]:
    items = value if isinstance(value, list) else [value]
    if not items or not all(isinstance(x, MultiVector) and x.batch_shape == () for x in items):
        raise OperandError(f"{name} needs a multivector or a list of multivectors, got {describe(value)}")
    if len({id(x.algebra) for x in items}) > 1:
        raise OperandError(f"{name}: the multivectors belong to different algebras")
    return items


def mv_to_matrix(x: Any, mask: Any = None) -> Matrix:
    """MV2Matrix(X[, mask]) / MV2Matrix([X, Y, ...][, mask]): coefficient columns."""
    items = _multivectors(x, "MV2Matrix")
    keep = _mask(mask, items[0].algebra, "MV2Matrix")
    return Matrix(np.stack([_coefficients(item)[keep] for item in items], axis=1))


_ALGEBRAS = {G3.size: G3, P3.size: P3, CGA.size: CGA}


def matrix_to_mv(m: Any, mask: Any = None) -> Any:
    """Matrix2MV(M[, mask]): the multivector of a coefficient column (a list of them for several columns)."""
    m = _matrix(m, "Matrix2MV")
    if mask is None:
        algebra = _ALGEBRAS.get(m.shape[0])
        if algebra is None:
            raise OperandError(f"Matrix2MV needs 8 (E3), 16 (P3) or 32 (N3) rows, got {m.shape[0]}")
        keep = np.arange(algebra.size)
    else:
        if not isinstance(mask, list) or len(mask) not in _ALGEBRAS:
            raise OperandError("Matrix2MV's mask must be a list over the blades of E3, P3 or N3")
        algebra = _ALGEBRAS[len(mask)]
        keep = _mask(mask, algebra, "Matrix2MV")
        if len(keep) != m.shape[0]:
            raise OperandError(f"Matrix2MV: the mask keeps {len(keep)} blades, the matrix has {m.shape[0]} rows")
    names = [algebra.blade_names[k] for k in keep]
    columns = [simplify(algebra.from_rows(list(m.array[:, c]), names)) for c in range(m.shape[1])]
    return columns[0] if len(columns) == 1 else HeldList(columns)


def mv_product_matrix(a: Any, op: Any, mask: Any = None, side: Any = 1.0) -> Matrix:
    """GetMVProductMatrix(A, op[, mask[, left]]): P with MV2Matrix(A op X) = P MV2Matrix(X) (left 0: of X op A;
    the rows of a list of A stacked)."""
    items = _multivectors(a, "GetMVProductMatrix")
    algebra = items[0].algebra
    which = integer(op, "GetMVProductMatrix's operation", 0, 7)
    products = {0: lambda x, y: x * y, 1: lambda x, y: x.hestenes_inner(y), 2: lambda x, y: x ^ y}
    if which not in products:
        raise OperandError("GetMVProductMatrix takes MVOP_GEO, MVOP_INNER or MVOP_OUTER")
    if is_number(mask):  # (A, op, left)
        mask, side = None, mask
    keep = _mask(mask, algebra, "GetMVProductMatrix")
    product = products[which]
    if number(side, "GetMVProductMatrix's side") == 0:
        product = (lambda f: lambda x, y: f(y, x))(product)
    columns = []
    for k in keep:
        blade = algebra.blade(algebra.blade_names[k]) if k else algebra.scalar(1.0)
        columns.append(np.concatenate([_coefficients(product(item, blade))[keep] for item in items]))
    return Matrix(np.stack(columns, axis=1))


# ---------------------------------------------------------------------------------------------- operators
#: the point-wise operators of matrices, entry by entry (``M .* M`` squares each entry)
ENTRYWISE = {".*": np.multiply, "./": np.divide, ".+": np.add, ".-": np.subtract}


def binary(op: str, a: Any, b: Any) -> Any:
    """``a op b`` where a or b is a matrix: + of a string and a matrix joins the string and the matrix's text;
    + - of matrices of one shape or with a number (element-wise), * the
    matrix product (with a number: scaling), .* ./ .+ .- entry by entry, / by a number, the comparisons == != of two
    matrices."""
    if op == "+" and (isinstance(a, str) or isinstance(b, str)):  # a string and a matrix's text, as CLUCalc joins
        return HeldStr((a if isinstance(a, str) else as_text(a)) + (b if isinstance(b, str) else as_text(b)))
    x = a.array if isinstance(a, Matrix) else None
    y = b.array if isinstance(b, Matrix) else None
    if x is None and not is_number(a) or y is None and not is_number(b):
        raise OperandError(f"cannot combine {describe(a)} and {describe(b)} with {op}")
    left = x if x is not None else float(a)
    right = y if y is not None else float(b)
    if op in ENTRYWISE:  # entry by entry, with a number or a matrix of one shape (CLUCalc's OpPointProd ...)
        if x is not None and y is not None and x.shape != y.shape:
            raise OperandError(f"{op} of a {x.shape[0]} x {x.shape[1]} and a {y.shape[0]} x {y.shape[1]} matrix")
        if op == "./" and np.any(np.asarray(right) == 0):
            raise OperandError("./ of a matrix: division by zero")
        return Matrix(ENTRYWISE[op](left, right))
    if op in ("+", "-"):
        if x is not None and y is not None and x.shape != y.shape:
            raise OperandError(f"{op} of a {x.shape[0]} x {x.shape[1]} and a {y.shape[0]} x {y.shape[1]} matrix")
        return Matrix(left + right if op == "+" else left - right)
    if op == "*":
        if x is not None and y is not None:
            if x.shape[1] != y.shape[0]:
                raise OperandError(
                    f"the product of a {x.shape[0]} x {x.shape[1]} and a {y.shape[0]} x {y.shape[1]} matrix"
                )
            return Matrix(x @ y)
        return Matrix(left * right)
    if op == "/" and y is None:
        if right == 0:
            raise OperandError("division by zero")
        return Matrix(left / right)
    if op in ("==", "!=") and x is not None and y is not None:
        same = x.shape == y.shape and bool(np.all(x == y))
        return float(same if op == "==" else not same)
    if op in ("&&", "||"):  # entry by entry with a number, or with a matrix of one shape (CLUCalc's OpAND,
        if x is not None and y is not None and x.shape != y.shape:  # OpPointAND): a matrix of 1 and 0
            raise OperandError(f"{op} of matrices of different shapes")
        both = np.logical_and if op == "&&" else np.logical_or
        return Matrix(both(left != 0, right != 0).astype(float))
    if op in _COMPARE:  # with a number: element-wise, a matrix of 1 and 0 (CLUCalc's)
        if x is not None and y is not None and x.shape != y.shape:
            raise OperandError(f"{op} of matrices of different shapes")
        return Matrix(_COMPARE[op](left, right).astype(float))
    raise OperandError(f"the operator {op} is not defined on {describe(a)} and {describe(b)}")


_COMPARE = {
    "<": np.less,
    ">": np.greater,
    "<=": np.less_equal,
    ">=": np.greater_equal,
    "==": np.equal,
    "!=": np.not_equal,
}


def unary(op: str, m: Any) -> Any:
    """``op M`` of a matrix: ``-`` negates, ``~`` transposes (CLUCalc's), ``!`` inverts, ``!!`` is the logical
    not of each entry (1 where it is 0, else 0: CLUCalc's OpNOT)."""
    m = _matrix(m, f"the operator {op}")
    if op == "-":
        return Matrix(-m.array)
    if op == "~":
        return Matrix(m.array.T.copy())
    if op == "!":
        return inverse(m)
    if op == "!!":
        return Matrix((m.array == 0).astype(float))
    raise OperandError(f"the operator {op} is not defined on a matrix")


def index(m: Any, row: Any, col: Any = None) -> Any:
    """M(i, j): the entry; M(i): row i as a list (indices from 1)."""
    m = _matrix(m, "a matrix index")
    i = integer(row, "the matrix's row", 1, m.shape[0])
    if col is None:
        return HeldList([float(v) for v in m.array[i - 1]])
    return float(m.array[i - 1, integer(col, "the matrix's column", 1, m.shape[1]) - 1])
