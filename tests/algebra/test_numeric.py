"""The numeric helpers shared by the interpreted and the compiled paths: real-number conversion, validity masks."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest

from cgalab.algebra import CGA
from cgalab.algebra.numeric import Symbolic, as_float, checks_apply, finite_entries, is_symbolic, unchecked
from cgalab.errors import CGAError, NotInvertibleError, ParameterError


@pytest.mark.parametrize("value, expected", [([1, 2], [1.0, 2.0]), (True, 1.0), (np.float32(0.5), 0.5),
                                             ([Fraction(1, 2), 3], [0.5, 3.0])])
def test_as_float_converts_real_numbers(value, expected):
    result = as_float(value, "x")
    assert result.dtype == np.float64
    np.testing.assert_array_equal(result, expected)


@pytest.mark.parametrize("value, words", [
    (2j, "complex"), ([1 + 5j, 0, 0], "complex"), (np.array([1, 2], dtype=np.complex64), "complex"),
    ("1.5", "real numbers"), (["1", 2, 3], "real numbers"), ([object()], "real numbers"),
    ([[1, 2], [3]], "real numbers"), (np.datetime64("2020-01-01"), "real numbers"), (10**400, "real numbers"),
    (np.array([1.0, 2j], dtype=object), "real numbers")])
def test_as_float_rejects_what_is_not_real_naming_the_operand(value, words):
    with pytest.raises(ParameterError, match=f"^radius .*{words}") as raised:
        as_float(value, "radius")
    assert isinstance(raised.value, CGAError) and isinstance(raised.value, ValueError)


def test_as_float_keeps_traced_values():
    class Node(Symbolic):  # stands for the compiler's expression nodes, which are Symbolic
        def select(self, if_true, if_false):
            return if_true

    node = Node()
    assert as_float(node) is node
    nodes = np.array([node, node], dtype=object)
    assert as_float(nodes) is nodes


def test_is_symbolic_is_the_one_test_of_traced_values():
    class Node(Symbolic):
        pass

    node = Node()
    assert is_symbolic(node) and is_symbolic(np.array([node, 1.0], dtype=object))
    assert is_symbolic(np.array([1.0], dtype=object))  # object coefficients (SymPy's, ...) are symbolic too
    for number in (1.0, 2, np.float64(3.0), True, np.array([1.0, 2.0]), np.array(1.0), [node], "text"):
        assert not is_symbolic(number)


def test_unchecked_turns_the_value_checks_off_until_the_block_ends():
    numbers = np.array([1.0, np.inf])
    assert checks_apply(numbers) and checks_apply(numbers, 2.0)
    assert not checks_apply(numbers, np.array([1.0], dtype=object))  # symbolic values are never checked
    with pytest.raises(NotInvertibleError):
        CGA.einf.normalized()
    with unchecked(), np.errstate(all="ignore"):
        assert not checks_apply(numbers)
        assert not np.all(np.isfinite(CGA.einf.normalized().values))  # the check on the norm is skipped
        with unchecked():
            pass
        assert not checks_apply(numbers)  # nested blocks restore the state they found
    assert checks_apply(numbers)
    with pytest.raises(NotInvertibleError):
        CGA.einf.normalized()


def test_finite_entries_makes_valid_mean_every_output_finite():
    outputs = {"q": np.array([[1.0, 0, 0, 0], [np.nan, 0, 0, 0], [0.5, 0.5, 0.5, 0.5]]),
               "angle": np.array([0.1, 0.2, np.inf])}
    result = finite_entries(outputs, np.array([True, True, True]), scalars=("angle",))
    assert result["valid"].tolist() == [True, False, False]
    assert np.isnan(result["q"][1:]).all() and np.isnan(result["angle"][1:]).all()
    np.testing.assert_array_equal(result["q"][0], [1.0, 0, 0, 0])
    invalid = finite_entries(outputs, np.array([False, True, True]), scalars=("angle",))  # the solver's own mask
    assert invalid["valid"].tolist() == [False, False, False] and np.isnan(invalid["q"][0]).all()
