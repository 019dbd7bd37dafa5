"""Matrices against NumPy, and the multivector built-ins (proj, rej, GradeList, FactorizeBlade, the product
matrices) against the engine's products."""

from __future__ import annotations

import numpy as np
import pytest

from cgalab import cga, clu
from cgalab.algebra import G3
from cgalab.clu import ScriptError
from cgalab.clu.builtins_matrices import Matrix, binary, index, matrix_to_mv

A = [[2.0, -1.0, 0.5], [0.3, 4.0, 1.0], [1.0, 0.0, 3.0]]


def values(source: str) -> dict:
    return dict(clu.run(source).values)


def rows(m) -> str:
    return "[" + ", ".join("[" + ", ".join(repr(v) for v in row) + "]" for row in m) + "]"


def test_construction_and_shape():
    got = values(f"?M = Matrix({rows(A)}); ?R = Matrix([1, 2, 3]); ?Z = Matrix(2, 3); ?I = IdMatrix(3);"
                 "?S = ReshapeMatrix(Matrix([1, 2, 3, 4, 5, 6]), 2, 3); ?Q = ResizeMatrix(IdMatrix(2), 3, 1);"
                 "?C = AddCols(IdMatrix(2), Matrix([[5], [6]])); ?G = GetRows(IdMatrix(3), 2, 2);")
    np.testing.assert_array_equal(got["M"].array, A)
    assert got["R"].shape == (3, 1) and got["Z"].shape == (2, 3) and np.all(got["Z"].array == 0)  # a column
    np.testing.assert_array_equal(got["I"].array, np.eye(3))
    np.testing.assert_array_equal(got["S"].array, [[1, 2, 3], [4, 5, 6]])
    np.testing.assert_array_equal(got["Q"].array, [[1], [0], [0]])
    np.testing.assert_array_equal(got["C"].array, [[1, 0, 5], [0, 1, 6]])
    np.testing.assert_array_equal(got["G"].array, np.eye(3)[1:])


def test_det_inv_svd_eigen_against_numpy():
    got = values(f"M = Matrix({rows(A)}); ?d = det(M); ?N = inv(M); ?W = SVD(M); ?E = Eigen(M);"
                 "?V = EigenValues(M); ?D = DiagToRow(W(2)); ?T = RowToDiag(D);")
    a = np.array(A)
    assert np.isclose(got["d"], np.linalg.det(a))
    np.testing.assert_allclose(got["N"].array @ a, np.eye(3), atol=1e-12)
    u, d, v = (m.array for m in got["W"])
    np.testing.assert_allclose(u @ d @ v.T, a, atol=1e-12)
    np.testing.assert_allclose(np.diag(d), np.sort(np.linalg.svd(a, compute_uv=False)))
    assert np.all(np.diff(np.diag(d)) >= 0)  # CLUCalc's SVDOrder(..., false): ascending
    re, im, vre, vim = (m.array for m in got["E"])
    vectors = vre + 1j * vim
    values_ = (re + 1j * im).ravel()
    np.testing.assert_allclose(a @ vectors, vectors * values_, atol=1e-10)
    np.testing.assert_allclose(np.sort_complex(values_), np.sort_complex(np.linalg.eigvals(a)), atol=1e-12)
    np.testing.assert_allclose(got["V"][0].array, re)
    np.testing.assert_allclose(got["D"].array.ravel(), np.diag(d))
    np.testing.assert_allclose(got["T"].array, d)


def test_matrix_operators_and_indices():
    a, b = Matrix(A), Matrix(np.eye(3) * 2)
    np.testing.assert_allclose(binary("*", a, b).array, np.array(A) @ (np.eye(3) * 2))
    np.testing.assert_allclose(binary("+", a, 0.5).array, np.array(A) + 0.5)
    np.testing.assert_allclose(binary("-", a, b).array, np.array(A) - 2 * np.eye(3))
    np.testing.assert_allclose(binary("/", a, 2.0).array, np.array(A) / 2)
    assert binary("==", a, Matrix(A)) == 1.0 and index(a, 2.0, 3.0) == 1.0 and index(a, 1.0) == A[0]
    with pytest.raises(Exception, match="product"):
        binary("*", a, Matrix([[1.0, 2.0]]))


