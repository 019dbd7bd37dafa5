"""CPython emitter: a kernel's loops as functions of an extension module (issue 17's small batches and single calls).

Through ctypes a call costs microseconds before the kernel starts (an ``ndarray.ctypes`` object per array, argument
conversion, in Python the outputs allocated and wrapped); the kernel itself takes nanoseconds an entry. This emitter
wraps a loop of :mod:`~cgalab.compiler.emit_c` (``NAME_batch``, ``NAME_rows`` or ``NAME_iterate``) in a module of
the same file with ``METH_FASTCALL`` functions::

    part(start, stop, [stride | steps,] *arrays)   the loop on entries [start, stop), the GIL released
    entry(*inputs)    -> tuple of outputs, or None     (the batch loop without uniform inputs)
    checked(*inputs)  -> the same, and None where an input is NaN or infinite

``part`` is how the C runner calls every batch: the arrays it has made (inputs then outputs, float64 and
C-contiguous; a misfit is a ValueError, never a write out of bounds), each moved by ``start`` entries, so that a
thread runs one part while the others run theirs.

``entry``: each input is a Python or NumPy float (an input of one number) or a float64 NumPy array of exactly the
entry's shape, C-contiguous, aligned and in native byte order; the kernel reads the array where it lies. Anything
else (a batch, a list, another dtype, a multivector) answers None, and the caller takes its general path, which
broadcasts, converts or raises the error that names the problem: the entry point is only ever a shortcut, never
a second set of rules. Outputs are new arrays of the entry's shape (float64, or bool for a boolean output) and
NumPy scalars for outputs of one number, as the general path returns them. ``NAME_batch(1, ...)`` computes the
entry (padded, as any last group: :data:`cgalab.compiler.emit_c.PAD`), so a single call gives the bits a batch
gives.

The module is built into the same library as its loop (one compile) with the interpreter's and NumPy's headers
(:func:`cgalab.compiler.jit.python_includes`); without them the runner calls the loops through ctypes.
"""

from __future__ import annotations

import hashlib
import platform
from collections.abc import Iterable

from cgalab.compiler.emit_c import entry_size
from cgalab.compiler.graph import Graph, Leaf


def module_name(name: str, source: str) -> str:
    """The extension module's name for kernel ``name`` of C ``source``: unique per source (two kernels of one
    name in one process are two modules)."""
    return f"cgalab_entry_{name}_{hashlib.sha256(source.encode()).hexdigest()[:16]}"


def emit(graph: Graph, name: str, loop_source: str, variant: str = "batch", uniform: Iterable[str] = ()
         ) -> tuple[str, str]:
    """(the C source of the extension module around ``loop_source``, which defines ``NAME_<variant>`` for the
    ``uniform`` inputs, its module name). The module has ``part`` (:func:`_part`) and, for the batch loop without
    uniform inputs, ``entry`` and ``checked``. The Python and NumPy versions are in the text, so the library's
    cache key changes with their ABI."""
    import numpy

    module = module_name(name, loop_source)
    single = variant == "batch" and not set(uniform)
    methods = [('"part"', "cgalab_part", "part(start, stop, [stride | steps,] *arrays): the loop on entries "
                                         "[start, stop) of the runner's checked arrays, the GIL released")]
    if single:
        methods += [('"entry"', "cgalab_call",
                     "entry(*inputs): the outputs of one entry, or None where the inputs are not one entry of float64"),
                    ('"checked"', "cgalab_checked", "checked(*inputs): entry(), and None where an input is not finite")]
    lines = [
        f"/* {module}: {name}_{variant} as CPython functions (cgalab.compiler.emit_cpython),",
        f" * built for CPython {platform.python_version()} and NumPy {numpy.__version__}. */",
        "#define PY_SSIZE_T_CLEAN",
        "#include <Python.h>",
        "#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION",
        "#include <numpy/arrayobject.h>",
        "#include <numpy/arrayscalars.h>",
        "",
        loop_source,
        "",
        *_part(graph, name, variant, set(uniform)),
    ]
    if single:
        lines += [
            *_READERS,
            *_entry(graph, name),
            "static PyObject *cgalab_call(PyObject *module, PyObject *const *args, Py_ssize_t nargs)",
            "{", "    (void) module;", "    return cgalab_run(args, nargs, 0);", "}", "",
            "static PyObject *cgalab_checked(PyObject *module, PyObject *const *args, Py_ssize_t nargs)",
            "{", "    (void) module;", "    return cgalab_run(args, nargs, 1);", "}", "",
        ]
    lines += ["static PyMethodDef cgalab_methods[] = {"]
    lines += [f'    {{{key}, (PyCFunction) (void (*)(void)) {function}, METH_FASTCALL, "{doc}"}},'
              for key, function, doc in methods]
    lines += [
        "    {NULL, NULL, 0, NULL}",
        "};", "",
        f'static struct PyModuleDef cgalab_module = {{PyModuleDef_HEAD_INIT, "{module}", NULL, -1, cgalab_methods,',
        "                                            NULL, NULL, NULL, NULL};", "",
        f"PyMODINIT_FUNC PyInit_{module}(void)",
        "{", "    import_array();", "    return PyModule_Create(&cgalab_module);", "}", "",
    ]
    return "\n".join(lines), module


