"""C99 emitter: a dependency-free, header-only kernel and a vectorisable batch loop (thesis sec. 7.3.2).

The output is one file a user can copy into a project (the Maple route of the thesis, automated)::

    static inline void NAME_kernel(const double *restrict in_wrist, const double *restrict in_swivel, ...,
                                   double *restrict out_shoulder, ...);   /* one entry */
    void NAME_batch(size_t n, const double *restrict in_wrist, ..., double *restrict out_shoulder, ...);

Every argument is an array of doubles, entries batch-first and contiguous (``in_wrist[3*i + k]``, the layout of a
C-contiguous NumPy array of shape (n, 3)); an input named in ``uniform`` is one entry shared by the whole batch
(the link lengths of an arm, say). A kernel with multivector inputs or outputs also has ``NAME_rows``, the
batch loop with those stored blade-first (:func:`rows`), and one compiled with ``reduce`` has ``NAME_reduce``,
which sums the outputs over groups of entries (:func:`reduction`). Booleans are doubles 0.0/1.0. The loop is
branch-free (``select`` is a
conditional expression the compiler turns into a blend) and carries ``#pragma omp simd``; built with
``-O3 -fopenmp-simd -fno-math-errno -fno-trapping-math`` (and
``-DCGALAB_LIBMVEC -fno-builtin-sin -fno-builtin-cos -lmvec``
on x86_64 glibc) sin, cos, acos ... are
glibc's vector versions, so no scalar libm call is left inside the loop.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

from cgalab.compiler.graph import Graph, Leaf, check_kernel_name
from cgalab.compiler.targets import C
from cgalab.errors import ParameterError

#: math functions with vector variants in glibc's libmvec (declared for ``omp simd`` when CGALAB_LIBMVEC)
VECTOR_MATH = ("sin", "cos", "tan", "asin", "acos", "atan", "atan2", "exp", "log", "pow")


def body(graph: Graph, indent: str = "    ") -> list[str]:
    """Straight-line statements computing every node into ``t<k>``, then the output stores."""
    sides = C.sides(graph)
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
    return [f"const double *restrict in_{leaf.name}" for leaf in graph.inputs] + [
        f"double *restrict out_{leaf.name}" for leaf in graph.outputs
    ]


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

    sides = C.sides(graph, load)
    sums = [k for leaf in graph.outputs for k in leaf.nodes]
    totals = ", ".join(f"r{j} = 0.0" for j in range(len(sums)))
    partial = ", ".join(f"a{j} = 0.0" for j in range(len(sums)))
    params = _parameters(graph)
    lines = [
        f"void {name}_reduce(size_t sets, size_t n, {', '.join(params)})",
        "{",
        "    for (size_t s = 0; s < sets; s++) {",
    ]
    for leaf in graph.inputs:
        offset = (
            ""
            if leaf.name in uniform
            else f" + {sizes[leaf.name]}*n*s"
            if leaf.name in items
            else f" + {sizes[leaf.name]}*s"
        )
        lines.append(f"        const double *restrict p_{leaf.name} = in_{leaf.name}{offset};")
    lines += [
        f"        double {totals};",
        f"        for (size_t b = 0; b < n; b += {BLOCK}) {{",
        f"            const size_t e = n - b < {BLOCK} ? n : b + {BLOCK};",
        f"            double {partial};",
        f"#pragma omp simd reduction(+:{', '.join(f'a{j}' for j in range(len(sums)))})",
        "            for (size_t i = b; i < e; i++) {",
    ]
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


#: entries per block of the batch loops: inputs and outputs of more than :data:`INTERLEAVED` numbers per entry
#: are transposed into block buffers (``bin_x[k][i]``), so that the simd loop reads and writes unit-stride
#: columns. gcc vectorises interleaved accesses of up to 4 numbers an entry (a vector of 3) in place, slightly
#: faster than the copy, but not a stride of 7 (a joint vector): that loop would run scalar, ~2.8x slower.
ENTRIES = 64
INTERLEAVED = 4
#: a block's entries, m, are whole groups of CGALAB_PAD (``_padded`` calls the blocks so); said in the code as a
#: mask, the vectoriser knows it and emits no scalar remainder of the simd loop. That remainder never ran, yet it
#: was a second copy of each body to compile: a 4,000-line IK step built in 20 s, now in 5 s
_WHOLE_GROUPS = "~(size_t) (CGALAB_PAD - 1)"
#: a loop body of more than this many operations is cut into several simd loops over the same block, the values
#: that cross a cut kept in a spill buffer (``spill[slot][i]``): gcc's register allocation grows faster than
#: linearly with a body's size (a 9,000-operation IK step took 2 minutes to build in one piece)
CHUNK = 800


def _layout(leaf, rows_layout: bool, uniform: set[str]) -> str:
    """How a loop reaches a leaf: "uniform" (one entry), "rows" (blade-first multivector), "column" (one number
    per entry), "strided" (a few numbers per entry, read in place) or "block" (transposed into a block buffer)."""
    if leaf.name in uniform:
        return "uniform"
    if rows_layout and leaf.kind == "multivector":
        return "rows"
    size = entry_size(leaf.shape)
    return "column" if size == 1 else "strided" if size <= INTERLEAVED else "block"


def _element(prefix: str, leaf, size: int, rows_layout: bool) -> str:
    """Number ``k`` of entry ``s + i`` of a leaf in the caller's array (what a block buffer is copied from/to)."""
    if rows_layout and leaf.kind == "multivector":
        return f"{prefix}_{leaf.name}[k*stride + s + i]"
    return f"{prefix}_{leaf.name}[s + i]" if size == 1 else f"{prefix}_{leaf.name}[{size}*(s + i) + k]"


