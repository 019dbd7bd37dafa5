"""GAALOP's own test CLUScripts, run with cgalab's GAALOP dialect and checked against the numbers its tests assert.

GAALOP (github.com/CallForSanity/Gaalop) tests its CLUScript compiler with JUnit: the scripts are Java strings
(``TBATestCase.getCLUScript``, ``GAPPTestable.getSource``, ``TestDifferentiater``'s ``diffCluScript("...")``),
the inputs are put in maps, and the outputs are asserted, in GAALOP's blade order (1, e1, e2, e3, einf, e0,
e1^e2, e1^e3, e1^einf, ..., by grade and then in the order of the base: its ``BladeArrayRoutines``). This
benchmark reads every such test from the mirror (nothing of it is copied into this repository), evaluates the
test's own Java with :mod:`gaalop_java` and answers its calls of GAALOP with cgalab:

- ``TestDummy.compile*(testCase)`` (suite "tba"): the script runs with ``clu.run(..., dialect="gaalop")`` and
  the test's inputs; its outputs are the components of the values it prints (``?x``, also in a macro), in
  GAALOP's blade order, restricted to a ``#pragma output x blade...`` where the script has one. GAALOP leaves out a
  component that is zero whatever the inputs (its table-based optimizer folds constants), so a component is
  present where it is not zero at the test's numbers or where a second, traced run (the compiler's symbolic
  numbers for the inputs) gives it an expression of the inputs. ``testOutputs`` then asserts on that map as in
  Java. ``compileWithCompilerFacade`` with ``outputToNormalBase`` gives the components on (1, e1, e2, e3, ep, em).
- ``executeProgram(testable, name)`` (suite "gapp"): every variable's 32 components (``getValue(x).getEntry(i)``).
- ``diffCluScript(script, "x_0")`` then ``Evaluater.evaluate`` (suite "differentiation"): GAALOP differentiates
  the script symbolically; here the derivative of each ``?`` output by ``x_0`` is a central difference with
  Richardson extrapolation at the test's inputs (``MultivectorComponent("x", 0)`` is the script's ``x_0``). A
  free variable the test leaves unset (GAALOP reads it as a symbol) gets the value 1; the asserted derivatives do
  not depend on it.

A test that asserts GAALOP refuses a script (``assertFalse(TestDummy.compile(...))``) is "negative": it checks a
limit of GAALOP's compiler (no control flow, one assignment per variable), not a number; it is listed apart and
not counted. A test method that calls none of these (product tables, bit sets, the differentiator fed a data-flow
graph built in Java) is no CLUScript test and is not counted either.

Usage::

    .venv/bin/python benchmarks/gaalop_corpus.py [MIRROR] [--list]

MIRROR is the mirror's git directory (default ``/work/.mirror/CallForSanity+Gaalop/repo``) or a checkout; where
it is absent the benchmark says so and exits 0. It prints the share of the counted tests whose scripts run and the
share whose asserted numbers agree, and (with ``--list``, or always for failures) every test with its outcome.
"""

from __future__ import annotations

import argparse
import itertools
import re
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import gaalop_java as java  # noqa: E402

from cgalab import cga, clu  # noqa: E402
from cgalab.algebra import MultiVector  # noqa: E402
from cgalab.algebra.numeric import Symbolic  # noqa: E402
from cgalab.clu import ScriptError  # noqa: E402

MIRROR = Path("/work/.mirror/CallForSanity+Gaalop/repo")
ENTRY_POINTS = {"compile", "compileGCSE", "compileToGCSEGraphTestable", "compileWithCompilerFacade",
                "executeProgram", "diffCluScript"}
SUITES = {"compile": "tba", "compileGCSE": "tba", "compileToGCSEGraphTestable": "tba",
          "compileWithCompilerFacade": "tba", "executeProgram": "gapp", "diffCluScript": "differentiation"}


