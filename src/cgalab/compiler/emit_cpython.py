"""CPython calls of the C loops: one extension module for every kernel (issue 17's small batches and single calls).

Through ctypes a call costs microseconds before the kernel starts (an ``ndarray.ctypes`` object per array, argument
conversion, in Python the outputs allocated and wrapped); the kernel itself takes nanoseconds an entry. So the C
runner calls its loops through :data:`MODULE`, an extension module compiled once per interpreter, NumPy and
machine (:func:`source`; then cached like any kernel), whose type ``Loop`` wraps one loop of one kernel::

    Loop(address, extra, inputs, leaves, entry)
        address  the kernel library's NAME_<variant>_packed (:func:`packed`): void (size_t n, size_t extra,
                 double *const *arrays), the inputs' then the outputs' addresses
        extra    whether the loop takes a second size (rows: the rows' length; iterate: the steps)
        inputs   how many of the arrays are inputs
        leaves   per array (shape, layout, boolean): layout ENTRIES (entries one after another), UNIFORM (one
                 entry for the whole batch) or ROWS (a multivector's coefficient rows, blade-first)
        entry    whether it answers entry() and checked() (the batch loop without uniform inputs)

    loop.part(start, stop, [stride | steps,] *arrays)   the loop on entries [start, stop), the GIL released
    loop.entry(*inputs)    -> tuple of outputs, or None
    loop.checked(*inputs)  -> the same, and None where an input is NaN or infinite

The kernel libraries stay plain C99 (:mod:`~cgalab.compiler.emit_c` plus the few lines of :func:`packed`): they
build as fast as they did before there was an entry point, and Python's and NumPy's headers are read once.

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

Without Python's or NumPy's headers (:func:`cgalab.compiler.jit.python_includes`) the runner calls the loops
through ctypes.
"""

from __future__ import annotations

import functools
import hashlib
import platform
from enum import IntEnum

from cgalab.compiler.graph import Graph, Leaf


class Layout(IntEnum):
    """How an array of a loop's call lies (the ``Loop``'s per-array layout)."""

    ENTRIES = 0  # an entry after another: a part starts ``start`` entries in and holds ``stop`` entries
    UNIFORM = 1  # one entry for the whole batch
    ROWS = 2  # blade-first rows of the call's stride: a part starts ``start`` numbers in


#: a leaf of more axes than this has no entry point (the general path serves it)
MAX_DIMS = 8


def packed(graph: Graph, name: str, variant: str) -> list[str]:
    """``NAME_<variant>_packed(n, extra, arrays)``: ``NAME_<variant>`` with its array arguments in one array, the
    one prototype the module calls every loop through (C lines, appended to the kernel's library)."""
    count = len(graph.inputs) + len(graph.outputs)
    extra = "extra, " if variant in ("rows", "iterate") else ""
    arguments = ", ".join(f"a[{k}]" for k in range(count))
    return [
        f"void {name}_{variant}_packed(size_t n, size_t extra, double *const *a)",
        "{",
        "    (void) extra;",
        f"    {name}_{variant}(n, {extra}{arguments});",
        "}",
        "",
    ]


def leaves(graph: Graph, variant: str, uniform: frozenset[str]) -> tuple[tuple[tuple[int, ...], int, bool], ...]:
    """The ``Loop``'s ``leaves`` for one loop: per input then output, (shape, :class:`Layout`, boolean)."""

    def layout(leaf: Leaf, side: str) -> Layout:
        if side == "in" and leaf.name in uniform:
            return Layout.UNIFORM
        return Layout.ROWS if variant == "rows" and leaf.kind == "multivector" else Layout.ENTRIES

    return tuple((leaf.shape, layout(leaf, "in"), False) for leaf in graph.inputs) + tuple(
        (leaf.shape, layout(leaf, "out"), leaf.dtype == "b") for leaf in graph.outputs
    )


@functools.lru_cache(maxsize=1)
def source() -> tuple[str, str]:
    """(the C source of the module, its name): the Python and NumPy versions are in the text, so that its cache
    key changes with their ABI."""
    import numpy

    head = (
        f"/* cgalab.compiler.emit_cpython: the C loops of every kernel as CPython calls, built for CPython "
        f"{platform.python_version()} and NumPy {numpy.__version__}. */\n"
    )
    name = "cgalab_loops_" + hashlib.sha256((head + _BODY).encode()).hexdigest()[:16]
    return head + _BODY.replace("MODULE_NAME", name), name


