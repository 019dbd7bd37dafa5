"""A reader and evaluator of the small part of Java that GAALOP's JUnit tests are written in, for
``benchmarks/gaalop_corpus.py``.

GAALOP's tests keep their CLUScripts in Java: a method returns the script as a concatenation of string
literals (with the test's numbers spliced in: ``"x1 = " + p1.x + ";"``), another puts the inputs in a map, a
third asserts the outputs (``assertEquals(5, outputs.get(new MultivectorComponent("a", 0)), 0.01)``, distances
of ``java.awt.Point``s, loops over blade entries). Rather than copy those scripts and numbers, the corpus reads
them from the mirror: this module parses classes, fields, constructors, methods and the statements they use
(declarations, assignments, ``if``, ``for``, ``try``/``catch``, ``return``) and evaluates them, with Java's own
number formatting where a number becomes text (``0.6f`` as a double is ``0.6000000238418579``).

What the tests call from GAALOP itself (the compiler facade, ``TestDummy.compile``, the GAPP executer) is not
Java to evaluate: the caller passes ``natives``, a table of Python functions by method name, and
``new`` of a class that no test file defines gives an :class:`Opaque` object that records its arguments and
attributes. The JDK's few classes the tests use (``Math``, ``HashMap``, ``java.awt.Point``, ``Point2D``) and
JUnit's assertions are emulated here.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import Any

import numpy as np

_TOKEN = re.compile(r"""
    (?P<ws>\s+) | (?P<comment>//[^\n]*|/\*.*?\*/)
  | (?P<str>"(?:\\.|[^"\\])*") | (?P<char>'(?:\\.|[^'\\])')
  | (?P<num>(?:\d+\.\d*|\.\d+)(?:[eE][-+]?\d+)?[fFdD]?|\d+[eE][-+]?\d+[fFdD]?|\d+[fFdDlL]?)
  | (?P<name>[A-Za-z_$][\w$]*)
  | (?P<op>\+\+|--|&&|\|\||[=!<>]=|[-+*/%]=|->|::|\.\.\.|[{}()\[\];,.=<>!?:+\-*/%&|^~@])
""", re.VERBOSE | re.DOTALL)
_ESCAPES = {"n": "\n", "t": "\t", "r": "\r", '"': '"', "'": "'", "\\": "\\", "0": "\0", "b": "\b", "f": "\f"}
_MODIFIERS = {"public", "private", "protected", "static", "final", "abstract", "synchronized", "transient",
              "volatile", "native", "default"}
_PRIMITIVES = {"double", "float", "int", "long", "short", "byte", "boolean", "char", "void"}


class JavaError(Exception):
    """A construct this reader does not handle, or a Java failure outside a test's assertions."""


class JavaException(Exception):
    """A Java exception thrown by evaluated code or a native, with its Java class name (``catch`` matches it)."""

    def __init__(self, java_type: str, message: str):
        super().__init__(message)
        self.java_type = java_type


class TestFailure(AssertionError):
    """A JUnit assertion that failed (or a NullPointerException inside the test's checks)."""


@dataclass
class Token:
    kind: str
    text: str
    line: int


def tokenize(source: str) -> list[Token]:
    tokens, position, line = [], 0, 1
    while position < len(source):
        match = _TOKEN.match(source, position)
        if match is None:
            raise JavaError(f"line {line}: cannot read {source[position:position + 20]!r}")
        kind, text = match.lastgroup, match.group()
        if kind not in ("ws", "comment"):
            tokens.append(Token(kind, text, line))
        line += text.count("\n")
        position = match.end()
    tokens.append(Token("end", "", line))
    return tokens


def _unescape(body: str) -> str:
    return re.sub(r"\\(u[0-9a-fA-F]{4}|.)", lambda m: chr(int(m.group(1)[1:], 16)) if m.group(1)[0] == "u"
                  else _ESCAPES.get(m.group(1), m.group(1)), body)


def _number(text: str) -> Any:
    suffix = text[-1].lower() if text[-1].isalpha() and text[-1].lower() in "fdl" else ""
    body = text[:-1] if suffix else text
    if suffix == "f":
        return float(np.float32(float(body)))
    if suffix == "d" or any(c in body for c in ".eE"):
        return float(body)
    return int(body)