def _part(graph: Graph, name: str, variant: str, uniform: set[str]) -> list[str]:
    """``cgalab_part``: ``NAME_<variant>`` on entries [start, stop) of arrays the runner has made (float64,
    C-contiguous; outputs writable), each address moved by ``start`` entries, with the GIL released. ctypes would
    cost an ``ndarray.ctypes`` object per array per call (microseconds each): the price of a small batch. Arrays
    that are not float64, contiguous or long enough are a ValueError, so that no misuse writes out of bounds."""
    extra = {"rows": "stride", "iterate": "steps"}.get(variant)
    leaves = [(leaf, "in") for leaf in graph.inputs] + [(leaf, "out") for leaf in graph.outputs]
    count = 2 + (extra is not None) + len(leaves)
    lines = ["static int cgalab_operand(PyObject *value, int writable, size_t doubles, double **into)", "{",
             "    if (!PyArray_Check(value) || PyArray_TYPE((PyArrayObject *) value) != NPY_DOUBLE",
             "        || !PyArray_IS_C_CONTIGUOUS((PyArrayObject *) value)",
             "        || (writable && !PyArray_ISWRITEABLE((PyArrayObject *) value))",
             "        || (size_t) PyArray_NBYTES((PyArrayObject *) value) < doubles * sizeof(double)) {",
             '        PyErr_SetString(PyExc_ValueError, "part: an array is not float64, contiguous, writable or long '
             'enough");',
             "        return 0;", "    }",
             "    *into = (double *) PyArray_DATA((PyArrayObject *) value);", "    return 1;", "}", "",
             "static PyObject *cgalab_part(PyObject *module, PyObject *const *args, Py_ssize_t nargs)", "{",
             "    (void) module;",
             f"    if (nargs != {count}) {{",
             f'        PyErr_SetString(PyExc_TypeError, "part takes {count} arguments");', "        return NULL;",
             "    }",
             "    const size_t start = PyLong_AsSize_t(args[0]), stop = PyLong_AsSize_t(args[1]);",
             f"    const size_t extra = {'PyLong_AsSize_t(args[2])' if extra else '0'};",
             "    if (PyErr_Occurred()) return NULL;",
             "    if (stop < start) {",
             '        PyErr_SetString(PyExc_ValueError, "part: stop < start");', "        return NULL;", "    }",
             "    (void) extra;"]
    first = 3 if extra else 2
    for k, (leaf, side) in enumerate(leaves):
        size = entry_size(leaf.shape)
        if side == "in" and leaf.name in uniform:
            doubles, offset = f"{size}", "0"
        elif variant == "rows" and leaf.kind == "multivector":  # blade-first rows of length stride
            doubles, offset = f"{size} * extra", "start"
        else:
            doubles, offset = f"stop * {size}", f"start * {size}"
        lines += [f"    double *a{k};",
                  f"    if (!cgalab_operand(args[{first + k}], {int(side == 'out')}, {doubles}, &a{k})) return NULL;",
                  f"    a{k} += {offset};"]
    arguments = ", ".join(["stop - start"] + (["extra"] if extra else []) + [f"a{k}" for k in range(len(leaves))])
    lines += ["    Py_BEGIN_ALLOW_THREADS",
              f"    {name}_{variant}({arguments});",
              "    Py_END_ALLOW_THREADS",
              "    Py_RETURN_NONE;", "}", ""]
    return lines


