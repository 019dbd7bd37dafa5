"""The list, string and number built-ins against Python's own (CLUCalc's semantics: indices from 1, RemList and
InsList change the list, sort returns where each entry came from, argmax gives index lists)."""

from __future__ import annotations

import math
import random

import pytest

from cgalab import cga, clu
from cgalab.clu import ScriptError


def values(source: str) -> dict:
    return dict(clu.run(source).values)


def test_size_len_list_and_type():
    got = values('?a = Size([1, 2, 3]); ?b = Size("abcd"); ?c = Size(e1); ?d = Size(Matrix([[1, 2, 3], [4, 5, 6]]));'
                 '?f = Len([1, [2, 3]]); ?g = Len(5); ?h = List(3); ?i = List(2, "x"); ?j = List(e1 + 2*e2);'
                 '?k = Type(1); ?l = Type(1.5); ?m = Type(e1); ?n = Type("s"); ?o = Type([1]);')
    assert (got["a"], got["b"], got["c"], got["d"]) == (3, 4, 32, [2, 3])
    assert (got["f"], got["g"], got["h"], got["i"]) == (2, 1, [0, 0, 0], ["x", "x"])
    assert got["j"] == [0, 1, 2] + [0] * 29
    assert [got[k] for k in "klmno"] == ["counter", "scalar", "multivector", "string", "list"]


def test_sub_rem_ins_list():
    got = values("L = [10, 20, 30, 40]; ?a = SubList(L, [4, 1]); ?b = SubList(L, 2, 2);"
                 "N = [[1, 2], [3, 4]]; ?c = SubList(N, [[2, 1], 1]);"
                 "R = [1, 2, 3, 4, 5]; RemList(R, 2); ?r1 = R; RemList(R, [1, 4]); ?r2 = R;"
                 "I = [1, 2]; InsList(I, 2, 2); ?i1 = I; InsList(I, 5, [7, 8]); ?i2 = I;")
    assert got["a"] == [40, 10] and got["b"] == [20, 30] and got["c"] == [3, [1, 2]]
    assert got["r1"] == [1, 3, 4, 5] and got["r2"] == [3, 4]
    assert got["i1"] == [1, 0, 0, 2] and got["i2"] == [1, 0, 0, 2, 7, 8]


def test_sort_sorts_in_place_and_returns_the_origins():
    rng = random.Random(3)
    numbers = [rng.uniform(-5, 5) for _ in range(12)]
    text = ", ".join(repr(x) for x in numbers)
    got = values(f"L = [{text}]; ?order = sort(L); ?L; M = [{text}]; sort(M, 0); ?M;")
    assert got["L"] == sorted(numbers)
    assert [numbers[int(i[0]) - 1] for i in got["order"]] == sorted(numbers)
    assert got["M"] == sorted(numbers, reverse=True)


def test_sum_prod_min_max_and_args():
    got = values("?a = sum([1, 2, 3.5]); ?b = prod([2, 3, 4]); ?c = sum([[1, 2], [3, 4]]); ?d = min([3, -1, 2]);"
                 "?f = max([3, -1, 2]); ?g = argmax([3, -1, 7, 2]); ?h = argmin([[4, 1], [0, 9]]);"
                 "?i = argtrue([0, 1, 0, 2]); ?j = sum([e1, e2]); ?k = prod([e1, e2]); ?l = sub([10, 1, 2]);")
    assert (got["a"], got["b"], got["c"], got["d"], got["f"]) == (6.5, 24, [3, 7], -1, 3)
    assert got["g"] == [[3]] and got["h"] == [[1, 2], [2, 1]] and got["i"] == [[2], [4]]
    assert got["j"] == cga.e1 + cga.e2 and got["k"] == cga.e1 * cga.e2 and got["l"] == 7


def test_strings():
    got = values('?a = Str(1.5); ?b = String([1, 2, 3], ", "); ?c = String("x") + "y"; ?d = Str(e1);')
    assert (got["a"], got["b"], got["c"], got["d"]) == ("1.5", "1, 2, 3", "xy", "e1")


@pytest.mark.parametrize("x", [-2.5, -0.4, 0.0, 0.5, 1.5, 2.7])
def test_number_functions(x):
    got = values(f"?f = floor({x}); ?c = ceil({x}); ?r = round({x}, 0); ?s = sign({x}); ?p = pow(2, {x});"
                 f"?l = floor([{x}, 1.5]); ?m = round({x} + 0.123456, 3);")
    assert got["f"] == math.floor(x) and got["c"] == math.ceil(x)
    assert got["r"] == math.copysign(math.floor(abs(x) + 0.500001), x) + 0.0
    assert got["s"] == (1 if x >= 0 else -1) and math.isclose(got["p"], 2**x)
    assert got["l"] == [math.floor(x), 1] and math.isclose(got["m"], round(x + 0.123456, 3), abs_tol=1e-12)