def java_str(value: Any) -> str:
    """Java's string conversion of a value in a concatenation (``Double.toString`` for doubles)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        if math.isnan(value):
            return "NaN"
        if math.isinf(value):
            return "Infinity" if value > 0 else "-Infinity"
        if value == 0:
            return "-0.0" if math.copysign(1, value) < 0 else "0.0"
        if 1e-3 <= abs(value) < 1e7:
            text = np.format_float_positional(value, unique=True, trim="0")
            return text if "." in text and not text.endswith(".") else text.rstrip(".") + ".0"
        mantissa, exponent = f"{value:e}".split("e")
        digits = repr(value / 10 ** int(exponent))
        return f"{digits if '.' in digits else digits + '.0'}E{int(exponent)}"
    if value is None:
        return "null"
    return str(value)


# ------------------------------------------------------------------------------------------------ syntax
@dataclass
class Method:
    name: str
    params: list[str]
    body: Any  # a ("block", [...]) statement, or None for an abstract method
    annotations: list[str] = field(default_factory=list)


@dataclass
class JavaClass:
    name: str
    package: str
    path: str
    superclass: str | None
    annotations: list[str]
    fields: list[tuple[str, str, Any]] = field(default_factory=list)  # (type, name, initialiser or None)
    methods: list[Method] = field(default_factory=list)
    constructors: list[Method] = field(default_factory=list)


class Parser:
    """Classes, members, statements and expressions of the Java subset GAALOP's tests use."""

    def __init__(self, source: str, path: str = ""):
        self.tokens, self.position, self.path = tokenize(source), 0, path

    # tokens
    @property
    def token(self) -> Token:
        return self.tokens[self.position]

    def at(self, *texts: str) -> bool:
        return self.token.text in texts and self.token.kind in ("op", "name")

    def take(self) -> Token:
        token = self.token
        self.position += 1
        return token

    def expect(self, text: str) -> Token:
        if not self.at(text):
            raise JavaError(f"{self.path}:{self.token.line}: expected {text!r}, found {self.token.text!r}")
        return self.take()

    def name(self) -> str:
        if self.token.kind != "name":
            raise JavaError(f"{self.path}:{self.token.line}: expected a name, found {self.token.text!r}")
        return self.take().text

    # files and classes
    def classes(self) -> list[JavaClass]:
        package, found = "", []
        while self.token.kind != "end":
            if self.at("package"):
                self.take()
                package = self._dotted()
                self.expect(";")
            elif self.at("import"):
                while not self.at(";"):
                    self.take()
                self.take()
            elif self.at(";"):
                self.take()
            else:
                annotations = self._annotations()
                self._modifiers()
                found.extend(self._class(package, annotations))
        return found

    def _dotted(self) -> str:
        parts = [self.name()]
        while self.at("."):
            self.take()
            parts.append(self.name())
        return ".".join(parts)

    def _annotations(self) -> list[str]:
        names = []
        while self.at("@") and self.tokens[self.position + 1].text != "interface":
            self.take()
            names.append(self._dotted())
            if self.at("("):
                self._skip_balanced("(", ")")
        return names

    def _modifiers(self) -> None:
        while self.token.text in _MODIFIERS and self.token.kind == "name":
            self.take()

    def _skip_balanced(self, open_: str, close: str) -> None:
        depth = 0
        while True:
            token = self.take()
            if token.kind == "end":
                raise JavaError(f"{self.path}: unbalanced {open_}")
            depth += (token.text == open_) - (token.text == close)
            if depth == 0:
                return

    def _class(self, package: str, annotations: list[str]) -> list[JavaClass]:
        kind = self.take().text
        if kind not in ("class", "interface", "enum"):
            raise JavaError(f"{self.path}:{self.token.line}: expected a class, found {kind!r}")
        cls = JavaClass(self.name(), package, self.path, None, annotations)
        if self.at("<"):
            self._skip_balanced("<", ">")
        while not self.at("{"):
            if self.at("extends"):
                self.take()
                cls.superclass = self._type().split("<")[0]
            else:
                self.take()
        if kind == "enum":
            self._skip_balanced("{", "}")
            return [cls]
        nested = self._class_body(cls, package)
        return [cls, *nested]

    def _class_body(self, cls: JavaClass, package: str) -> list[JavaClass]:
        self.expect("{")
        nested: list[JavaClass] = []
        while not self.at("}"):
            if self.at(";"):
                self.take()
                continue
            annotations = self._annotations()
            self._modifiers()
            if self.at("class", "interface", "enum"):
                nested.extend(self._class(package, annotations))
                continue
            if self.at("{"):  # an initialiser block
                self._skip_balanced("{", "}")
                continue
            if self.at("<"):
                self._skip_balanced("<", ">")
            if self.token.text == cls.name and self.tokens[self.position + 1].text == "(":
                self.take()
                cls.constructors.append(Method(cls.name, self._params(), self._method_body(), annotations))
                continue
            self._type()
            member = self.name()
            if self.at("("):
                cls.methods.append(Method(member, self._params(), self._method_body(), annotations))
                continue
            while True:
                initial = None
                if self.at("="):
                    self.take()
                    initial = self.expression()
                cls.fields.append(("", member, initial))
                if not self.at(","):
                    break
                self.take()
                member = self.name()
            self.expect(";")
        self.take()
        return nested

    def _params(self) -> list[str]:
        self.expect("(")
        names = []
        while not self.at(")"):
            self._annotations()
            self._modifiers()
            self._type()
            names.append(self.name())
            if self.at(","):
                self.take()
        self.take()
        return names

    def _method_body(self) -> Any:
        if self.at("throws"):
            self.take()
            self._type()
            while self.at(","):
                self.take()
                self._type()
        if self.at(";"):
            self.take()
            return None
        return self.block()

    def _type(self) -> str:
        text = self._dotted()
        if self.at("<"):
            start = self.position
            self._skip_balanced("<", ">")
            text += "".join(t.text for t in self.tokens[start:self.position])
        while self.at("[") and self.tokens[self.position + 1].text == "]":
            self.take()
            self.take()
            text += "[]"
        if self.at("..."):
            self.take()
        return text

    # statements
    def block(self) -> Any:
        self.expect("{")
        statements = []
        while not self.at("}"):
            statements.append(self.statement())
        self.take()
        return ("block", statements)

    def _is_declaration(self) -> bool:
        if self.token.kind != "name" or self.token.text in ("return", "new", "this", "super", "null", "true",
                                                               "false"):
            return False
        start = self.position
        try:
            self._modifiers()
            self._type()
            return self.token.kind == "name" and self.tokens[self.position + 1].text in ("=", ";", ",", ":")
        except JavaError:
            return False
        finally:
            self.position = start

    def statement(self) -> Any:
        if self.at("{"):
            return self.block()
        if self.at(";"):
            self.take()
            return ("block", [])
        if self.at("return"):
            self.take()
            value = None if self.at(";") else self.expression()
            self.expect(";")
            return ("return", value)
        if self.at("if"):
            self.take()
            self.expect("(")
            condition = self.expression()
            self.expect(")")
            then = self.statement()
            otherwise = None
            if self.at("else"):
                self.take()
                otherwise = self.statement()
            return ("if", condition, then, otherwise)
        if self.at("for"):
            return self._for()
        if self.at("try"):
            self.take()
            body, handlers, final = self.block(), [], None
            while self.at("catch"):
                self.take()
                self.expect("(")
                types = [self._type()]
                while self.at("|"):
                    self.take()
                    types.append(self._type())
                variable = self.name()
                self.expect(")")
                handlers.append((types, variable, self.block()))
            if self.at("finally"):
                self.take()
                final = self.block()
            return ("try", body, handlers, final)
        if self.at("throw"):
            self.take()
            value = self.expression()
            self.expect(";")
            return ("throw", value)
        if self._is_declaration():
            declaration = self._declaration()
            self.expect(";")
            return declaration
        value = self.expression()
        self.expect(";")
        return ("expr", value)

    def _declaration(self) -> Any:
        self._modifiers()
        kind = self._type()
        names = []
        while True:
            name = self.name()
            initial = None
            if self.at("="):
                self.take()
                initial = self.expression()
            names.append((name, initial))
            if not self.at(","):
                return ("declare", kind, names)
            self.take()

    def _for(self) -> Any:
        self.take()
        self.expect("(")
        if self._is_declaration():
            start = self.position
            self._modifiers()
            kind = self._type()
            variable = self.name()
            if self.at(":"):  # for (T x : items)
                self.take()
                items = self.expression()
                self.expect(")")
                return ("foreach", variable, items, self.statement())
            self.position = start
            init = [self._declaration()]
            del kind
        else:
            init = [] if self.at(";") else [("expr", self.expression())]
        self.expect(";")
        condition = None if self.at(";") else self.expression()
        self.expect(";")
        updates = []
        while not self.at(")"):
            updates.append(self.expression())
            if self.at(","):
                self.take()
        self.take()
        return ("for", init, condition, updates, self.statement())

    # expressions
    _LEVELS = (("||",), ("&&",), ("==", "!="), ("<", ">", "<=", ">="), ("+", "-"), ("*", "/", "%"))

    def expression(self) -> Any:
        target = self._binary(0)
        if self.at("=", "+=", "-=", "*=", "/="):
            op = self.take().text
            return ("assign", op, target, self.expression())
        if self.at("?"):
            self.take()
            then = self.expression()
            self.expect(":")
            return ("cond", target, then, self.expression())
        return target

    def _binary(self, level: int) -> Any:
        if level == len(self._LEVELS):
            return self._unary()
        left = self._binary(level + 1)
        while self.token.kind == "op" and self.token.text in self._LEVELS[level]:
            op = self.take().text
            left = ("bin", op, left, self._binary(level + 1))
        return left

    def _unary(self) -> Any:
        if self.at("-", "+", "!"):
            op = self.take().text
            return ("un", op, self._unary())
        if self.at("(") and self.tokens[self.position + 1].text in _PRIMITIVES \
                and self.tokens[self.position + 2].text == ")":
            self.take()
            kind = self.take().text
            self.take()
            return ("cast", kind, self._unary())
        return self._postfix(self._primary())

    def _arguments(self) -> list[Any]:
        self.expect("(")
        values = []
        while not self.at(")"):
            values.append(self.expression())
            if self.at(","):
                self.take()
        self.take()
        return values

    def _primary(self) -> Any:
        token = self.token
        if token.kind == "num":
            self.take()
            return ("lit", _number(token.text))
        if token.kind == "str":
            self.take()
            return ("lit", _unescape(token.text[1:-1]))
        if token.kind == "char":
            self.take()
            return ("lit", _unescape(token.text[1:-1]))
        if self.at("("):
            self.take()
            value = self.expression()
            self.expect(")")
            return value
        if self.at("new"):
            self.take()
            kind = self._type().split("<")[0]
            if self.at("["):  # new T[n]: an array of n nulls
                self.take()
                size = self.expression()
                self.expect("]")
                return ("array", size)
            arguments = self._arguments()
            body = None
            if self.at("{"):
                anonymous = JavaClass(f"{kind}$anonymous", "", self.path, kind, [])
                self._class_body(anonymous, "")
                body = anonymous
            return ("new", kind, arguments, body)
        if token.kind == "name":
            self.take()
            if token.text in ("true", "false"):
                return ("lit", token.text == "true")
            if token.text == "null":
                return ("lit", None)
            if self.at("("):
                return ("call", None, token.text, self._arguments())
            return ("name", token.text)
        raise JavaError(f"{self.path}:{token.line}: unexpected {token.text!r}")

    def _postfix(self, value: Any) -> Any:
        while True:
            if self.at("."):
                self.take()
                member = self.name()
                value = ("call", value, member, self._arguments()) if self.at("(") else ("field", value, member)
            elif self.at("["):
                self.take()
                index = self.expression()
                self.expect("]")
                value = ("index", value, index)
            elif self.at("++", "--"):
                value = ("post", self.take().text, value)
            else:
                return value