def loop(
    graph: Graph, name: str, uniform: set[str], rows_layout: bool, carry: dict[str, str] | None = None
) -> list[str]:
    """A batch loop over blocks of :data:`ENTRIES` entries, each an ``omp simd`` loop over unit-stride columns.

    ``rows_layout``: multivector leaves are blade-first (``NAME_rows``), else every leaf is entries first
    (``NAME_batch``). ``carry`` (output -> input of the same size) makes ``NAME_iterate``: each entry's outputs
    feed its inputs ``steps`` times over (the carried values stay in the block buffers between steps) before the
    outputs are stored.
    """
    sizes = {("in", leaf.name): entry_size(leaf.shape) for leaf in graph.inputs}  # an input and an output
    sizes.update({("out", leaf.name): entry_size(leaf.shape) for leaf in graph.outputs})  # may share a name
    iterate = carry is not None
    carry = carry or {}
    kinds = {
        leaf.name: ("block" if iterate and leaf.name not in uniform else _layout(leaf, rows_layout, uniform))
        for leaf in graph.inputs
    }
    out_kinds = {leaf.name: "block" if iterate else _layout(leaf, rows_layout, set()) for leaf in graph.outputs}
    fed = set(carry)  # outputs written straight into their input's block buffer

    def reach(kind: str, prefix: str, leaf_name: str, flat: int) -> str:
        return {
            "uniform": f"{prefix}_{leaf_name}[{flat}]",
            "strided": f"{prefix}_{leaf_name}[{sizes[prefix, leaf_name]}*(s + i) + {flat}]",
            "rows": f"{prefix}_{leaf_name}[{flat}*stride + s + i]",
            "column": f"{prefix}_{leaf_name}[s + i]",
            "block": f"b{prefix}_{leaf_name}[{flat}][i]",
        }[kind]

    sides = C.sides(graph, lambda leaf, index, flat: reach(kinds[leaf.name], "in", leaf.name, flat))
    params = _parameters(graph)
    function = f"{name}_{'iterate' if iterate else 'rows' if rows_layout else 'batch'}"
    blocks = f"{function}_blocks"
    head = (
        f"static void {blocks}(size_t n, size_t steps, "
        if iterate
        else f"static void {blocks}(size_t n, size_t stride, "
        if rows_layout
        else f"static void {blocks}(size_t n, "
    )
    stride = "size_t stride, " if rows_layout else ""  # (the rows' length: n for a whole batch, more for a part)
    lines = [head + ", ".join(params) + ")", "{"]
    buffers = [(f"bin_{leaf.name}", sizes["in", leaf.name]) for leaf in graph.inputs if kinds[leaf.name] == "block"]
    buffers += [
        (f"bout_{leaf.name}", sizes["out", leaf.name])
        for leaf in graph.outputs
        if out_kinds[leaf.name] == "block" and leaf.name not in fed
    ]
    indent = "            " if iterate else "        "
    stores = [
        (
            f"bin_{carry[leaf.name]}[{position}][i]"
            if leaf.name in fed
            else reach(out_kinds[leaf.name], "out", leaf.name, position),
            k,
        )
        for leaf in graph.outputs
        for position, k in enumerate(leaf.nodes)
    ]
    loops, slots = simd_loops(graph, sides, stores, indent)
    parts: list[str] = []
    if len(loops) == 1:  # the buffers on the stack, the loop inline
        lines += [f"    double {buffer}[{size}][{ENTRIES}];" for buffer, size in buffers]
        body = loops[0]
    else:  # one function a loop (gcc allocates registers per function), the buffers in one workspace
        buffers.append(("spill", slots))
        rows_of = f"    const size_t E = n < {ENTRIES} ? n : {ENTRIES};  /* entries a block row holds */"
        views, offset = [rows_of], 0
        for buffer, size in buffers:
            views.append(f"    double (*{buffer})[E] = (double (*)[E]) (work + {offset}*E);")
            offset += size
        arguments = ", ".join(_names(graph))
        body = []
        for c, part in enumerate(loops):
            parts += [
                f"static CGALAB_NOINLINE void {function}_{c}(size_t n, {stride}size_t s, size_t m, "
                f"double *restrict work, {', '.join(params)})",
                "{",
                *views,
                "    (void) n; (void) s;",
                f"    m &= {_WHOLE_GROUPS};  /* (m is: the vectoriser then emits no scalar remainder) */",
                *(line[len(indent) - 4 :] if line.startswith(indent) else line for line in part),
                "}",
                "",
            ]
            body.append(f"{indent}{function}_{c}(n, {'stride, ' if rows_layout else ''}s, m, work, {arguments});")
        lines += [
            "    if (!n) return;",
            rows_of,
            f"    double *work = malloc(sizeof(double) * {offset} * E);",
            "    if (!work) return;",
            *views[1:],
        ]
    lines += [
        f"    for (size_t s = 0; s < n; s += {ENTRIES}) {{",
        f"        const size_t m = (n - s < {ENTRIES} ? n - s : {ENTRIES}) & {_WHOLE_GROUPS};",
    ]
    for leaf in graph.inputs:
        if kinds[leaf.name] == "block":
            size = sizes["in", leaf.name]
            source = _element("in", leaf, size, rows_layout)
            lines += [
                "        for (size_t i = 0; i < m; i++)",
                f"            for (size_t k = 0; k < {size}; k++) bin_{leaf.name}[k][i] = {source};",
            ]
    if iterate:
        lines.append("        for (size_t step = 0; step < steps; step++) {")
    lines += body
    if iterate:
        lines.append("        }")
    for leaf in graph.outputs:
        if out_kinds[leaf.name] == "block":
            size, buffer = (
                sizes["out", leaf.name],
                f"bin_{carry[leaf.name]}" if leaf.name in fed else f"bout_{leaf.name}",
            )
            target = _element("out", leaf, size, rows_layout)
            lines += [
                "        for (size_t i = 0; i < m; i++)",
                f"            for (size_t k = 0; k < {size}; k++) {target} = {buffer}[k][i];",
            ]
    lines += ["    }"] + (["    free(work);"] if parts else []) + ["}", ""]
    return parts + lines + _padded(graph, function, blocks, params, kinds, rows_layout, iterate)