# ------------------------------------------------------------------------------------------------ the mirror
class Mirror:
    """The Java test sources of a GAALOP mirror: a git directory (read with ``git show``) or a checkout."""

    def __init__(self, root: Path):
        self.root = root
        self.git = (root / "HEAD").is_file() and (root / "objects").is_dir()

    def exists(self) -> bool:
        return self.root.is_dir()

    def test_files(self) -> list[str]:
        if self.git:
            listing = subprocess.run(["git", f"--git-dir={self.root}", "ls-tree", "-r", "HEAD", "--name-only"],
                                     capture_output=True, text=True, check=True).stdout.split("\n")
        else:
            listing = [str(p.relative_to(self.root)) for p in self.root.rglob("*.java")]
        return sorted(p for p in listing if "/src/test/java/" in p and p.endswith(".java"))

    def read(self, path: str) -> str:
        if self.git:
            return subprocess.run(["git", f"--git-dir={self.root}", "show", f"HEAD:{path}"], capture_output=True,
                                  text=True, check=True).stdout
        return (self.root / path).read_text(encoding="utf-8", errors="replace")


# ------------------------------------------------------------------------------------------------ GAALOP's basis
def _basis(names: tuple[str, ...]) -> tuple[list[str], np.ndarray]:
    """GAALOP's blades of a base (by grade, then in the base's order) and the matrix whose column i is blade i
    in cgalab's dense coordinates."""
    vectors = {"e1": cga.e1, "e2": cga.e2, "e3": cga.e3, "einf": cga.einf, "e0": cga.e0,
               "ep": 0.5 * cga.einf - cga.e0, "em": 0.5 * cga.einf + cga.e0}  # GAALOP's cga/definition.csv
    labels, columns = ["1"], [np.eye(32)[0]]
    for grade in range(1, 6):
        for combination in itertools.combinations(names, grade):
            blade = vectors[combination[0]]
            for name in combination[1:]:
                blade = blade ^ vectors[name]
            labels.append("^".join(combination))
            columns.append(np.asarray(blade.to_dense(), dtype=float))
    return labels, np.array(columns).T


DEFAULT_BASE = _basis(("e1", "e2", "e3", "einf", "e0"))
NORMAL_BASE = _basis(("e1", "e2", "e3", "ep", "em"))


def is_traced(value: Any) -> bool:
    """Whether a coefficient is one of the compiler's traced numbers."""
    return isinstance(value, Symbolic)


def dense(value: Any) -> np.ndarray:
    """A script value's 32 coefficients in cgalab's dense order (object entries where traced)."""
    if isinstance(value, MultiVector):
        return np.asarray(value.to_dense())
    if isinstance(value, (int, float)) or is_traced(value):
        out = np.zeros(32, dtype=object if is_traced(value) else float)
        out[0] = value
        return out
    raise TypeError(f"a {type(value).__name__}, not a multivector")


def components(value: Any, base: tuple[list[str], np.ndarray]) -> np.ndarray:
    return np.linalg.solve(base[1], np.asarray(dense(value), dtype=float))


def structural(value: Any, base: tuple[list[str], np.ndarray]) -> np.ndarray:
    """Which of GAALOP's components of a traced value are expressions of the inputs (not constant zeros)."""
    entries = dense(value)
    present = np.array([is_traced(e) or float(e) != 0.0 for e in entries], dtype=float)
    return np.abs(np.linalg.inv(base[1])) @ present > 1e-12


# ------------------------------------------------------------------------------------------------ scripts
_PRAGMA_OUTPUT = re.compile(r"^[ \t]*(?://)?#pragma[ \t]+output[ \t]+(\S+)((?:[ \t]+\S+)+)", re.MULTILINE)


def pragma_outputs(source: str, base: tuple[list[str], np.ndarray]) -> dict[str, set[int]]:
    """``#pragma output x e1 e2`` -> {"x": {1, 2}} (``1.0`` and ``1`` name the scalar)."""
    found: dict[str, set[int]] = {}
    for match in _PRAGMA_OUTPUT.finditer(source):
        for blade in match.group(2).split():
            label = "1" if blade in ("1", "1.0") else blade
            if label in base[0]:
                found.setdefault(match.group(1), set()).add(base[0].index(label))
    return found


