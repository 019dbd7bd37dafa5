"""Optimisation passes over expression graphs: each a small function ``Graph -> Graph`` (thesis sec. 2.13.3).

* :func:`fold_constants`: operations on constants become constants.
* :func:`eliminate_zeros`: structurally zero terms and trivial factors (``x*0``, ``x+0``, ``x*1``, ``--x``).
* :func:`eliminate_common`: common subexpressions (identical nodes, commutative arguments sorted).
* :func:`eliminate_dead`: only what the outputs need.
* :func:`simplify_polynomials`: the Maple step of eq. 7.35-7.41: a polynomial region (``+ - *`` over
  inputs and non-polynomial nodes) is expanded, like terms collected and cancelled, and re-emitted grouped by
  coefficient, where that is not more work than the original.
* :func:`reduce_strength`: ``x**n`` to products, ``2*x`` to ``x + x``, shared divisors to one reciprocal,
  ``1/sqrt(x)`` to ``rsqrt``, negations moved out of products.
* :func:`absorb_negations`: ``a + -b`` to ``a - b`` and the like.

:func:`optimize` runs them in order; :func:`count_operations` counts what a solve costs.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable

from cgalab.compiler.graph import Builder, Graph, Node

Rewrite = Callable[[Builder, Node, tuple[int, ...]], "int | None"]


def rebuild(graph: Graph, builder: Builder, rewrite: Rewrite | None = None) -> Graph:
    """Copy ``graph`` node by node into ``builder`` (which applies its own simplifications)."""
    remap: list[int] = []
    for node in graph.nodes:
        args = tuple(remap[a] for a in node.args)
        new = rewrite(builder, node, args) if rewrite is not None else None
        if new is None:
            if node.op == "const":
                new = builder.const(node.value)
            elif node.op == "input":
                new = builder.input(*node.value)
            else:
                new = builder.op(node.op, *args)
        remap.append(new)
    return graph.with_nodes(builder.nodes, remap)


def fold_constants(graph: Graph) -> Graph:
    return rebuild(graph, Builder(share=False, fold=True, identities=False))


def eliminate_zeros(graph: Graph) -> Graph:
    return rebuild(graph, Builder(share=False, fold=False, identities=True))


def eliminate_common(graph: Graph) -> Graph:
    return rebuild(graph, Builder(share=True, fold=False, identities=False))


def eliminate_dead(graph: Graph) -> Graph:
    """Drop every node the outputs do not need (inputs stay: they are the interface)."""
    live = [False] * len(graph.nodes)
    for k in graph.output_nodes():
        live[k] = True
    for k in range(len(graph.nodes) - 1, -1, -1):
        if live[k]:
            for a in graph.nodes[k].args:
                live[a] = True
    nodes: list[Node] = []
    remap: list[int] = [-1] * len(graph.nodes)
    for k, node in enumerate(graph.nodes):
        if live[k] or node.op == "input":
            remap[k] = len(nodes)
            nodes.append(Node(node.op, tuple(remap[a] for a in node.args), node.value))
    return graph.with_nodes(nodes, remap)


# ---------------------------------------------------------------------------------------------- polynomials
_MAX_TERMS = 24
_MAX_DEGREE = 6
Polynomial = dict[tuple[int, ...], float]


def _add(p: Polynomial, q: Polynomial, sign: float = 1.0) -> Polynomial:
    out = dict(p)
    for m, c in q.items():
        out[m] = out.get(m, 0.0) + sign * c
    return {m: c for m, c in out.items() if c != 0.0}


def _mul(p: Polynomial, q: Polynomial) -> Polynomial:
    out: Polynomial = {}
    for m1, c1 in p.items():
        for m2, c2 in q.items():
            m = tuple(sorted(m1 + m2))
            out[m] = out.get(m, 0.0) + c1 * c2
    return {m: c for m, c in out.items() if c != 0.0}


def _polynomials(graph: Graph) -> list[Polynomial | None]:
    """The expanded polynomial of each ``+ - *`` node over atoms (None: the node is an atom itself)."""
    polys: list[Polynomial | None] = []

    def of(k: int) -> Polynomial:
        p = polys[k]
        return {(k,): 1.0} if p is None else p

    for node in graph.nodes:
        p: Polynomial | None = None
        if node.op == "const":
            p = {(): node.value} if node.value != 0 else {}
        elif node.op in ("add", "sub"):
            p = _add(of(node.args[0]), of(node.args[1]), 1.0 if node.op == "add" else -1.0)
        elif node.op == "neg":
            p = {m: -c for m, c in of(node.args[0]).items()}
        elif node.op == "mul" and len(of(node.args[0])) * len(of(node.args[1])) <= 4 * _MAX_TERMS:
            p = _mul(of(node.args[0]), of(node.args[1]))
        elif node.op == "div" and graph.nodes[node.args[1]].op == "const" and graph.nodes[node.args[1]].value:
            p = {m: c / graph.nodes[node.args[1]].value for m, c in of(node.args[0]).items()}
        if p is not None and (len(p) > _MAX_TERMS or any(len(m) > _MAX_DEGREE for m in p)):
            p = None
        polys.append(p)
    return polys


def _canonical_cost(p: Polynomial) -> int:
    groups = {abs(c) for m, c in p.items() if m}
    return sum(max(len(m) - 1, 0) for m in p) + len(groups - {1.0}) + max(len(p) - 1, 0)


def _region_cost(graph: Graph, root: int, polys: list[Polynomial | None]) -> int:
    seen, stack = set(), [root]
    while stack:
        k = stack.pop()
        if k in seen or polys[k] is None or graph.nodes[k].op == "const":
            continue
        seen.add(k)
        stack.extend(graph.nodes[k].args)
    return len(seen)


def _emit_polynomial(builder: Builder, p: Polynomial, atom: Callable[[int], int]) -> int:
    """Sum of monomials grouped by coefficient magnitude: c1 (m1 - m2 + ...) + c2 (...) + constant."""
    groups: dict[float, list[tuple[tuple[int, ...], float]]] = {}
    constant = 0.0
    for m, c in sorted(p.items()):
        if not m:
            constant = c
            continue
        groups.setdefault(abs(c), []).append((m, c))
    total = None
    for magnitude, terms in sorted(groups.items()):
        terms.sort(key=lambda term: term[1] < 0)  # positive terms first: a - b rather than -b + a
        group: int | None = None
        for m, c in terms:
            mono = atom(m[0])
            for a in m[1:]:
                mono = builder.op("mul", mono, atom(a))
            if group is None:
                group = mono if c > 0 else builder.op("neg", mono)
            else:
                group = builder.op("add" if c > 0 else "sub", group, mono)
        assert group is not None  # (every group has a term)
        if magnitude != 1.0:
            group = builder.op("mul", group, builder.const(magnitude))
        total = group if total is None else builder.op("add", total, group)
    if total is None:
        return builder.const(constant)
    return builder.op("add", total, builder.const(constant)) if constant else total


def simplify_polynomials(graph: Graph) -> Graph:
    """Collect and cancel like terms of each polynomial region, where the result is not more work."""
    polys = _polynomials(graph)
    consumers: list[set[int]] = [set() for _ in graph.nodes]
    for k, node in enumerate(graph.nodes):
        for a in node.args:
            consumers[a].add(k)
    outputs = set(graph.output_nodes())
    roots = {
        k: p
        for k, p in enumerate(polys)
        if p is not None
        and graph.nodes[k].op != "const"
        and (k in outputs or any(polys[c] is None for c in consumers[k]))
    }
    # the regions emitted in canonical form, by root
    chosen = {k: p for k, p in roots.items() if _canonical_cost(p) <= _region_cost(graph, k, polys)}
    builder = Builder()
    memo: dict[int, int] = {}

    def emit(k: int) -> int:
        if k in memo:
            return memo[k]
        node = graph.nodes[k]
        if k in chosen:
            new = _emit_polynomial(builder, chosen[k], emit)
        elif node.op == "const":
            new = builder.const(node.value)
        elif node.op == "input":
            new = builder.input(*node.value)
        else:
            new = builder.op(node.op, *(emit(a) for a in node.args))
        memo[k] = new
        return new

    for k, node in enumerate(graph.nodes):  # inputs first keep their order
        if node.op == "input":
            emit(k)
    for k in sorted(outputs):
        _emit_iterative(graph, k, emit, memo, chosen, polys)
    remap = [memo.get(k, -1) for k in range(len(graph.nodes))]
    return graph.with_nodes(builder.nodes, remap)


def _emit_iterative(
    graph: Graph,
    root: int,
    emit: Callable[[int], int],
    memo: dict[int, int],
    chosen: dict[int, Polynomial],
    polys: list[Polynomial | None],
) -> None:
    """Emit ``root`` after its dependencies, bottom-up, so deep graphs need no deep recursion."""
    order, stack, seen = [], [root], set()
    while stack:
        k = stack.pop()
        if k in memo or k in seen:
            continue
        seen.add(k)
        order.append(k)
        deps = {a for m in chosen[k] for a in m} if k in chosen else graph.nodes[k].args
        stack.extend(deps)
    for k in sorted(order):
        emit(k)


# ------------------------------------------------------------------------------------------ strength reduction
def reduce_strength(graph: Graph) -> Graph:
    """Cheaper forms of the same values (results identical up to rounding)."""
    uses = Counter(a for node in graph.nodes if node.op == "div" for a in node.args[1:])
    reciprocal: dict[int, int] = {}

    def rewrite(builder: Builder, node: Node, args: tuple[int, ...]) -> int | None:
        op = node.op
        value = [builder.constant_value(a) for a in args]
        if op == "pow" and value[1] is not None and float(value[1]).is_integer() and 2 <= value[1] <= 8:
            result, n = None, int(value[1])
            base = args[0]
            while n:
                if n & 1:
                    result = base if result is None else builder.op("mul", result, base)
                n >>= 1
                if n:
                    base = builder.op("square", base)
            return result
        if op == "pow" and value[1] == 0.5:
            return builder.op("sqrt", args[0])
        if op == "mul":
            a, b = args
            if a == b:
                return builder.op("square", a)
            if value[1] == 2.0 or value[0] == 2.0:
                x = a if value[1] == 2.0 else b
                return builder.op("add", x, x)
            na, nb = builder.nodes[a], builder.nodes[b]
            if na.op == "neg" and nb.op == "neg":
                return builder.op("mul", na.args[0], nb.args[0])
            if na.op == "neg" or nb.op == "neg":
                inner = builder.op("mul", na.args[0] if na.op == "neg" else a, nb.args[0] if nb.op == "neg" else b)
                return builder.op("neg", inner)
        if op == "div":
            a, b = args
            if value[1] is not None and value[1] != 0:
                return builder.op("mul", a, builder.const(1.0 / value[1]))
            if value[0] == 1.0 and builder.nodes[b].op == "sqrt":
                return builder.op("rsqrt", builder.nodes[b].args[0])
            if uses[node.args[1]] > 1:
                if b not in reciprocal:
                    reciprocal[b] = builder.op("recip", b)
                return builder.op("mul", a, reciprocal[b])
        return None

    return rebuild(graph, Builder(share=True), rewrite)


def absorb_negations(graph: Graph) -> Graph:
    """Negations taken into the sum or difference that uses them (``a + -b`` is ``a - b``, ``-a + b`` is
    ``b - a``, ``a - -b`` is ``a + b``), moved out of products and selects toward a use that takes them (``-a * b``
    is ``-(a b)``, ``select(c, -a, -b)`` is ``-select(c, a, b)``), or dropped (``(-a)**2``, ``-a * -b``). Each is
    the same IEEE value, signed zeros included (x - y is x + (-y); a product's sign is its factors'). A negation
    nothing else uses is then dead: the arm IK's 40 negations become 13."""

    def rewrite(builder: Builder, node: Node, args: tuple[int, ...]) -> int | None:
        negated = [builder.nodes[a].op == "neg" for a in args]
        if node.op == "mul" and any(negated):
            inner = builder.op("mul", *(builder.nodes[a].args[0] if n else a for a, n in zip(args, negated)))
            return inner if all(negated) else builder.op("neg", inner)
        if node.op == "square" and negated[0]:
            return builder.op("square", builder.nodes[args[0]].args[0])
        if node.op == "select" and negated[1] and negated[2]:  # (one negation out, for the next use to take)
            return builder.op("neg", builder.op("select", args[0], *(builder.nodes[a].args[0] for a in args[1:])))
        if node.op not in ("add", "sub") or not any(negated):
            return None
        # s_a A + s_b B, A and B without their negations: a + b, a - b or b - a. (Not -(a + b) for -a - b: where
        # a + b cancels exactly that is -0 against the +0 of -a - b, and atan2 of the two differs by 2 pi.)
        (a, s_a), (b, s_b) = ((builder.nodes[x].args[0], -1) if n else (x, 1) for x, n in zip(args, negated))
        s_b = -s_b if node.op == "sub" else s_b
        if s_a < 0 and s_b < 0:
            return None
        return builder.op("add", a, b) if s_a == s_b else builder.op("sub", *((a, b) if s_a > 0 else (b, a)))

    return rebuild(graph, Builder(share=True), rewrite)