def parse_classes(source: str, path: str) -> list[JavaClass]:
    return Parser(source, path).classes()


# ------------------------------------------------------------------------------------------------ values
@dataclass(frozen=True)
class Key:
    """GAALOP's ``Variable(name)`` (index None) and ``MultivectorComponent(name, index)`` as map keys."""
    name: str
    index: int | None = None


class Opaque:
    """An object of a class no test file defines (GAALOP's own): it keeps its arguments and attributes, and its
    methods give further opaque objects (``new Plugin().createCodeParser()``)."""

    def __init__(self, kind: str, args: list[Any], parent: Opaque | None = None):
        self.kind, self.args, self.parent, self.attributes = kind, args, parent, {}

    def lineage(self) -> list[Opaque]:
        found, node = [], self
        while node is not None:
            found.append(node)
            node = node.parent
        return found


class Instance:
    """An object of a class a test file defines."""

    def __init__(self, cls: JavaClass):
        self.cls, self.fields = cls, {}


class _Return(Exception):
    def __init__(self, value: Any):
        self.value = value


class JavaMap(dict):
    """``java.util.HashMap``."""


class AwtPoint:
    """``java.awt.Point`` (int coordinates) and ``Point2D.Double``/``Point2D.Float``."""

    def __init__(self, x: Any, y: Any, kind: str = "Point"):
        if kind == "Point":
            x, y = int(x), int(y)
        elif kind.endswith("Float"):
            x, y = float(np.float32(x)), float(np.float32(y))
        else:
            x, y = float(x), float(y)
        self.x, self.y, self.kind = x, y, kind

    def distance_sq(self, *args: Any) -> float:
        x, y = (args[0].x, args[0].y) if len(args) == 1 else args
        return (self.x - x) ** 2 + (self.y - y) ** 2