def top_level_outputs(source: str) -> list[str]:
    """The names of the script's ``?x = ...`` and ``?x;`` statements outside macro bodies, in order."""
    text = re.sub(r"//[^\n]*|/\*.*?\*/", "", source, flags=re.DOTALL)
    names, depth, start = [], 0, True
    for match in re.finditer(r"\{|\}|;|\n|\?\s*([A-Za-z_]\w*)|\S", text):
        token = match.group()
        if token == "{":
            depth += 1
        elif token == "}":
            depth -= 1
        if match.group(1) and depth == 0 and start and match.group(1) not in names:
            names.append(match.group(1))
        start = token in ("{", "}", ";", "\n")
    return names


def run_script(source: str, inputs: dict[str, float]) -> Any:
    return clu.run(source, inputs=inputs, dialect="gaalop")


def traced_run(source: str, names: list[str]) -> Any:
    """The script once more with the compiler's symbolic numbers for ``names`` (None where that fails)."""
    from cgalab.clu.interpreter import Interpreter
    from cgalab.clu.parser import parse
    from cgalab.compiler.graph import Builder, Traced

    builder = Builder()
    values = {name: Traced(builder, builder.input(name, ())) for name in names}
    try:
        return Interpreter(values, 0.0, tracing=True, dialect="gaalop").run(parse(source, dialect="gaalop"))
    except Exception:  # noqa: BLE001 - a script the tracer cannot follow: presence from the numbers alone
        return None


# ------------------------------------------------------------------------------------------------ the natives
@dataclass
class Record:
    """What one test method did: the scripts it ran and the first error of cgalab's."""
    scripts: int = 0
    ran: int = 0
    errors: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)


class Executer:
    """GAALOP's GAPP ``Executer``: the values of a script's variables, ``getValue(name).getEntry(i)``."""

    def __init__(self, variables: dict[str, Any]):
        self.variables = variables

    def java_getValue(self, name: str) -> Any:
        value = self.variables.get(name)
        if value is None:
            return None
        try:
            return Entries(components(value, DEFAULT_BASE))
        except TypeError:
            return None


class Entries:
    def __init__(self, values: np.ndarray):
        self.values = values

    def java_getEntry(self, index: int) -> float:
        return float(self.values[index])


@dataclass
class Derivative:
    """``diffCluScript(script, variable)``: what ``Evaluater.evaluate`` differentiates."""
    script: str
    variable: str