_BODY = r"""
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#include <numpy/arrayobject.h>
#include <numpy/arrayscalars.h>
#include <float.h>
#include <math.h>
#include <stddef.h>

#define MAX_DIMS 8
#define ON_STACK 64   /* arrays or scratch numbers a call keeps on its stack; more are allocated */
enum { ENTRIES = 0, UNIFORM = 1, ROWS = 2 };

typedef void (*packed_loop)(size_t n, size_t extra, double *const *arrays);

typedef struct {
    int ndim;
    npy_intp shape[MAX_DIMS];
    size_t size;    /* doubles an entry */
    int layout;
    int boolean;
} leaf;

typedef struct {
    PyObject_HEAD
    packed_loop function;
    int extra;
    Py_ssize_t count, inputs;
    int entry;
    size_t scratch;   /* doubles entry() keeps aside: inputs of one number, outputs that are no float array */
    leaf *leaves;
} Loop;

static void loop_dealloc(Loop *self)
{
    PyMem_Free(self->leaves);
    Py_TYPE(self)->tp_free((PyObject *) self);
}

static int read_leaf(PyObject *item, leaf *into)
{
    PyObject *shape;
    int layout, boolean;
    if (!PyTuple_Check(item)) {
        PyErr_SetString(PyExc_TypeError, "Loop: a leaf is a tuple (shape, layout, boolean)");
        return 0;
    }
    if (!PyArg_ParseTuple(item, "O!ip", &PyTuple_Type, &shape, &layout, &boolean)) return 0;
    Py_ssize_t ndim = PyTuple_GET_SIZE(shape);
    if (ndim > MAX_DIMS || layout < ENTRIES || layout > ROWS) {
        PyErr_SetString(PyExc_ValueError, "Loop: a leaf has too many axes or an unknown layout");
        return 0;
    }
    into->ndim = (int) ndim;
    into->size = 1;
    into->layout = layout;
    into->boolean = boolean;
    for (Py_ssize_t k = 0; k < ndim; k++) {
        Py_ssize_t length = PyLong_AsSsize_t(PyTuple_GET_ITEM(shape, k));
        if (length < 0) {
            if (!PyErr_Occurred()) PyErr_SetString(PyExc_ValueError, "Loop: a negative axis length");
            return 0;
        }
        into->shape[k] = length;
        into->size *= (size_t) length;
    }
    return 1;
}

static PyObject *loop_new(PyTypeObject *type, PyObject *args, PyObject *kwargs)
{
    PyObject *address, *leaves;
    int extra, entry;
    Py_ssize_t inputs;
    (void) kwargs;
    if (!PyArg_ParseTuple(args, "OpnO!p", &address, &extra, &inputs, &PyTuple_Type, &leaves, &entry)) return NULL;
    void *function = PyLong_AsVoidPtr(address);
    if (!function) {
        if (!PyErr_Occurred()) PyErr_SetString(PyExc_ValueError, "Loop: a null address");
        return NULL;
    }
    Py_ssize_t count = PyTuple_GET_SIZE(leaves);
    if (inputs < 0 || inputs > count) {
        PyErr_SetString(PyExc_ValueError, "Loop: more inputs than leaves");
        return NULL;
    }
    Loop *self = (Loop *) type->tp_alloc(type, 0);
    if (!self) return NULL;
    self->leaves = PyMem_Calloc(count ? (size_t) count : 1, sizeof(leaf));
    if (!self->leaves) {
        Py_DECREF(self);
        return PyErr_NoMemory();
    }
    *(void **) (&self->function) = function;
    self->extra = extra;
    self->count = count;
    self->inputs = inputs;
    self->entry = entry;
    self->scratch = 0;
    for (Py_ssize_t k = 0; k < count; k++) {
        leaf *l = &self->leaves[k];
        if (!read_leaf(PyTuple_GET_ITEM(leaves, k), l)) {
            Py_DECREF(self);
            return NULL;
        }
        if (k < inputs ? l->ndim == 0 : (l->ndim == 0 || l->boolean)) self->scratch += l->size;
    }
    return (PyObject *) self;
}

/* ------------------------------------------------------------------ part */
static int operand(PyObject *value, int writable, size_t doubles, double **into)
{
    if (!PyArray_Check(value) || PyArray_TYPE((PyArrayObject *) value) != NPY_DOUBLE
        || !PyArray_IS_C_CONTIGUOUS((PyArrayObject *) value)
        || (writable && !PyArray_ISWRITEABLE((PyArrayObject *) value))
        || (size_t) PyArray_NBYTES((PyArrayObject *) value) < doubles * sizeof(double)) {
        PyErr_SetString(PyExc_ValueError, "part: an array is not float64, contiguous, writable or long enough");
        return 0;
    }
    *into = (double *) PyArray_DATA((PyArrayObject *) value);
    return 1;
}

static PyObject *loop_part(Loop *self, PyObject *const *args, Py_ssize_t nargs)
{
    const Py_ssize_t first = 2 + self->extra;
    if (nargs != first + self->count) {
        PyErr_Format(PyExc_TypeError, "part takes %zd arguments, got %zd", first + self->count, nargs);
        return NULL;
    }
    const size_t start = PyLong_AsSize_t(args[0]), stop = PyLong_AsSize_t(args[1]);
    const size_t extra = self->extra ? PyLong_AsSize_t(args[2]) : 0;
    if (PyErr_Occurred()) return NULL;
    if (stop < start) {
        PyErr_SetString(PyExc_ValueError, "part: stop < start");
        return NULL;
    }
    double *stack[ON_STACK];
    double **arrays = self->count <= ON_STACK ? stack : PyMem_Malloc(sizeof(double *) * (size_t) self->count);
    if (!arrays) return PyErr_NoMemory();
    for (Py_ssize_t k = 0; k < self->count; k++) {
        const leaf *l = &self->leaves[k];
        size_t doubles = stop * l->size, offset = start * l->size;
        if (l->layout == UNIFORM) doubles = l->size, offset = 0;
        else if (l->layout == ROWS) doubles = l->size * extra, offset = start;
        if (!operand(args[first + k], k >= self->inputs, doubles, &arrays[k])) {
            if (arrays != stack) PyMem_Free(arrays);
            return NULL;
        }
        arrays[k] += offset;
    }
    Py_BEGIN_ALLOW_THREADS
    self->function(stop - start, extra, arrays);
    Py_END_ALLOW_THREADS
    if (arrays != stack) PyMem_Free(arrays);
    Py_RETURN_NONE;
}

/* ------------------------------------------------------------------ entry
 * The readers: 1 with the entry's numbers in place (*into pointing at them), 0 for "not one entry of float64"
 * (no exception set: the caller goes its general way). */
static int all_finite(const double *x, size_t size)
{
    for (size_t k = 0; k < size; k++)
        if (!(fabs(x[k]) <= DBL_MAX)) return 0;
    return 1;
}

static int read_number(PyObject *value, double *scratch, int finite)
{
    if (PyFloat_Check(value)) {
        *scratch = PyFloat_AS_DOUBLE(value);
    } else if (PyLong_CheckExact(value)) {
        *scratch = PyLong_AsDouble(value);
        if (*scratch == -1.0 && PyErr_Occurred()) { PyErr_Clear(); return 0; }
    } else if (PyArray_CheckExact(value) && PyArray_NDIM((PyArrayObject *) value) == 0
               && PyArray_TYPE((PyArrayObject *) value) == NPY_DOUBLE
               && PyArray_ISNOTSWAPPED((PyArrayObject *) value)) {
        *scratch = *(const double *) PyArray_DATA((PyArrayObject *) value);
    } else {
        return 0;
    }
    return !finite || all_finite(scratch, 1);
}

static int read_array(PyObject *value, const leaf *l, double **into, int finite)
{
    if (!PyArray_CheckExact(value)) return 0;
    PyArrayObject *array = (PyArrayObject *) value;
    if (PyArray_TYPE(array) != NPY_DOUBLE || PyArray_NDIM(array) != l->ndim || !PyArray_ISCARRAY_RO(array)
        || !PyArray_ISNOTSWAPPED(array)) return 0;
    for (int k = 0; k < l->ndim; k++)
        if (PyArray_DIM(array, k) != l->shape[k]) return 0;
    *into = (double *) PyArray_DATA(array);  /* (the kernel only reads its inputs) */
    return !finite || all_finite(*into, l->size);
}

static PyObject *scalar(double value, int boolean)
{
    if (boolean) {
        PyObject *answer = value != 0.0 ? PyArrayScalar_True : PyArrayScalar_False;
        Py_INCREF(answer);
        return answer;
    }
    PyObject *answer = PyArrayScalar_New(Double);
    if (answer) PyArrayScalar_ASSIGN(answer, Double, value);
    return answer;
}

/* read the inputs, make the outputs, NAME_batch(1, ...), the outputs as a tuple (Py_None: not one entry) */
static PyObject *run(Loop *self, PyObject *const *args, Py_ssize_t nargs, double **arrays, double *scratch,
                     PyObject **made, int finite)
{
    const Py_ssize_t inputs = self->inputs, outputs = self->count - self->inputs;
    for (Py_ssize_t k = 0; k < inputs; k++) {
        const leaf *l = &self->leaves[k];
        if (l->ndim == 0) {
            arrays[k] = scratch++;
            if (!read_number(args[k], arrays[k], finite)) Py_RETURN_NONE;
        } else if (!read_array(args[k], l, &arrays[k], finite)) {
            Py_RETURN_NONE;
        }
    }
    (void) nargs;
    /* a float array output is written where its new array holds it; a boolean or one-number output goes through
     * scratch doubles (the kernel's booleans are 0.0 / 1.0) */
    for (Py_ssize_t k = 0; k < outputs; k++) {
        const leaf *l = &self->leaves[inputs + k];
        if (l->ndim && !l->boolean) {
            made[k] = PyArray_SimpleNew(l->ndim, (npy_intp *) l->shape, NPY_DOUBLE);
            if (!made[k]) return NULL;
            arrays[inputs + k] = (double *) PyArray_DATA((PyArrayObject *) made[k]);
        } else {
            arrays[inputs + k] = scratch;
            scratch += l->size;
        }
    }
    self->function(1, 0, arrays);
    for (Py_ssize_t k = 0; k < outputs; k++) {
        const leaf *l = &self->leaves[inputs + k];
        const double *values = arrays[inputs + k];
        if (l->ndim == 0) {
            made[k] = scalar(values[0], l->boolean);
            if (!made[k]) return NULL;
        } else if (l->boolean) {
            made[k] = PyArray_SimpleNew(l->ndim, (npy_intp *) l->shape, NPY_BOOL);
            if (!made[k]) return NULL;
            npy_bool *into = (npy_bool *) PyArray_DATA((PyArrayObject *) made[k]);
            for (size_t i = 0; i < l->size; i++) into[i] = values[i] != 0.0;
        }
    }
    PyObject *answer = PyTuple_New(outputs);
    if (!answer) return NULL;
    for (Py_ssize_t k = 0; k < outputs; k++) {
        PyTuple_SET_ITEM(answer, k, made[k]);
        made[k] = NULL;
    }
    return answer;
}

static PyObject *entry(Loop *self, PyObject *const *args, Py_ssize_t nargs, int finite)
{
    if (!self->entry || nargs != self->inputs) Py_RETURN_NONE;
    double *stack[ON_STACK], numbers[ON_STACK];
    PyObject *objects[ON_STACK] = {NULL};
    const int small = self->count <= ON_STACK && self->scratch <= ON_STACK;
    double **arrays = small ? stack : PyMem_Malloc(sizeof(double *) * (size_t) self->count);
    double *scratch = small ? numbers : PyMem_Malloc(sizeof(double) * (self->scratch + 1));
    PyObject **made = small ? objects : PyMem_Calloc((size_t) self->count, sizeof(PyObject *));
    PyObject *answer = arrays && scratch && made ? run(self, args, nargs, arrays, scratch, made, finite)
                                                 : PyErr_NoMemory();
    for (Py_ssize_t k = 0; made && k < self->count - self->inputs; k++) Py_XDECREF(made[k]);
    if (!small) {
        PyMem_Free(arrays);
        PyMem_Free(scratch);
        PyMem_Free(made);
    }
    return answer;
}

static PyObject *loop_entry(Loop *self, PyObject *const *args, Py_ssize_t nargs)
{
    return entry(self, args, nargs, 0);
}

static PyObject *loop_checked(Loop *self, PyObject *const *args, Py_ssize_t nargs)
{
    return entry(self, args, nargs, 1);
}

static PyMethodDef loop_methods[] = {
    {"part", (PyCFunction) (void (*)(void)) loop_part, METH_FASTCALL,
     "part(start, stop, [stride | steps,] *arrays): the loop on entries [start, stop) of the runner's checked "
     "arrays, the GIL released"},
    {"entry", (PyCFunction) (void (*)(void)) loop_entry, METH_FASTCALL,
     "entry(*inputs): the outputs of one entry, or None where the inputs are not one entry of float64"},
    {"checked", (PyCFunction) (void (*)(void)) loop_checked, METH_FASTCALL,
     "checked(*inputs): entry(), and None where an input is not finite"},
    {NULL, NULL, 0, NULL}
};

static PyTypeObject LoopType = {
    PyVarObject_HEAD_INIT(NULL, 0)
    .tp_name = "MODULE_NAME.Loop",
    .tp_basicsize = sizeof(Loop),
    .tp_dealloc = (destructor) loop_dealloc,
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "One C loop of one kernel (cgalab.compiler.emit_cpython).",
    .tp_methods = loop_methods,
    .tp_new = loop_new,
};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "MODULE_NAME", NULL, -1, NULL, NULL, NULL, NULL, NULL};

PyMODINIT_FUNC PyInit_MODULE_NAME(void)
{
    import_array();
    if (PyType_Ready(&LoopType) < 0) return NULL;
    PyObject *m = PyModule_Create(&module);
    if (!m) return NULL;
    Py_INCREF(&LoopType);
    if (PyModule_AddObject(m, "Loop", (PyObject *) &LoopType) < 0) {
        Py_DECREF(&LoopType);
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
"""