def _assert_number(value: Any, what: str) -> float:
    if value is None:
        raise TestFailure(f"NullPointerException: {what} is null (the output is missing)")
    return float(value)


def _assert_equals(*args: Any) -> None:
    message = ""
    if len(args) == 4 or (len(args) == 3 and isinstance(args[0], str) and not isinstance(args[1], str)):
        message, args = args[0] + ": ", args[1:]
    if len(args) == 3:
        expected = _assert_number(args[0], "expected")
        actual = _assert_number(args[1], "actual")
        delta = float(args[2])
        same = (math.isnan(expected) and math.isnan(actual)) or expected == actual or abs(expected - actual) <= delta
        if not same:
            raise TestFailure(f"{message}expected {java_str(expected)} but was {java_str(actual)} (within "
                              f"{java_str(delta)})")
        return
    expected, actual = args
    if expected != actual:
        raise TestFailure(f"{message}expected {java_str(expected)} but was {java_str(actual)}")


def _assert_true(*args: Any, want: bool = True) -> None:
    message, condition = (args[0] + ": ", args[1]) if len(args) == 2 else ("", args[0])
    if bool(condition) != want:
        raise TestFailure(f"{message}expected {'true' if want else 'false'}")


def _assert_not_null(*args: Any) -> None:
    if args[-1] is None:
        raise TestFailure(f"{args[0] + ': ' if len(args) == 2 else ''}expected a value, got null")