def test_multivector_columns_and_product_matrices():
    # (built from E3 values alone: a number times an E3 value needs the operators to take E3's scalars)
    got = values("DefVarsE3(); A = RotorE3(1, 0, 0, 1) + e1; X = e1 + e3 + I; ?P = GetMVProductMatrix(A, MVOP_GEO);"
                 "?Q = GetMVProductMatrix(A, MVOP_OUTER); ?I = GetMVProductMatrix(A, MVOP_INNER); ?x = MV2Matrix(X);"
                 "?back = Matrix2MV(x);")
    got.update({k: matrix_to_mv(binary("*", got[m], got["x"])) for k, m in (("y", "P"), ("z", "Q"), ("w", "I"))})
    a = (np.cos(0.5) - np.sin(0.5) * (G3.e2 ^ G3.e3)) + G3.e1
    x = G3.e1 + G3.e3 + G3.I
    assert got["x"].shape == (8, 1) and (got["back"] - x).coefficient_norm() == 0
    assert (got["y"] - a * x).coefficient_norm() < 1e-12
    assert (got["z"] - (a ^ x)).coefficient_norm() < 1e-12
    assert (got["w"] - a.hestenes_inner(x)).coefficient_norm() < 1e-12


def test_proj_rej_grade_list_and_factorize():
    got = values("DefVarsE3(); x = VecE3(2, 3, 4); B = e1^(e1 + e2); ?p = proj(x, B); ?r = rej(x, B);"
                 "?g = GradeList(RotorE3(0, 0, 1, 1)); ?f = FactorizeBlade(VecE3(2, 2, 0)^e3); ?c = cp(e1, e2);"
                 "?a = acp(e1, e1 + e2); ?b = BladeIdxList(e1 + I);")
    assert (got["p"] - (2 * G3.e1 + 3 * G3.e2)).coefficient_norm() < 1e-12
    assert (got["r"] - 4 * G3.e3).coefficient_norm() < 1e-12
    assert got["g"] == [0, 2]
    *vectors, factor = got["f"]
    blade = vectors[0] ^ vectors[1]
    assert (factor * blade - 2 * ((G3.e1 + G3.e2) ^ G3.e3)).coefficient_norm() < 1e-12
    assert abs(float((vectors[0] * vectors[1]).scalar())) < 1e-12 and factor > 0
    assert got["c"] == G3.e1 ^ G3.e2 and got["a"] == 1.0 and got["b"] == [2, 8]


def test_n3_projection_against_the_engine():
    got = values("P = VecN3(1, 2, 3); S = SphereN3(0, 0, 0, 2); ?p = proj(P, S);")
    p, s = cga.point([1.0, 2.0, 3.0]), cga.sphere([0.0, 0.0, 0.0], 2.0)
    expected = p.hestenes_inner(s) * s.reverse() / float((s * s.reverse()).scalar())
    assert (got["p"] - expected).coefficient_norm() < 1e-12


@pytest.mark.parametrize("source, words", [
    ("det(Matrix([[1, 2]]));", "square"),
    ("inv(Matrix([[1, 2], [2, 4]]));", "singular"),
    ("ReshapeMatrix(IdMatrix(2), 3, 1);", "do not fill"),
    ("Matrix([[1, 2], [3]]);", "one length"),
    ("Matrix2MV(Matrix([1, 2, 3]));", "rows"),
    ("IdMatrix(5000);", "1 .. 4096"),
    ("FactorizeBlade(VecN3(1, 0, 0)^einf);", "Euclidean"),
])
def test_bad_matrix_arguments(source, words):
    with pytest.raises(ScriptError, match=words):
        clu.run(source)