# The argument readers: 1 with the entry's numbers in place (``*into`` pointing at them), 0 for "not one entry of
# float64" (no exception set: the caller goes its general way).
_READERS = [
    "static int cgalab_finite(const double *x, npy_intp size)",
    "{",
    "    for (npy_intp k = 0; k < size; k++)",
    "        if (!(fabs(x[k]) <= DBL_MAX)) return 0;",
    "    return 1;",
    "}",
    "",
    "static int cgalab_number(PyObject *value, double *scratch, const double **into, int finite)",
    "{",
    "    if (PyFloat_Check(value)) {",
    "        *scratch = PyFloat_AS_DOUBLE(value);",
    "    } else if (PyLong_CheckExact(value)) {",
    "        *scratch = PyLong_AsDouble(value);",
    "        if (*scratch == -1.0 && PyErr_Occurred()) { PyErr_Clear(); return 0; }",
    "    } else if (PyArray_CheckExact(value) && PyArray_NDIM((PyArrayObject *) value) == 0",
    "               && PyArray_TYPE((PyArrayObject *) value) == NPY_DOUBLE",
    "               && PyArray_ISNOTSWAPPED((PyArrayObject *) value)) {",
    "        *scratch = *(const double *) PyArray_DATA((PyArrayObject *) value);",
    "    } else {",
    "        return 0;",
    "    }",
    "    *into = scratch;",
    "    return !finite || cgalab_finite(scratch, 1);",
    "}",
    "",
    "static int cgalab_array(PyObject *value, int ndim, const npy_intp *shape, const double **into, int finite)",
    "{",
    "    if (!PyArray_CheckExact(value)) return 0;",
    "    PyArrayObject *array = (PyArrayObject *) value;",
    "    if (PyArray_TYPE(array) != NPY_DOUBLE || PyArray_NDIM(array) != ndim || !PyArray_ISCARRAY_RO(array)",
    "        || !PyArray_ISNOTSWAPPED(array)) return 0;",
    "    npy_intp size = 1;",
    "    for (int k = 0; k < ndim; k++) {",
    "        if (PyArray_DIM(array, k) != shape[k]) return 0;",
    "        size *= shape[k];",
    "    }",
    "    *into = (const double *) PyArray_DATA(array);",
    "    return !finite || cgalab_finite(*into, size);",
    "}",
    "",
    "static PyObject *cgalab_scalar(double value, int boolean)",
    "{",
    "    if (boolean) {",
    "        PyObject *answer = value != 0.0 ? PyArrayScalar_True : PyArrayScalar_False;",
    "        Py_INCREF(answer);",
    "        return answer;",
    "    }",
    "    PyObject *answer = PyArrayScalar_New(Double);",
    "    if (answer) PyArrayScalar_ASSIGN(answer, Double, value);",
    "    return answer;",
    "}",
    "",
]


def _dims(leaf: Leaf) -> str:
    return "{" + ", ".join(map(str, leaf.shape or (1,))) + "}"


def _entry(graph: Graph, name: str) -> list[str]:
    """``cgalab_run``: read the inputs, allocate the outputs, ``NAME_batch(1, ...)``, the outputs as a tuple."""
    inputs, outputs = graph.inputs, graph.outputs
    lines = ["static PyObject *cgalab_run(PyObject *const *args, Py_ssize_t nargs, int finite)", "{",
             f"    if (nargs != {len(inputs)}) Py_RETURN_NONE;"]
    for k, leaf in enumerate(inputs):
        lines.append(f"    const double *in{k};")
        if leaf.shape:
            lines += [f"    static const npy_intp shape_in{k}[] = {_dims(leaf)};",
                      f"    if (!cgalab_array(args[{k}], {len(leaf.shape)}, shape_in{k}, &in{k}, finite))",
                      "        Py_RETURN_NONE;"]
        else:
            lines += [f"    double scratch_in{k};",
                      f"    if (!cgalab_number(args[{k}], &scratch_in{k}, &in{k}, finite)) Py_RETURN_NONE;"]
    # outputs: a float array's numbers are written where the new array holds them; a boolean or one-number
    # output goes through doubles on the stack (the kernel's booleans are 0.0 / 1.0)
    lines.append(f"    PyObject *made[{len(outputs)}] = {{NULL}};")
    for k, leaf in enumerate(outputs):
        if leaf.shape and leaf.dtype != "b":
            lines += [f"    static npy_intp shape_out{k}[] = {_dims(leaf)};",
                      f"    made[{k}] = PyArray_SimpleNew({len(leaf.shape)}, shape_out{k}, NPY_DOUBLE);",
                      f"    if (!made[{k}]) goto fail;",
                      f"    double *out{k} = (double *) PyArray_DATA((PyArrayObject *) made[{k}]);"]
        else:
            lines.append(f"    double out{k}[{entry_size(leaf.shape)}];")
    arguments = ", ".join([f"in{k}" for k in range(len(inputs))] + [f"out{k}" for k in range(len(outputs))])
    lines.append(f"    {name}_batch(1, {arguments});")
    for k, leaf in enumerate(outputs):
        if not leaf.shape:
            lines += [f"    made[{k}] = cgalab_scalar(out{k}[0], {int(leaf.dtype == 'b')});",
                      f"    if (!made[{k}]) goto fail;"]
        elif leaf.dtype == "b":
            lines += [f"    static npy_intp shape_out{k}[] = {_dims(leaf)};",
                      f"    made[{k}] = PyArray_SimpleNew({len(leaf.shape)}, shape_out{k}, NPY_BOOL);",
                      f"    if (!made[{k}]) goto fail;",
                      f"    for (npy_intp i = 0; i < {entry_size(leaf.shape)}; i++)",
                      f"        ((npy_bool *) PyArray_DATA((PyArrayObject *) made[{k}]))[i] = out{k}[i] != 0.0;"]
    lines += [f"    PyObject *answer = PyTuple_New({len(outputs)});",
              "    if (!answer) goto fail;",
              f"    for (int k = 0; k < {len(outputs)}; k++) PyTuple_SET_ITEM(answer, k, made[k]);",
              "    return answer;",
              "fail:",
              f"    for (int k = 0; k < {len(outputs)}; k++) Py_XDECREF(made[k]);",
              "    return NULL;", "}", ""]
    return lines