def test_fact_and_multivector_power():
    got = values("?a = fact(5); ?b = fact(0); ?c = pow(e1 + e2, 2); ?d = log(1);")
    assert (got["a"], got["b"], got["c"], got["d"]) == (120, 1, 2, 0)
    with pytest.raises(ScriptError, match="0 .. 170"):
        clu.run("fact(171);")


def test_random_numbers_are_reproducible_per_seed():
    first = values("SetRanSeed(7); ?a = [Ran(), Ran(), Ran()];")["a"]
    again = values("SetRanSeed(7); ?a = [Ran(), Ran(), Ran()];")["a"]
    other = values("SetRanSeed(8); ?a = [Ran(), Ran(), Ran()];")["a"]
    fresh = values("?a = Ran();")["a"]
    assert first == again != other and all(0 <= x < 1 for x in first)
    assert fresh == values("?a = Ran();")["a"]  # every run starts from the same seed
    rng = random.Random(7)
    assert first == [rng.random() for _ in range(3)]


@pytest.mark.parametrize("source, words", [
    ("SubList([1, 2], [3]);", "1 .. 2"),
    ("RemList([1, 2], 0);", "1 .. 2"),
    ('sort([1, 2], "up");', "order is 1, 0 or a macro"),
    ("f = { _P(3) }; sort([1, 2], f);", "called with 2 argument"),
    ("f = { \"x\" }; sort([1, 2], f);", "comparison macro must give a number"),
    ("PermIdxList(51, 1);", "number of elements"),
    ("CombIdxList(4, 5);", "number to choose"),
    ("min([]);", "empty"),
    ("List(-1);", "List's length"),
    ("SetRanSeed(-1);", "seed"),
])
def test_bad_arguments(source, words):
    with pytest.raises(ScriptError, match=words):
        clu.run(source)


def test_more_argument_forms():
    got = values("L = [3, 1, 2]; ?o = sort(L, 1, 0); ?L; ?a = abs([-1, e1]); ?p = pow([2, 3], 2);"
                 "?v = VecE3([[1, 2], [0]]); ?s = SphereN3(VecE3(1, 0, 0), 2);")
    assert got["o"] == [[2], [3], [1]] and got["L"] == [3, 1, 2]  # execute 0: L stays
    assert got["a"] == [1, 1] and got["p"] == [4, 9]
    assert [v.algebra.name for v in got["v"]] == ["G3", "G3"]
    assert (got["s"] - cga.sphere([1.0, 0.0, 0.0], 2.0)).coefficient_norm() < 1e-12


def test_sort_by_a_macro_calls_it_with_two_entries():
    # SortExample1.clu: sort(L, less) with less = { abs(_P(1)) < abs(_P(2)) }: by length; equal ones keep order
    got = values("""
        L = [VecE3(1, 2, 0), VecE3(4, 1, 0), VecE3(1, 0, 0), VecE3(0, 1, 0)];
        less = { abs(_P(1)) < abs(_P(2)) }; ?order = sort(L, less); ?L;
        M = [3, 1, 2]; ?o2 = sort(M, { _P(1) > _P(2) }, 0); ?M;
    """)
    assert got["order"] == [[3], [4], [1], [2]]
    assert [abs(v) for v in got["L"]] == [1, 1, math.sqrt(5), math.sqrt(17)]
    assert got["o2"] == [[1], [3], [2]] and got["M"] == [3, 1, 2]  # descending by the macro, L left as it was


def test_sort_by_a_macro_keeps_to_the_step_budget():
    source = "L = List(200, 1); k = 0; slow = { loop { k = k + 1; if (k > 10^^9) break; } 0 }; sort(L, slow);"
    with pytest.raises(ScriptError, match="steps"):
        clu.run(source, max_steps=20_000)


def test_sort_orders_numbers_then_strings_then_the_rest_as_clucalc():
    got = values('L = ["b", 2, [1], "a", 1, ["z"], ["c"]]; ?o = sort(L); ?L;')
    assert got["L"] == [1, 2, "a", "b", ["c"], ["z"], [1]]
    assert got["o"] == [[5], [2], [4], [1], [7], [6], [3]]


def test_permutation_and_combination_index_lists():
    import itertools

    got = values("?P = PermIdxList(4, 3); ?C = CombIdxList(4, 2); ?one = PermIdxList(3, 3);")
    flat = [tuple(int(i[0]) for i in entry) for entry in got["P"]]
    assert len(flat) == 4 * 3 * 2 and len(set(flat)) == 24  # every ordered choice of 3 of 4, once
    assert flat[:6] == [(1, 2, 3), (1, 3, 2), (2, 1, 3), (2, 3, 1), (3, 1, 2), (3, 2, 1)]  # CLUCalc's order
    assert set(flat) == set(itertools.permutations(range(1, 5), 3))
    assert [tuple(int(i[0]) for i in entry) for entry in got["C"]] == list(itertools.combinations(range(1, 5), 2))
    assert len(got["one"]) == 6


def test_permutation_lists_keep_to_the_size_budget():
    with pytest.raises(ScriptError, match="memory|bytes|more than"):
        clu.run("P = PermIdxList(50, 6);")  # 1.1 * 10^10 index lists