class Harness:
    """The Python answers to the GAALOP calls of the tests (:class:`gaalop_java.Evaluator`'s ``natives``)."""

    def __init__(self) -> None:
        self.record = Record()
        self.evaluator: java.Evaluator | None = None

    def natives(self) -> dict[str, Any]:
        return {"compile": self.compile, "compileGCSE": lambda _, tc, *__: self.compile(None, tc),
                "compileToGCSEGraphTestable": self.compile_graph,
                "compileWithCompilerFacade": self.compile_facade, "executeProgram": self.execute_program,
                "diffCluScript": lambda _, script, variable: Derivative(script, variable),
                "evaluate": self.evaluate}

    def _run(self, source: str, inputs: dict[str, float]) -> Any:
        self.record.scripts += 1
        try:
            result = run_script(source, inputs)
        except ScriptError as error:
            self.record.errors.append(str(error).split("\n")[0])
            return None
        self.record.ran += 1
        return result

    # TBA
    def compile(self, _: Any, test_case: Any, plugin: Any = None, base: Any = DEFAULT_BASE) -> bool:
        ev = self.evaluator
        source = ev.call(test_case, "getCLUScript", [])
        inputs = {k.name: float(v) for k, v in ev.call(test_case, "getInputValues", []).items()}
        algebra = ev.call(test_case, "getAlgebraName", [])
        if algebra != "cga":
            self.record.scripts += 1
            self.record.errors.append(f"algebra {algebra!r}: cgalab's CLUScript has N3 (cga), E3 and P3, not "
                                      f"GAALOP's {algebra}")
            return False
        result = self._run(source, inputs)
        if result is None:
            return False
        if plugin is not None:  # compile(testCase, codeGeneratorPlugin): that it compiles
            return True
        ev.call(test_case, "testOutputs", [self.outputs(source, inputs, result, base)])
        return True

    def compile_graph(self, _: Any, test_case: Any, *__: Any) -> bool:
        self.record.notes.append("its check of GAALOP's graph (no self-assignment after GCSE) is GAALOP's own")
        return self.compile(None, test_case)

    def compile_facade(self, _: Any, test_case: Any, facade: Any) -> bool:
        normal = any(getattr(o, "attributes", {}).get("outputToNormalBase")
                     for arg in getattr(facade, "args", []) if isinstance(arg, java.Opaque) for o in arg.lineage())
        return self.compile(None, test_case, base=NORMAL_BASE if normal else DEFAULT_BASE)

    def outputs(self, source: str, inputs: dict[str, float], result: Any, base: Any) -> java.JavaMap:
        """GAALOP's output map: the present components of the values the run prints (``?x``, in a macro too:
        GAALOP inlines the macro and its output), each under its printed name."""
        printed = {name: value for name, value in result.values}
        pragmas = pragma_outputs(source, base)
        traced = traced_run(source, list(inputs)) if inputs else None
        traced_values = {name: value for name, value in traced.values} if traced is not None else {}
        found = java.JavaMap()
        for name, value in printed.items():
            try:
                numbers = components(value, base)
            except TypeError:
                continue
            scale = max(1.0, float(np.max(np.abs(numbers))))
            present = np.abs(numbers) > 1e-10 * scale
            if name in traced_values:
                try:
                    present |= structural(traced_values[name], base)
                except TypeError:
                    pass
            for index in range(32):
                if present[index] and (name not in pragmas or index in pragmas[name]):
                    found[java.Key(name, index)] = float(numbers[index])
        return found

    # GAPP
    def execute_program(self, _: Any, testable: Any, name: str) -> Executer:
        ev = self.evaluator
        source = ev.call(testable, "getSource", [])
        inputs = {k: float(v) for k, v in ev.call(testable, "getInputs", []).items()}
        result = self._run(source, inputs)
        if result is None:
            raise java.JavaException("CodeParserException", self.record.errors[-1])
        return Executer(result.variables)

    # the differentiator
    def evaluate(self, evaluater: Any, plan: Derivative) -> None:
        values = evaluater.args[0]
        inputs = {f"{k.name}_{k.index}": float(v) for k, v in values.items()}
        variable = plan.variable
        base = self._run_free(plan.script, inputs)
        if base is None:
            return
        names = top_level_outputs(plan.script)
        if variable not in inputs:  # not an input of the test: the outputs do not depend on it
            for name in names:
                values[java.Key(*self._component(name))] = 0.0
            return
        x = inputs[variable]
        for name in names:
            values[java.Key(*self._component(name))] = self._derivative(plan.script, inputs, variable, x, name)

    def _run_free(self, source: str, inputs: dict[str, float]) -> Any:
        """The script, with 1 for each free variable the test leaves unset (GAALOP reads it as a symbol)."""
        for _ in range(20):
            self.record.scripts += 1
            try:
                result = run_script(source, inputs)
                self.record.ran += 1
                return result
            except ScriptError as error:
                unknown = re.search(r"unknown identifier '(\w+)'", str(error))
                if unknown is None:
                    self.record.errors.append(str(error).split("\n")[0])
                    return None
                self.record.scripts -= 1
                inputs[unknown.group(1)] = 1.0
                self.record.notes.append(f"{unknown.group(1)} (unset by the test) = 1")
        return None

    @staticmethod
    def _component(name: str) -> tuple[str, int]:
        stem, _, index = name.rpartition("_")
        return (stem, int(index)) if index.isdigit() else (name, 0)

    def _derivative(self, source: str, inputs: dict[str, float], variable: str, x: float, name: str) -> float:
        def f(at: float) -> float:
            return float(np.asarray(dense(run_script(source, {**inputs, variable: at}).variables[name]),
                                    dtype=float)[0])

        h = 1e-3 * max(1.0, abs(x))
        estimates = []
        for step in (h, h / 2):
            estimates.append((f(x + step) - f(x - step)) / (2 * step))
        return (4 * estimates[1] - estimates[0]) / 3  # Richardson: the h^2 error term cancels


# ------------------------------------------------------------------------------------------------ the corpus
@dataclass
class Outcome:
    suite: str
    test: str
    status: str  # "agrees", "differs", "fails", "negative", "harness"
    reason: str = ""