#: a batch is computed in groups of this many entries: a last group of fewer is copied into buffers of this many
#: (the last entry repeated) and computed whole, so that every entry goes through the simd loop's vector body and
#: never its scalar remainder, whose sin, atan2 ... (scalar libm, not libmvec) round differently. An entry's
#: result is then the same bits whatever the batch around it: one call, any part a thread or a Dask chunk gets.
#: 8 doubles is the widest vector (AVX-512) and the default; the build may set a machine's own vector length
#: (``-DCGALAB_PAD=4`` for 256-bit vectors: :func:`cgalab.compiler.jit.build_flags`), which halves a single call.
PAD = 8


def _padded(
    graph: Graph, function: str, blocks: str, params: list[str], kinds: dict[str, str], rows_layout: bool, iterate: bool
) -> list[str]:
    """``function``: :data:`PAD`-multiples of entries through ``blocks`` in place, the rest through padded copies."""
    sizes = [(leaf, "in", entry_size(leaf.shape)) for leaf in graph.inputs if kinds[leaf.name] != "uniform"] + [
        (leaf, "out", entry_size(leaf.shape)) for leaf in graph.outputs
    ]
    extra = "size_t steps, " if iterate else "size_t stride, " if rows_layout else ""
    lines = [
        f"void {function}(size_t n, {extra}{', '.join(params)})",
        "{",
        "    const size_t full = n - n % CGALAB_PAD;",
        f"    if (full) {blocks}(full, {'steps, ' if iterate else 'stride, ' if rows_layout else ''}"
        + ", ".join(_names(graph))
        + ");",
        "    if (full == n) return;",
        "    const size_t r = n - full;",
    ]

    def at(leaf: Leaf, prefix: str, size: int, entry: str, padded: bool) -> str:
        array = f"p{prefix}_{leaf.name}" if padded else f"{prefix}_{leaf.name}"
        if rows_layout and leaf.kind == "multivector":
            return f"{array}[k*CGALAB_PAD + {entry}]" if padded else f"{array}[k*stride + ({entry})]"
        return f"{array}[{size}*({entry}) + k]"

    for leaf, prefix, size in sizes:
        lines.append(f"    double p{prefix}_{leaf.name}[CGALAB_PAD * {size}];")
    for leaf, prefix, size in sizes:
        if prefix == "in":
            lines += [
                "    for (size_t i = 0; i < CGALAB_PAD; i++)",
                f"        for (size_t k = 0; k < {size}; k++) {at(leaf, 'in', size, 'i', True)} = "
                f"{at(leaf, 'in', size, 'full + (i < r ? i : r - 1)', False)};",
            ]
    arguments = [f"pin_{leaf.name}" if kinds[leaf.name] != "uniform" else f"in_{leaf.name}" for leaf in graph.inputs]
    arguments += [f"pout_{leaf.name}" for leaf in graph.outputs]
    lines.append(
        f"    {blocks}(CGALAB_PAD, {'steps, ' if iterate else 'CGALAB_PAD, ' if rows_layout else ''}"
        + ", ".join(arguments)
        + ");"
    )
    for leaf, prefix, size in sizes:
        if prefix == "out":
            lines += [
                "    for (size_t i = 0; i < r; i++)",
                f"        for (size_t k = 0; k < {size}; k++) "
                f"{at(leaf, 'out', size, 'full + i', False)} = {at(leaf, 'out', size, 'i', True)};",
            ]
    return lines + ["}", ""]