#: the passes :func:`optimize` runs, in order
PIPELINE: tuple[Callable[[Graph], Graph], ...] = (
    fold_constants,
    eliminate_zeros,
    eliminate_common,
    eliminate_dead,
    simplify_polynomials,
    reduce_strength,
    absorb_negations,
    eliminate_common,
    eliminate_dead,
)


def optimize(graph: Graph, check: Callable[[], None] | None = None) -> Graph:
    """All passes of :data:`PIPELINE`, in order: fold, zeros, common subexpressions, dead code, polynomials,
    strength, negations, then common subexpressions and dead code again. ``check`` is called after each pass (a caller's
    deadline: it raises to stop; each pass is about linear in the graph)."""
    for compiler_pass in PIPELINE:
        graph = compiler_pass(graph)
        if check is not None:
            check()
    return graph


#: how :func:`count_operations` files each op
_KIND = {
    "mul": "multiplications",
    "square": "multiplications",
    "add": "additions",
    "sub": "additions",
    "neg": "negations",
    "div": "divisions",
    "recip": "divisions",
    "sqrt": "square roots",
    "rsqrt": "square roots",
    "select": "selects",
}


def count_operations(graph: Graph) -> dict[str, int]:
    """Operations per evaluation, by kind (multiplications, additions, divisions, square roots, ...)."""
    counts: Counter[str] = Counter()
    for node in graph.nodes:
        if node.op in ("input", "const"):
            continue
        kind = _KIND.get(node.op)
        if kind is None:
            kind = "comparisons" if node.dtype == "b" else "functions"
        counts[kind] += 1
    return dict(sorted(counts.items()))
