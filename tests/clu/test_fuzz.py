"""Random scripts never crash the interpreter or hang it: only a result or a ScriptError comes out.

The scripts come from :mod:`fuzzing` (tests/fuzzing.py): the grammar with hostile leaves, random token streams
and random edits of the examples. ``benchmarks/fuzz.py`` runs the same generator for many more scripts.
"""

from __future__ import annotations

import random

import fuzzing
from hypothesis import HealthCheck, given, settings, strategies as st

from cgalab import clu
from cgalab.clu import ScriptError
from cgalab.clu.lexer import OPERATORS

WORDS = ["e1", "e2", "e3", "einf", "e0", "I", "x", "y", "VecN3", "SphereN3", "DissectSecond", "abs", "exp",
         "sqrt", "Red", "M", "_P", "if", "else", "loop", "break", "Time", "0", "1", "2.5", "1e300", "1e999",
         '"text"', "{", "}", "(", ")", "[", "]"]
TOKEN = st.sampled_from(list(OPERATORS) + WORDS)


def survives(source: str) -> None:
    """The script runs, or raises a ScriptError that has a message; any other exception fails with the script."""
    try:
        clu.run(source, max_steps=20_000, time_limit=0.5, max_bytes=32 << 20, inputs={"pwx": 1.0})
    except ScriptError as error:
        assert error.line >= 0 and str(error)
    except Exception as error:  # noqa: BLE001 - the point of the test
        raise AssertionError(f"{type(error).__name__} escaped from the script {source[:2000]!r}") from error


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(TOKEN, max_size=40))
def test_random_token_streams(tokens):
    survives(" ".join(tokens))


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 2**32 - 1))
def test_random_scripts_from_the_grammar(seed):
    survives(fuzzing.script(random.Random(seed)))


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from(fuzzing.EXAMPLES), st.integers(0, 2**32 - 1))
def test_random_edits_of_the_examples(example, seed):
    survives(fuzzing.mangled(random.Random(seed), example.read_text()))
