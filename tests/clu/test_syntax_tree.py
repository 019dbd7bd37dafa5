"""The syntax tree's ``children()``: every node type lists the nodes of its fields, in the order of the source."""

import dataclasses
import pathlib

from cgalab.clu import syntax as s
from cgalab.clu.parser import parse

ROOT = pathlib.Path(__file__).resolve().parents[2]

SOURCES = [
    "a = 1; :P = VecN3(a, -2, b); ?x = [1, 2](2);",
    "f = { ::g = _P(1) + _P(2) ^ c; }; f(1, 2); L(2)(1) = d; [A, B] = [1, 2]; a -> L(1);",
    "if (x > 0) { y = 1; } else { y = -~!z; } loop { if (y) { break; } y = y - 1; }",
    ':X = e :Red; ?A ?B; _u = _P [1]; "text" DefVarsE3(); h = { 1 }; M = {a} (2);',
]


def _fields(node):
    """The nodes of a node's fields, in their order: what children() must give."""
    found = []
    for field in dataclasses.fields(node):
        item = getattr(node, field.name)
        if isinstance(item, s.Node):
            found.append(item)
        elif isinstance(item, tuple):
            found.extend(x for x in item if isinstance(x, s.Node))
    return tuple(found)


def _programs():
    yield from (parse(source) for source in SOURCES)
    for path in sorted((ROOT / "examples").glob("*.clu")):
        yield parse(path.read_text())


def test_children_are_the_nodes_of_the_fields_in_order():
    seen = set()
    for program in _programs():
        stack = list(program)
        while stack:
            node = stack.pop()
            seen.add(type(node))
            assert node.children() == _fields(node) == s.children(node), node
            stack.extend(node.children())
    assert {s.Name, s.Call, s.Index, s.Store, s.If, s.Loop, s.Show, s.Sequence, s.MacroDefinition} <= seen


def test_every_node_type_with_sub_nodes_says_which():
    for kind in s.Node.__subclasses__():
        holds = any(f.type in ("Any", "tuple[Any, ...]") for f in dataclasses.fields(kind))
        assert holds == (kind.children is not s.Node.children), kind