def test_right_product_matrices():
    got = values("DefVarsE3(); A = e1 + e1^e2; X = e2 + I; ?P = GetMVProductMatrix(A, MVOP_GEO, 0); ?x = MV2Matrix(X);"
                 "?Q = GetMVProductMatrix(A, MVOP_GP, 1);")
    a, x = G3.e1 + (G3.e1 ^ G3.e2), G3.e2 + G3.I
    assert (matrix_to_mv(binary("*", got["P"], got["x"])) - x * a).coefficient_norm() < 1e-12
    assert (matrix_to_mv(binary("*", got["Q"], got["x"])) - a * x).coefficient_norm() < 1e-12


def test_matrix_unary_operators_and_element_wise_comparisons():
    from cgalab.clu.builtins_matrices import unary

    a = Matrix(A)
    np.testing.assert_array_equal(unary("~", a).array, np.array(A).T)
    np.testing.assert_array_equal(unary("-", a).array, -np.array(A))
    np.testing.assert_allclose(unary("!", a).array, np.linalg.inv(A))
    np.testing.assert_array_equal(binary(">", a, 0.6).array, (np.array(A) > 0.6).astype(float))
    np.testing.assert_array_equal(binary("<=", 1.0, a).array, (1.0 <= np.array(A)).astype(float))


@pytest.mark.parametrize("shape", [(3, 2), (2, 3), (4, 4)])
def test_svd_has_clucalcs_layout(shape):
    # CLU's Matrix::SVD: U rows x cols, D cols x cols, V cols x cols; singular values ascending (MatrixSVDExample1)
    rng = np.random.default_rng(sum(shape))
    a = rng.normal(size=shape).tolist()
    got = values(f"Q = SVD(Matrix({rows(a)})); ?U = Q(1); ?D = Q(2); ?V = Q(3);")
    u, d, v = got["U"].array, got["D"].array, got["V"].array
    rows_, cols = shape
    a = np.array(a)
    assert u.shape == (rows_, cols) and d.shape == (cols, cols) and v.shape == (cols, cols)
    np.testing.assert_allclose(u @ d @ v.T, a, atol=1e-12)
    np.testing.assert_allclose(v.T @ v, np.eye(cols), atol=1e-12)
    values_ = np.diag(d)
    assert np.all(np.diff(values_) >= 0)
    expected = np.sort(np.concatenate([np.linalg.svd(a, compute_uv=False), np.zeros(max(0, cols - rows_))]))
    np.testing.assert_allclose(values_, expected, atol=1e-12)


def test_the_svd_example_multiplies_back():
    got = values("?M = Matrix([[0.5, 0], [0, 2], [0, 0]]); ?A = Matrix([1, 2]); ?P = M * A; Q = SVD(M);"
                 "?Mp = Q(1) * Q(2) * ~Q(3);")
    np.testing.assert_array_equal(got["P"].array, [[0.5], [4], [0]])  # Matrix([1, 2]) is a column
    np.testing.assert_allclose(got["Mp"].array, [[0.5, 0], [0, 2], [0, 0]], atol=1e-15)


def test_strings_join_a_matrix_text_and_logic_is_entry_by_entry():
    printed = dict(clu.run('M = Matrix([[1, -1], [2, 0]]); N = Matrix([[1, -2], [3, 0]]); ?s = "M: " + M;'
                           '?t = M + " end"; ?a = M && 1; ?o = M || 0; ?n = !!M; ?p = M .&& N; ?q = (M > 0) .|| N;'
                           ).prints)
    assert printed["s"] == "M: [[1, -1], [2, 0]]" and printed["t"] == "[[1, -1], [2, 0]] end"
    assert printed["a"] == "[[1, 1], [1, 0]]" and printed["o"] == "[[1, 1], [1, 0]]"
    assert printed["n"] == "[[0, 0], [0, 1]]" and printed["p"] == "[[1, 1], [1, 0]]"
    assert printed["q"] == "[[1, 1], [1, 0]]"
    with pytest.raises(ScriptError, match="different shapes"):
        clu.run("Matrix([[1, 2]]) .&& Matrix([[1], [2]]);")