def run_corpus(mirror: Mirror) -> tuple[list[Outcome], int]:
    classes = []
    for path in mirror.test_files():
        try:
            classes.extend(java.parse_classes(mirror.read(path), path))
        except java.JavaError as error:
            print(f"  (not read: {error})")
    outcomes, skipped = [], 0
    for cls in classes:
        for method in cls.methods:
            if "Test" not in method.annotations or method.body is None:
                continue
            if not java.calls_any(method.body, ENTRY_POINTS):
                skipped += 1
                continue
            outcomes.append(run_test(classes, cls, method))
    return outcomes, skipped


def _suite(body: Any) -> str:
    for entry, suite in SUITES.items():
        if java.calls_any(body, {entry}):
            return suite
    return "?"


def run_test(classes: list[java.JavaClass], cls: java.JavaClass, method: java.Method) -> Outcome:
    harness = Harness()
    evaluator = java.Evaluator(classes, harness.natives())
    harness.evaluator = evaluator
    name, suite = f"{cls.name}.{method.name}", _suite(method.body)
    negative = java.calls_any(method.body, {"assertFalse"}) and suite == "tba"
    try:
        instance = evaluator.new(cls.name, [], None)
        evaluator.call(instance, method.name, [])
    except java.TestFailure as failure:
        record = harness.record
        if negative:
            return Outcome(suite, name, "negative", "GAALOP refuses it; cgalab "
                           + (f"refuses it too ({record.errors[0]})" if record.errors else "runs it"))
        if record.errors:
            return Outcome(suite, name, "fails", record.errors[0])
        return Outcome(suite, name, "differs", str(failure))
    except java.JavaException as error:
        return Outcome(suite, name, "fails", harness.record.errors[0] if harness.record.errors else str(error))
    except (java.JavaError, RecursionError, KeyError, AttributeError, TypeError) as error:
        return Outcome(suite, name, "harness", f"{type(error).__name__}: {error}")
    if negative:
        return Outcome(suite, name, "negative", "GAALOP refuses it; cgalab "
                       + (f"refuses it too ({harness.record.errors[0]})" if harness.record.errors else "runs it"))
    notes = "; ".join(dict.fromkeys(harness.record.notes))
    return Outcome(suite, name, "agrees", notes)


def report(outcomes: list[Outcome], skipped: int, listing: bool, seconds: float) -> None:
    counted = [o for o in outcomes if o.status != "negative"]
    runs = [o for o in counted if o.status in ("agrees", "differs")]
    agree = [o for o in counted if o.status == "agrees"]
    for suite in ("tba", "gapp", "differentiation"):
        mine = [o for o in counted if o.suite == suite]
        if mine:
            print(f"  {suite:16s} {len(mine):3d} tests: {sum(o.status in ('agrees', 'differs') for o in mine):3d} run,"
                  f" {sum(o.status == 'agrees' for o in mine):3d} agree")
    share = (lambda part: 100.0 * len(part) / len(counted)) if counted else (lambda part: 0.0)
    print(f"GAALOP's test CLUScripts: {len(counted)} tests counted; {len(runs)} run ({share(runs):.1f} %), "
          f"{len(agree)} agree with the asserted numbers ({share(agree):.1f} %) [{seconds:.1f} s]")
    negatives = [o for o in outcomes if o.status == "negative"]
    print(f"  not counted: {len(negatives)} negative tests (they assert that GAALOP refuses a script), "
          f"{skipped} test methods without a CLUScript")
    for outcome in outcomes:
        if outcome.status != "agrees" or listing:
            reason = f": {outcome.reason}" if outcome.reason else ""
            print(f"  [{outcome.status}] {outcome.suite}/{outcome.test}{reason}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("mirror", nargs="?", default=str(MIRROR), help="GAALOP's git directory or a checkout")
    parser.add_argument("--list", action="store_true", help="list every test, not only those that fail")
    args = parser.parse_args(argv)
    mirror = Mirror(Path(args.mirror))
    if not mirror.exists():
        print(f"GAALOP's mirror is not at {args.mirror}: skipped (its tests are third-party and not in this "
              f"repository)")
        return 0
    start = time.perf_counter()
    outcomes, skipped = run_corpus(mirror)
    report(outcomes, skipped, args.list, time.perf_counter() - start)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