def _names(graph: Graph) -> list[str]:
    """The argument names of every function of the file, inputs then outputs (as :func:`_parameters` declares them)."""
    return [f"in_{leaf.name}" for leaf in graph.inputs] + [f"out_{leaf.name}" for leaf in graph.outputs]


def simd_loops(
    graph: Graph, sides: list[str], stores: list[tuple[str, int]], indent: str
) -> tuple[list[list[str]], int]:
    """The ``omp simd`` loop(s) over the block computing every node (``sides``) and the ``stores`` (target,
    node): one loop, or for a body of more than :data:`CHUNK` operations several, each value used after its own
    loop passed on in a slot of ``spill`` (slots reused once a value's last loop is done; inputs and constants
    are read again instead). Returns the loops' lines and the number of slots."""
    cheap = {k for k, node in enumerate(graph.nodes) if node.op in ("input", "const")}
    work = [k for k in range(len(sides)) if k not in cheap]
    if len(work) <= CHUNK:
        lines = ["#pragma omp simd", f"{indent}for (size_t i = 0; i < m; i++) {{"]
        lines += [f"{indent}    const double t{k} = {side};" for k, side in enumerate(sides)]
        lines += [f"{indent}    {target} = t{k};" for target, k in stores]
        return [lines + [f"{indent}}}"]], 0
    chunk_of = {k: position // CHUNK for position, k in enumerate(work)}
    last = (len(work) - 1) // CHUNK
    last_use: dict[int, int] = {}
    for k in work:
        for a in graph.nodes[k].args:
            if a not in cheap:
                last_use[a] = max(last_use.get(a, 0), chunk_of[k])
    for _, k in stores:
        if k not in cheap:
            last_use[k] = last
    slot: dict[int, int] = {}
    free: list[int] = []
    slots = 0
    loops: list[list[str]] = []
    for c in range(last + 1):
        mine = work[c * CHUNK : (c + 1) * CHUNK]
        used = sorted({a for k in mine for a in graph.nodes[k].args} | ({k for _, k in stores} if c == last else set()))
        lines = ["#pragma omp simd", f"{indent}for (size_t i = 0; i < m; i++) {{"]
        for a in used:
            if a in cheap:
                lines.append(f"{indent}    const double t{a} = {sides[a]};")
            elif chunk_of[a] < c:
                lines.append(f"{indent}    const double t{a} = spill[{slot[a]}][i];")
        lines += [f"{indent}    const double t{k} = {sides[k]};" for k in mine]
        for a in used:  # values whose last loop this is give their slots back (read above, before any write)
            if a in slot and last_use[a] == c:
                free.append(slot.pop(a))
        for k in mine:
            if last_use.get(k, c) > c:
                if free:
                    slot[k] = free.pop()
                else:
                    slot[k], slots = slots, slots + 1
                lines.append(f"{indent}    spill[{slot[k]}][i] = t{k};")
        if c == last:
            lines += [f"{indent}    {target} = t{k};" for target, k in stores]
        loops.append(lines + [f"{indent}}}"])
    return loops, slots


def rows(graph: Graph, name: str, uniform: set[str]) -> list[str]:
    """``NAME_rows``: ``NAME_batch`` with the multivector inputs and outputs stored blade-first.

    A multivector of k blades is k rows of coefficients (``x[k*stride + i]``: a structure of arrays, the layout
    of cgalab's own multivectors), so the library passes its multivectors without transposing them; array
    inputs and outputs are entries one after another, as in ``NAME_batch``. ``NAME_rows(n, stride, ...)``:
    ``stride`` is the rows' length (n for a whole batch; a part of a batch passes its first entry's addresses and
    the whole batch's length).
    """
    return loop(graph, name, uniform, rows_layout=True)


def check_carry(graph: Graph, carry: dict[str, str]) -> None:
    """``carry`` maps outputs to inputs of the same entry size (what :func:`loop` feeds back)."""
    inputs = {leaf.name: leaf for leaf in graph.inputs}
    outputs = {leaf.name: leaf for leaf in graph.outputs}
    for out, into in carry.items():
        if out not in outputs or into not in inputs:
            raise ParameterError(
                f"carry maps outputs to inputs: {out!r} -> {into!r} is not an output and an "
                f"input of {graph.name} (outputs {sorted(outputs)}, inputs {sorted(inputs)})"
            )
        if entry_size(outputs[out].shape) != entry_size(inputs[into].shape):
            raise ParameterError(
                f"carry {out!r} -> {into!r}: entry shapes {outputs[out].shape} and {inputs[into].shape} differ"
            )
    if len(set(carry.values())) != len(carry):
        raise ParameterError(f"carry feeds one input from two outputs: {carry}")


def has_rows(graph: Graph) -> bool:
    """Whether the graph has multivector inputs or outputs (and so a ``NAME_rows`` loop)."""
    return any(leaf.kind == "multivector" for leaf in (*graph.inputs, *graph.outputs))


def emit(
    graph: Graph,
    name: str | None = None,
    uniform: Iterable[str] = (),
    reduce: Iterable[str] = (),
    carry: dict[str, str] | None = None,
    only: str | None = None,
) -> str:
    """The C99 source of ``graph``: ``NAME_kernel`` for one entry and ``NAME_batch`` over n entries.

    With multivector inputs or outputs, also ``NAME_rows`` (:func:`rows`); with ``reduce`` (the inputs that vary
    over the items of a sum), also ``NAME_reduce`` (:func:`reduction`); with ``carry`` (outputs fed back into
    inputs), also ``NAME_iterate(n, steps, ...)`` (:func:`loop`), the kernel applied ``steps`` times per entry.
    ``only`` (``"batch"``, ``"rows"``, ``"iterate"`` or ``"reduce"``): that loop alone (what a build for one call
    needs: a big kernel's loops each take a while to compile).
    """
    name = check_kernel_name(name or graph.name)
    uniform, items = set(uniform), set(reduce)
    _check_inputs(graph, uniform, "uniform", name)
    _check_inputs(graph, items, "reduced", name)
    if uniform & items:
        raise ParameterError(f"inputs {sorted(uniform & items)} cannot be both uniform and summed over")
    params = _parameters(graph)
    declarations = "".join(
        f"#pragma omp declare simd notinbranch\n"
        f"double {f}(double{', double' * (f in ('atan2', 'pow'))}) CGALAB_CONST;\n"
        for f in _used_math(graph)
    )
    doc = "\n".join(
        f" *   in  {leaf.name}: {entry_size(leaf.shape)} double(s) per entry"
        + (f" ({' '.join(leaf.blades)})" if leaf.blades else "")
        for leaf in graph.inputs
    )
    doc += "\n" + "\n".join(
        f" *   out {leaf.name}: {entry_size(leaf.shape)} double(s) per entry"
        + (f" ({' '.join(leaf.blades)})" if leaf.blades else "")
        for leaf in graph.outputs
    )
    lines = [
        f"/* {name}: generated by cgalab.compile from a CGA algorithm. Dependency-free C99.",
        " * Arrays are entries one after another (batch-first, like a C-contiguous NumPy array).",
        doc,
        f" * uniform (one entry for the whole batch): {', '.join(sorted(uniform)) or 'none'}",
        " * Build: cc -std=c99 -O3 -march=native -fopenmp-simd -fno-math-errno -fno-trapping-math -lm; on x86_64 glibc"
        " add",
        " * -DCGALAB_LIBMVEC -fno-builtin-sin -fno-builtin-cos ... -lmvec for vectorised sin, cos, acos.",
        " */",
        "#include <float.h>",
        "#include <math.h>",
        "#include <stddef.h>",
        "#include <stdlib.h>",
        "",
        "/* a last group of fewer entries is computed padded to this many: the vector length, or a multiple */",
        "#ifndef CGALAB_PAD",
        f"#define CGALAB_PAD {PAD}",
        "#endif",
        f"#if CGALAB_PAD < 1 || (CGALAB_PAD & (CGALAB_PAD - 1)) || {ENTRIES} % CGALAB_PAD",
        f"#error CGALAB_PAD is a power of two that divides {ENTRIES} (the entries of a block are whole groups of it)",
        "#endif",
        "",
        "#if defined(__GNUC__)",
        "#define CGALAB_NOINLINE __attribute__((noinline))",
        "#else",
        "#define CGALAB_NOINLINE",
        "#endif",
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
    ]
    if only is None:
        lines += [f"static inline void {name}_kernel({', '.join(params)})", "{", *body(graph), "}", ""]
    if only in (None, "batch"):
        lines += loop(graph, name, uniform, rows_layout=False)
    if has_rows(graph) and only in (None, "rows"):
        lines += rows(graph, name, uniform)
    if carry is not None:
        check_carry(graph, carry)
        if uniform & set(carry.values()):
            raise ParameterError(f"carried inputs {sorted(uniform & set(carry.values()))} cannot be uniform")
        if only in (None, "iterate"):
            lines += loop(graph, name, uniform, rows_layout=False, carry=carry)
    if items and only in (None, "reduce"):
        lines += reduction(graph, name, items, uniform)
    return "\n".join(lines)
