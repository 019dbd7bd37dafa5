"""C99 emitter: a dependency-free, header-only kernel and a vectorisable batch loop (thesis sec. 7.3.2).

The output is one file a user can copy into a project (the Maple route of the thesis, automated)::

    static inline void NAME_kernel(const double *restrict in_wrist, const double *restrict in_swivel, ...,
                                   double *restrict out_shoulder, ...);   /* one entry */
    void NAME_batch(size_t n, const double *restrict in_wrist, ..., double *restrict out_shoulder, ...);

Every argument is an array of doubles, entries batch-first and contiguous (``in_wrist[3*i + k]``, the layout of a
C-contiguous NumPy array of shape (n, 3)); an input named in ``uniform`` is one entry shared by the whole batch
(the link lengths of an arm, say). A kernel with multivector inputs or outputs also has ``NAME_rows``, the
batch loop with those stored blade-first (:func:`rows`), and one compiled with ``reduce`` has ``NAME_reduce``,
which sums the outputs over groups of entries (:func:`reduction`). Booleans are doubles 0.0/1.0. The loop is branch-free (``select`` is a
conditional expression the compiler turns into a blend) and carries ``#pragma omp simd``; built with
``-O3 -fopenmp-simd -fno-math-errno`` (and ``-DCGALAB_LIBMVEC -fno-builtin-sin -fno-builtin-cos -lmvec``
on x86_64 glibc) sin, cos, acos ... are
glibc's vector versions, so no scalar libm call is left inside the loop.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

from cgalab.compiler.graph import Graph, check_kernel_name
from cgalab.errors import NotSupportedError, ParameterError

#: math functions with vector variants in glibc's libmvec (declared for ``omp simd`` when CGALAB_LIBMVEC)
VECTOR_MATH = ("sin", "cos", "tan", "asin", "acos", "atan", "atan2", "exp", "log", "pow")

_BINARY = {"add": "+", "sub": "-", "mul": "*", "div": "/"}
_COMPARE = {"lt": "<", "le": "<=", "gt": ">", "ge": ">=", "eq": "==", "ne": "!="}


def _literal(value: float) -> str:
    if value != value:
        return "(0.0/0.0)"
    if value in (float("inf"), float("-inf")):
        return "(1.0/0.0)" if value > 0 else "(-1.0/0.0)"
    text = repr(float(value))
    return f"({text})" if text.startswith("-") else text


# Booleans are doubles 0.0/1.0 and every choice is a conditional expression between doubles: mixing in C's
# int-valued comparisons (a & b of two tests) keeps gcc from vectorising the loop.
_FORMS = {
    "neg": "-{0}", "recip": "1.0 / {0}", "square": "{0} * {0}", "rsqrt": "1.0 / sqrt({0})", "abs": "fabs({0})",
    "floor": "floor({0})",
    "sign": "({0} > 0.0) ? 1.0 : (({0} < 0.0) ? -1.0 : 0.0)",
    "isfinite": "(fabs({0}) <= DBL_MAX) ? 1.0 : 0.0", "not": "1.0 - {0}",
    "and": "({0} != 0.0) ? {1} : 0.0", "or": "({0} != 0.0) ? 1.0 : {1}",
    "min": "({0} != {0}) ? {0} : (({0} < {1}) ? {0} : {1})",  # NaN propagates, as np.minimum
    "max": "({0} != {0}) ? {0} : (({0} > {1}) ? {0} : {1})",
    "select": "({0} != 0.0) ? {1} : {2}",
}


def expression(op: str, a: list[str]) -> str:
    """The C expression of one node over its argument names."""
    if op in _BINARY:
        return f"{a[0]} {_BINARY[op]} {a[1]}"
    if op in _COMPARE:
        return f"({a[0]} {_COMPARE[op]} {a[1]}) ? 1.0 : 0.0"
    if op in _FORMS:
        return _FORMS[op].format(*a)
    if op in ("sqrt", *VECTOR_MATH):
        return f"{op}({', '.join(a)})"
    raise NotSupportedError(f"the C emitter has no form for operation {op!r}")


def body(graph: Graph, indent: str = "    ") -> list[str]:
    """Straight-line statements computing every node into ``t<k>``, then the output stores."""
    sides = graph.straight_line(lambda leaf, index, flat: f"in_{leaf.name}[{flat}]", _literal, expression)
    lines = [f"{indent}const double t{k} = {side};" for k, side in enumerate(sides)]
    for leaf in graph.outputs:
        for position, k in enumerate(leaf.nodes):
            lines.append(f"{indent}out_{leaf.name}[{position}] = t{k};")
    return lines


def entry_size(shape: tuple[int, ...]) -> int:
    return math.prod(shape)


def _used_math(graph: Graph) -> list[str]:
    return sorted({node.op for node in graph.nodes if node.op in VECTOR_MATH})


def _parameters(graph: Graph) -> list[str]:
    """The pointer parameters of every function of the file: the inputs, then the outputs."""
    return ([f"const double *restrict in_{leaf.name}" for leaf in graph.inputs]
            + [f"double *restrict out_{leaf.name}" for leaf in graph.outputs])


def _check_inputs(graph: Graph, names: set[str], what: str, name: str) -> None:
    unknown = names - {leaf.name for leaf in graph.inputs}
    if unknown:
        raise ParameterError(f"{what} inputs {sorted(unknown)} are not inputs of {name}")


#: entries summed in one simd loop before they are added to the running total: the rounding error of a sum
#: of n terms grows like n / BLOCK + BLOCK / lanes instead of n / lanes
BLOCK = 1024


def reduction(graph: Graph, name: str, items: set[str], uniform: set[str]) -> list[str]:
    """``NAME_reduce``: for each of ``sets`` groups, the sum of the outputs over its ``n`` items.

    Inputs in ``items`` have ``sets * n`` entries (group after group); the others one entry per group, or one
    for all (``uniform``). Outputs have one entry per group. The sum runs in blocks of :data:`BLOCK` entries, each
    a ``#pragma omp simd reduction`` loop.
    """
    sizes = {leaf.name: entry_size(leaf.shape) for leaf in graph.inputs}

    def load(leaf, index, flat):
        return f"p_{leaf.name}[{sizes[leaf.name]}*i + {flat}]" if leaf.name in items else f"p_{leaf.name}[{flat}]"

    sides = graph.straight_line(load, _literal, expression)
    sums = [k for leaf in graph.outputs for k in leaf.nodes]
    totals = ", ".join(f"r{j} = 0.0" for j in range(len(sums)))
    partial = ", ".join(f"a{j} = 0.0" for j in range(len(sums)))
    params = _parameters(graph)
    lines = [f"void {name}_reduce(size_t sets, size_t n, {', '.join(params)})", "{",
             "    for (size_t s = 0; s < sets; s++) {"]
    for leaf in graph.inputs:
        offset = ("" if leaf.name in uniform else
                  f" + {sizes[leaf.name]}*n*s" if leaf.name in items else f" + {sizes[leaf.name]}*s")
        lines.append(f"        const double *restrict p_{leaf.name} = in_{leaf.name}{offset};")
    lines += [f"        double {totals};",
              f"        for (size_t b = 0; b < n; b += {BLOCK}) {{",
              f"            const size_t e = n - b < {BLOCK} ? n : b + {BLOCK};",
              f"            double {partial};",
              f"#pragma omp simd reduction(+:{', '.join(f'a{j}' for j in range(len(sums)))})",
              "            for (size_t i = b; i < e; i++) {"]
    lines += [f"                const double t{k} = {side};" for k, side in enumerate(sides)]
    lines += [f"                a{j} += t{k};" for j, k in enumerate(sums)]
    lines += ["            }"]
    lines += [f"            r{j} += a{j};" for j in range(len(sums))]
    lines += ["        }"]
    j = 0
    for leaf in graph.outputs:
        for position in range(len(leaf.nodes)):
            lines.append(f"        out_{leaf.name}[{len(leaf.nodes)}*s + {position}] = r{j};")
            j += 1
    lines += ["    }", "}", ""]
    return lines


def rows(graph: Graph, name: str, uniform: set[str]) -> list[str]:
    """``NAME_rows``: ``NAME_batch`` with the multivector inputs and outputs stored blade-first.

    A multivector of k blades is k rows of n coefficients (``x[k*n + i]``: a structure of arrays, the layout
    of cgalab's own multivectors), so the library passes its multivectors without transposing them; array
    inputs and outputs are entries one after another, as in ``NAME_batch``.
    """
    sizes = {leaf.name: entry_size(leaf.shape) for leaf in (*graph.inputs, *graph.outputs)}

    def load(leaf, index, flat):
        if leaf.name in uniform:
            return f"in_{leaf.name}[{flat}]"
        if leaf.kind == "multivector":
            return f"in_{leaf.name}[{flat}*n + i]"
        return f"in_{leaf.name}[{sizes[leaf.name]}*i + {flat}]"

    sides = graph.straight_line(load, _literal, expression)
    params = _parameters(graph)
    lines = [f"void {name}_rows(size_t n, {', '.join(params)})", "{", "#pragma omp simd",
             "    for (size_t i = 0; i < n; i++) {"]
    lines += [f"        const double t{k} = {side};" for k, side in enumerate(sides)]
    for leaf in graph.outputs:
        for position, k in enumerate(leaf.nodes):
            where = f"{position}*n + i" if leaf.kind == "multivector" else f"{sizes[leaf.name]}*i + {position}"
            lines.append(f"        out_{leaf.name}[{where}] = t{k};")
    lines += ["    }", "}", ""]
    return lines


def has_rows(graph: Graph) -> bool:
    """Whether the graph has multivector inputs or outputs (and so a ``NAME_rows`` loop)."""
    return any(leaf.kind == "multivector" for leaf in (*graph.inputs, *graph.outputs))


def emit(graph: Graph, name: str | None = None, uniform: Iterable[str] = (), reduce: Iterable[str] = ()) -> str:
    """The C99 source of ``graph``: ``NAME_kernel`` for one entry and ``NAME_batch`` over n entries.

    With multivector inputs or outputs, also ``NAME_rows`` (:func:`rows`); with ``reduce`` (the inputs that vary
    over the items of a sum), also ``NAME_reduce`` (:func:`reduction`).
    """
    name = check_kernel_name(name or graph.name)
    uniform, items = set(uniform), set(reduce)
    _check_inputs(graph, uniform, "uniform", name)
    _check_inputs(graph, items, "reduced", name)
    if uniform & items:
        raise ParameterError(f"inputs {sorted(uniform & items)} cannot be both uniform and summed over")
    params = _parameters(graph)
    declarations = "".join(f"#pragma omp declare simd notinbranch\n"
                           f"double {f}(double{', double' * (f in ('atan2', 'pow'))}) CGALAB_CONST;\n"
                           for f in _used_math(graph))
    doc = "\n".join(f" *   in  {leaf.name}: {entry_size(leaf.shape)} double(s) per entry"
                    + (f" ({' '.join(leaf.blades)})" if leaf.blades else "") for leaf in graph.inputs)
    doc += "\n" + "\n".join(f" *   out {leaf.name}: {entry_size(leaf.shape)} double(s) per entry"
                            + (f" ({' '.join(leaf.blades)})" if leaf.blades else "") for leaf in graph.outputs)
    offsets = [f"in_{leaf.name}" if leaf.name in uniform else f"in_{leaf.name} + {entry_size(leaf.shape)}*i"
               for leaf in graph.inputs]
    offsets += [f"out_{leaf.name} + {entry_size(leaf.shape)}*i" for leaf in graph.outputs]
    lines = [
        f"/* {name}: generated by cgalab.compile from a CGA algorithm. Dependency-free C99.",
        " * Arrays are entries one after another (batch-first, like a C-contiguous NumPy array).",
        doc,
        f" * uniform (one entry for the whole batch): {', '.join(sorted(uniform)) or 'none'}",
        " * Build: cc -std=c99 -O3 -march=native -fopenmp-simd -fno-math-errno -lm; on x86_64 glibc add",
        " * -DCGALAB_LIBMVEC -fno-builtin-sin -fno-builtin-cos ... -lmvec for vectorised sin, cos, acos.",
        " */",
        "#include <float.h>",
        "#include <math.h>",
        "#include <stddef.h>",
        "",
        "#if defined(CGALAB_LIBMVEC)",
        "/* glibc's libmvec has vector versions of these: let the simd loop call them. Build with",
        " * -fno-builtin-sin -fno-builtin-cos, or gcc fuses sin and cos into a scalar sincos. */",
        "#if defined(__GNUC__)",
        "#define CGALAB_CONST __attribute__((const))",
        "#else",
        "#define CGALAB_CONST",
        "#endif",
        declarations.rstrip("\n"),
        "#endif",
        "",
        f"static inline void {name}_kernel({', '.join(params)})",
        "{",
        *body(graph),
        "}",
        "",
        f"void {name}_batch(size_t n, {', '.join(params)})",
        "{",
        "#pragma omp simd",
        "    for (size_t i = 0; i < n; i++)",
        f"        {name}_kernel({', '.join(offsets)});",
        "}",
        "",
    ]
    if has_rows(graph):
        lines += rows(graph, name, uniform)
    if items:
        lines += reduction(graph, name, items, uniform)
    return "\n".join(lines)