def _fail(*args: Any) -> None:
    raise TestFailure(args[0] if args else "fail()")


JUNIT = {"assertEquals": _assert_equals, "assertTrue": _assert_true,
         "assertFalse": lambda *a: _assert_true(*a, want=False), "assertNotNull": _assert_not_null,
         "fail": _fail}
_MATH = {"sqrt": math.sqrt, "abs": abs, "log": math.log, "exp": math.exp, "sin": math.sin, "cos": math.cos,
         "tan": math.tan, "acos": math.acos, "asin": math.asin, "atan": math.atan, "pow": math.pow,
         "floor": math.floor, "ceil": math.ceil, "min": min, "max": max, "atan2": math.atan2}


# ------------------------------------------------------------------------------------------------ evaluation
class Evaluator:
    """Runs methods of the parsed classes. ``natives`` (method name -> Python function of the evaluated
    arguments, the calling object first) answers GAALOP's API wherever a test calls it."""

    def __init__(self, classes: list[JavaClass], natives: dict[str, Any]):
        self.classes: dict[str, list[JavaClass]] = {}
        for cls in classes:
            self.classes.setdefault(cls.name, []).append(cls)
        self.natives = natives
        self.steps = 0

    def find(self, name: str, near: JavaClass | None = None) -> JavaClass | None:
        candidates = self.classes.get(name.split(".")[-1], [])
        if near is not None:
            for cls in candidates:
                if cls.package == near.package:
                    return cls
        return candidates[0] if candidates else None

    def chain(self, cls: JavaClass) -> list[JavaClass]:
        found = [cls]
        while found[-1].superclass:
            parent = self.find(found[-1].superclass, found[-1])
            if parent is None or parent in found:
                break
            found.append(parent)
        return found

    # objects
    def new(self, kind: str, args: list[Any], near: JavaClass | None = None,
            anonymous: JavaClass | None = None) -> Any:
        if anonymous is not None:
            cls = anonymous
        else:
            simple = kind.split(".")[-1]
            if kind in ("Point", "java.awt.Point", "Point2D.Double", "Point2D.Float"):
                return AwtPoint(*(args or [0, 0]), kind=kind)
            if simple in ("HashMap", "LinkedHashMap", "TreeMap"):
                return JavaMap(args[0]) if args else JavaMap()
            if simple == "Variable":
                return Key(args[0])
            if simple == "MultivectorComponent":
                return Key(args[0], int(args[1]))
            if simple == "Double":
                return float(args[0])
            if simple in ("LinkedList", "ArrayList"):
                return list(args[0]) if args else []
            cls = self.find(kind, near)
            if cls is None:
                return Opaque(kind, args)
        instance = Instance(cls)
        for part in reversed(self.chain(cls)):
            for _, name, initial in part.fields:
                instance.fields[name] = None if initial is None else self.eval(initial, {}, instance)
        self._construct(instance, cls, args)
        return instance

    def _construct(self, instance: Instance, cls: JavaClass, args: list[Any]) -> None:
        constructors = [c for c in cls.constructors if len(c.params) == len(args)]
        if not constructors:
            if args and not cls.name.endswith("$anonymous"):
                raise JavaError(f"{cls.name} has no constructor of {len(args)} arguments")
            parent = self.find(cls.superclass, cls) if cls.superclass else None
            if parent is not None:
                self._construct(instance, parent, [])
            return
        constructor = constructors[0]
        scope = dict(zip(constructor.params, args))
        statements = constructor.body[1]
        explicit = statements and statements[0][0] == "expr" and statements[0][1][0] == "call" \
            and statements[0][1][1] is None and statements[0][1][2] in ("super", "this")
        if explicit:
            _, _, which, arguments = statements[0][1]
            values = [self.eval(a, scope, instance) for a in arguments]
            target = cls if which == "this" else self.find(cls.superclass, cls) if cls.superclass else None
            if target is not None:
                self._construct(instance, target, values)
            statements = statements[1:]
        elif cls.superclass and self.find(cls.superclass, cls) is not None:
            self._construct(instance, self.find(cls.superclass, cls), [])
        self._run_body(("block", statements), scope, instance)

    def method(self, instance: Instance, name: str, count: int) -> Method | None:
        for cls in self.chain(instance.cls):
            for method in cls.methods:
                if method.name == name and len(method.params) == count and method.body is not None:
                    return method
        return None

    def call(self, instance: Any, name: str, args: list[Any]) -> Any:
        if name in self.natives:
            return self.natives[name](instance, *args)
        if isinstance(instance, Instance):
            method = self.method(instance, name, len(args))
            if method is None:
                raise JavaError(f"{instance.cls.name} has no method {name} of {len(args)} arguments")
            try:
                self._run_body(method.body, dict(zip(method.params, args)), instance)
            except _Return as done:
                return done.value
            return None
        return self._library(instance, name, args)

    def _library(self, target: Any, name: str, args: list[Any]) -> Any:
        own = getattr(target, "java_" + name, None)  # a native's object (the GAPP executer's values ...)
        if own is not None:
            return own(*args)
        if isinstance(target, dict):
            table = {"put": lambda k, v: target.__setitem__(k, v), "get": lambda k: target.get(k),
                     "containsKey": lambda k: k in target, "size": lambda: len(target),
                     "keySet": lambda: list(target), "isEmpty": lambda: not target}
            return table[name](*args)
        if isinstance(target, list):
            table = {"add": lambda v: target.append(v) or True, "size": lambda: len(target),
                     "get": lambda i: target[i]}
            return table[name](*args)
        if isinstance(target, AwtPoint):
            if name == "distance":
                return math.sqrt(target.distance_sq(*args))
            if name == "distanceSq":
                return target.distance_sq(*args)
            if name in ("getX", "getY"):
                return float(getattr(target, name[-1].lower()))
        if isinstance(target, str):
            if name == "equals":
                return target == args[0]
            if name == "toLowerCase":
                return target.lower()
            if name == "split":
                return re.split(args[0], target)
            if name == "contains":
                return args[0] in target
        if isinstance(target, Opaque):
            return Opaque(f"{target.kind}.{name}()", args, target)
        if isinstance(target, Key) and name == "getName":
            return target.name
        raise JavaError(f"cannot call {name} on {type(target).__name__}")

    # statements
    def _run_body(self, body: Any, scope: dict[str, Any], this: Any) -> None:
        self.execute(body, [scope], this)

    def execute(self, statement: Any, scopes: list[dict[str, Any]], this: Any) -> None:
        self.steps += 1
        if self.steps > 2_000_000:
            raise JavaError("the test runs too long for this evaluator")
        kind = statement[0]
        if kind == "block":
            scopes.append({})
            try:
                for inner in statement[1]:
                    self.execute(inner, scopes, this)
            finally:
                scopes.pop()
        elif kind == "expr":
            self.eval(statement[1], scopes, this)
        elif kind == "declare":
            primitive = statement[1] in _PRIMITIVES
            for name, initial in statement[2]:
                value = None if initial is None else self.eval(initial, scopes, this)
                if primitive and initial is not None and value is None:
                    raise TestFailure(f"NullPointerException: {name} is null (the output is missing)")
                if primitive and statement[1] in ("double", "float") and isinstance(value, int):
                    value = float(value)
                scopes[-1][name] = value
        elif kind == "return":
            raise _Return(None if statement[1] is None else self.eval(statement[1], scopes, this))
        elif kind == "if":
            if self.eval(statement[1], scopes, this):
                self.execute(statement[2], scopes, this)
            elif statement[3] is not None:
                self.execute(statement[3], scopes, this)
        elif kind == "for":
            scopes.append({})
            try:
                for init in statement[1]:
                    self.execute(init, scopes, this)
                while statement[2] is None or self.eval(statement[2], scopes, this):
                    self.execute(statement[4], scopes, this)
                    for update in statement[3]:
                        self.eval(update, scopes, this)
            finally:
                scopes.pop()
        elif kind == "foreach":
            items = self.eval(statement[2], scopes, this)
            if not isinstance(items, (list, dict)):
                raise JavaError(f"cannot iterate over {type(items).__name__} (GAALOP's internals)")
            for item in list(items):
                scopes.append({statement[1]: item})
                try:
                    self.execute(statement[3], scopes, this)
                finally:
                    scopes.pop()
        elif kind == "try":
            try:
                self.execute(statement[1], scopes, this)
            except JavaException as error:
                for types, variable, handler in statement[2]:
                    if any(t.split(".")[-1] in (error.java_type, "Exception", "Throwable") for t in types):
                        scopes.append({variable: error})
                        try:
                            self.execute(handler, scopes, this)
                        finally:
                            scopes.pop()
                        break
                else:
                    raise
            finally:
                if statement[3] is not None:
                    self.execute(statement[3], scopes, this)
        elif kind == "throw":
            raise JavaException("Throwable", str(self.eval(statement[1], scopes, this)))
        else:
            raise JavaError(f"cannot run a {kind} statement")

    # expressions
    def _lookup(self, name: str, scopes: list[dict[str, Any]], this: Any) -> Any:
        for scope in reversed(scopes):
            if name in scope:
                return scope[name]
        if isinstance(this, Instance) and name in this.fields:
            return this.fields[name]
        if name == "this":
            return this
        return ("class", name)

    def _store(self, target: Any, value: Any, scopes: list[dict[str, Any]], this: Any) -> None:
        if target[0] == "name":
            for scope in reversed(scopes):
                if target[1] in scope:
                    scope[target[1]] = value
                    return
            if isinstance(this, Instance) and target[1] in this.fields:
                this.fields[target[1]] = value
                return
            raise JavaError(f"assignment to unknown {target[1]}")
        if target[0] == "field":
            owner = self.eval(target[1], scopes, this)
            if isinstance(owner, Instance):
                owner.fields[target[2]] = value
            elif isinstance(owner, Opaque):
                owner.attributes[target[2]] = value
            else:
                setattr(owner, target[2], value)
            return
        raise JavaError("cannot assign to this expression")

    def eval(self, node: Any, scopes: Any, this: Any) -> Any:
        if isinstance(scopes, dict):
            scopes = [scopes]
        kind = node[0]
        if kind == "lit":
            return node[1]
        if kind == "name":
            return self._lookup(node[1], scopes, this)
        if kind == "field":
            owner = self.eval(node[1], scopes, this)
            return self._field(owner, node[2], node)
        if kind == "call":
            return self._call(node, scopes, this)
        if kind == "new":
            args = [self.eval(a, scopes, this) for a in node[2]]
            near = this.cls if isinstance(this, Instance) else None
            return self.new(node[1], args, near, node[3])
        if kind == "bin":
            return self._binary(node, scopes, this)
        if kind == "un":
            value = self.eval(node[2], scopes, this)
            return (not value) if node[1] == "!" else (-value if node[1] == "-" else value)
        if kind == "cast":
            value = self.eval(node[2], scopes, this)
            if node[1] in ("double", "float"):
                return float(np.float32(value)) if node[1] == "float" else float(value)
            return int(value) if node[1] in ("int", "long", "short", "byte") else value
        if kind == "assign":
            value = self.eval(node[3], scopes, this)
            if node[1] != "=":
                value = self._arith(node[1][0], self.eval(node[2], scopes, this), value)
            self._store(node[2], value, scopes, this)
            return value
        if kind == "post":
            value = self.eval(node[2], scopes, this)
            self._store(node[2], value + (1 if node[1] == "++" else -1), scopes, this)
            return value
        if kind == "index":
            return self.eval(node[1], scopes, this)[int(self.eval(node[2], scopes, this))]
        if kind == "array":
            return [None] * int(self.eval(node[1], scopes, this))
        if kind == "cond":
            return self.eval(node[2] if self.eval(node[1], scopes, this) else node[3], scopes, this)
        raise JavaError(f"cannot evaluate {kind}")

    def _field(self, owner: Any, name: str, node: Any) -> Any:
        if isinstance(owner, Instance):
            return owner.fields[name]
        if isinstance(owner, tuple) and owner[0] == "class":
            if owner[1] == "Math" and name == "PI":
                return math.pi
            return ("class", f"{owner[1]}.{name}")
        if isinstance(owner, Opaque):
            return owner.attributes.get(name)
        return getattr(owner, name)

    def _call(self, node: Any, scopes: list[dict[str, Any]], this: Any) -> Any:
        _, target, name, arguments = node
        args = [self.eval(a, scopes, this) for a in arguments]
        if target is None:
            if name in JUNIT and name not in self.natives:
                return JUNIT[name](*args)
            return self.call(this, name, args)
        owner = self.eval(target, scopes, this)
        if isinstance(owner, tuple) and owner[0] == "class":
            static = owner[1].split(".")[-1]
            if static == "Math":
                return _MATH[name](*args)
            if static in ("Assert",) and name in JUNIT:
                return JUNIT[name](*args)
            if name in self.natives:
                return self.natives[name](None, *args)
            raise JavaError(f"unknown static method {owner[1]}.{name}")
        return self.call(owner, name, args)

    @staticmethod
    def _arith(op: str, left: Any, right: Any) -> Any:
        if op == "+" and (isinstance(left, str) or isinstance(right, str)):
            return java_str(left) + java_str(right)
        if left is None or right is None:
            raise TestFailure("NullPointerException: arithmetic on a missing output")
        if op == "+":
            return left + right
        if op == "-":
            return left - right
        if op == "*":
            return left * right
        if op == "/":
            if isinstance(left, int) and isinstance(right, int) and not isinstance(left, bool):
                return int(left / right)
            return left / right if right != 0 else (math.copysign(math.inf, left) if left else math.nan)
        if op == "%":
            return math.fmod(left, right)
        raise JavaError(f"unknown operator {op}")

    def _binary(self, node: Any, scopes: list[dict[str, Any]], this: Any) -> Any:
        _, op, left_node, right_node = node
        if op == "&&":
            return bool(self.eval(left_node, scopes, this)) and bool(self.eval(right_node, scopes, this))
        if op == "||":
            return bool(self.eval(left_node, scopes, this)) or bool(self.eval(right_node, scopes, this))
        left, right = self.eval(left_node, scopes, this), self.eval(right_node, scopes, this)
        if op in ("==", "!="):
            return (left == right) == (op == "==")
        if op in ("<", ">", "<=", ">="):
            return {"<": left < right, ">": left > right, "<=": left <= right, ">=": left >= right}[op]
        return self._arith(op, left, right)


def calls_any(body: Any, names: set[str]) -> bool:
    """Whether a parsed method body calls one of ``names`` anywhere."""
    if isinstance(body, tuple):
        if body and body[0] == "call" and body[2] in names:
            return True
        return any(calls_any(part, names) for part in body)
    if isinstance(body, list):
        return any(calls_any(part, names) for part in body)
    return False
