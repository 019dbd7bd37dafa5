"""CPython emitter: a kernel's one-entry call as a function of an extension module (issue 17's single calls).

One target per call through ctypes costs microseconds before the kernel starts (an address per array, argument
conversion, the outputs allocated and wrapped in Python); the kernel itself takes tens of nanoseconds. This
emitter wraps the batch loop ``NAME_batch`` (:mod:`~cgalab.compiler.emit_c`) of the same file in a module with
two ``METH_FASTCALL`` functions::

    entry(*inputs)    -> tuple of outputs, or None
    checked(*inputs)  -> the same, and None where an input is NaN or infinite

Each input is a Python or NumPy float (an input of one number) or a float64 NumPy array of exactly the entry's
shape, C-contiguous, aligned and in native byte order; the kernel reads the array where it lies. Anything else
(a batch, a list, another dtype, a multivector) answers None, and the caller takes its general path, which
broadcasts, converts or raises the error that names the problem: the entry point is only ever a shortcut, never
a second set of rules. Outputs are new arrays of the entry's shape (float64, or bool for a boolean output) and
NumPy scalars for outputs of one number, as the general path returns them. ``NAME_batch(1, ...)`` computes the
entry, so a single call gives the bits a batch gives for that entry's position in a block.

The module is built into the same library as the batch loop (one compile) with the interpreter's and NumPy's
headers (:func:`cgalab.compiler.jit.python_includes`).
"""

from __future__ import annotations

import hashlib
import platform

from cgalab.compiler.emit_c import entry_size
from cgalab.compiler.graph import Graph, Leaf


def module_name(name: str, source: str) -> str:
    """The extension module's name for kernel ``name`` of C ``source``: unique per source (two kernels of one
    name in one process are two modules)."""
    return f"cgalab_entry_{name}_{hashlib.sha256(source.encode()).hexdigest()[:16]}"


def emit(graph: Graph, name: str, batch_source: str) -> tuple[str, str]:
    """(the C source of the extension module around ``batch_source``, which defines ``NAME_batch``, its module
    name). The Python and NumPy versions are in the text, so the library's cache key changes with their ABI."""
    import numpy

    module = module_name(name, batch_source)
    lines = [
        f"/* {module}: the one-entry call of {name} as a CPython function (cgalab.compiler.emit_cpython),",
        f" * built for CPython {platform.python_version()} and NumPy {numpy.__version__}. */",
        "#define PY_SSIZE_T_CLEAN",
        "#include <Python.h>",
        "#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION",
        "#include <numpy/arrayobject.h>",
        "#include <numpy/arrayscalars.h>",
        "",
        batch_source,
        "",
        *_READERS,
        *_entry(graph, name),
        "static PyObject *cgalab_call(PyObject *module, PyObject *const *args, Py_ssize_t nargs)",
        "{", "    (void) module;", "    return cgalab_run(args, nargs, 0);", "}", "",
        "static PyObject *cgalab_checked(PyObject *module, PyObject *const *args, Py_ssize_t nargs)",
        "{", "    (void) module;", "    return cgalab_run(args, nargs, 1);", "}", "",
        "static PyMethodDef cgalab_methods[] = {",
        '    {"entry", (PyCFunction) (void (*)(void)) cgalab_call, METH_FASTCALL,',
        '     "entry(*inputs): the outputs of one entry, or None where the inputs are not one entry of float64"},',
        '    {"checked", (PyCFunction) (void (*)(void)) cgalab_checked, METH_FASTCALL,',
        '     "checked(*inputs): entry(), and None where an input is not finite"},',
        "    {NULL, NULL, 0, NULL}",
        "};", "",
        f'static struct PyModuleDef cgalab_module = {{PyModuleDef_HEAD_INIT, "{module}", NULL, -1, cgalab_methods,',
        "                                            NULL, NULL, NULL, NULL};", "",
        f"PyMODINIT_FUNC PyInit_{module}(void)",
        "{", "    import_array();", "    return PyModule_Create(&cgalab_module);", "}", "",
    ]
    return "\n".join(lines), module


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
                      f"    if (!cgalab_array(args[{k}], {len(leaf.shape)}, shape_in{k}, &in{k}, finite)) Py_RETURN_NONE;"]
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
