"""The error types: one base class to catch everything cgalab raises, subclasses that are also the built-in
exception of the same meaning (``except ValueError`` works), and no bare ``raise CGAError`` in the sources."""

from __future__ import annotations

import importlib
import pathlib
import pkgutil
import re

import numpy as np
import pytest

import cgalab
from cgalab import cga, compiler, fit
from cgalab.algebra import CGA, Algebra
from cgalab.clu import ScriptError
from cgalab.clu.values import OperandError
from cgalab.errors import CGAError

SRC = pathlib.Path(cgalab.__file__).parent
#: errors that stand for any kind of failure: a script's error (its line and column), and the operator error
#: that the interpreter turns into one
ANY_KIND = {ScriptError, OperandError}


def _subclasses(cls: type) -> set[type]:
    found = set()
    for sub in cls.__subclasses__():
        found |= {sub} | _subclasses(sub)
    return found


def test_no_raise_of_the_base_class():
    found = [f"{path.relative_to(SRC)}:{number}: {line.strip()}"
             for path in sorted(SRC.rglob("*.py"))
             for number, line in enumerate(path.read_text().splitlines(), 1)
             if re.search(r"raise\s+CGAError\b", line)]
    assert not found, "raise the CGAError subclass of the error's meaning (cgalab.errors):\n" + "\n".join(found)


def test_every_error_type_is_also_the_builtin_exception_of_its_meaning():
    for module in pkgutil.walk_packages(cgalab.__path__, "cgalab."):
        if not module.name.endswith("__main__"):
            importlib.import_module(module.name)  # every module's own error classes
    errors = {cls for cls in _subclasses(CGAError) if cls.__module__.startswith("cgalab")}
    assert len(errors) >= 15
    for cls in errors - ANY_KIND:
        builtin = [base for base in cls.__mro__ if base.__module__ == "builtins"
                   and base not in (Exception, BaseException, object)]
        assert builtin, f"{cls.__module__}.{cls.__name__} derives from no built-in exception but Exception"


@pytest.mark.parametrize("call, builtin", [
    (lambda: cga.sphere([0, 0, 0], -1.0), ValueError),                 # a parameter out of its range
    (lambda: cga.sphere([0, 0, 0]), TypeError),                        # neither radius nor radius_squared
    (lambda: cga.point([np.nan, 0, 0]), ValueError),                   # non-finite coordinates
    (lambda: cga.point(CGA.e1), TypeError),                            # a multivector for coordinates
    (lambda: CGA.e1 + "e2", TypeError),
    (lambda: float(CGA.e1), TypeError),
    (lambda: bool(CGA.e1), TypeError),
    (lambda: CGA.e1 ** 0.5, TypeError),
    (lambda: Algebra(-1), ValueError),
    (lambda: CGA.e1.exp(), ValueError),                                # a grade exp is not defined for
    (lambda: CGA.einf.inverse(), ZeroDivisionError),
    (lambda: cga.down(cga.plane([0, 0, 1], 1.0)), ValueError),         # no finite location
    (lambda: fit.sphere(np.eye(3), method="nonsense"), ValueError),    # an unknown option
    (lambda: compiler.compile(lambda x: x, inputs={}), ValueError),
    (lambda: compiler.compile(lambda x: x, inputs={"x": "scalar"})(1.0, 2.0), TypeError),  # too many inputs
    (lambda: compiler.trace(lambda x: x if x > 0 else -x, {"x": "scalar"}), TypeError),   # a traced truth value
])
def test_errors_are_caught_by_their_builtin_meaning(call, builtin):
    with pytest.raises(builtin) as raised:
        call()
    assert isinstance(raised.value, CGAError)
