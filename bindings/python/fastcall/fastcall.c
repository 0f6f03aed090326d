/* poe._fastcall - one state through inverse dynamics, forward dynamics or
 * the mass matrix in one call from Python, for Model's fast path.
 *
 * A cffi call of poepy_rnea costs four ffi.from_buffer (one per array) and
 * the checks of each argument in Python, together longer than the C RNEA
 * of a 6-joint arm. Here one CPython function takes the arrays through the
 * buffer protocol, checks that each is one C-contiguous float64 state of
 * the model's n values, allocates the result with numpy.empty, and calls
 * the glue's loop (poepy_rnea, poepy_aba, poepy_crba: the Model's lock,
 * the finiteness checks, the core) with the GIL released, as cffi would.
 * Anything else returns None, and Model takes its general path, which
 * accepts batches and sequences and raises the error that names the
 * argument: so this file decides nothing about what is valid.
 *
 * The glue's functions and the Model's C objects come from the cffi
 * module as addresses (Model binds them once, _model.py): this module
 * links nothing of the core. */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <stdint.h>
#include <string.h>

typedef long long (*state3_fn)(void *l, const void *m, void *d, int N, const double *a,
                               const double *b, const double *c, double *out);
typedef long long (*state1_fn)(void *l, const void *m, void *d, int N, const double *a,
                               double *out);

/* The functions and numpy.empty, set once by setup(). */
static struct {
    state3_fn rnea, aba;
    state1_fn crba;
    PyObject *empty;
} fns;

/* A Model's C objects (the capsule of bind()). */
typedef struct bound {
    void *lock, *data;
    const void *model;
    Py_ssize_t n;
    PyObject *n_obj, *nn_shape; /* n and (n, n), for numpy.empty */
} bound;

#define CAPSULE "poe._fastcall.bound"

static void bound_free(PyObject *capsule)
{
    bound *b = (bound *)PyCapsule_GetPointer(capsule, CAPSULE);
    if (b) {
        Py_XDECREF(b->n_obj);
        Py_XDECREF(b->nn_shape);
        PyMem_Free(b);
    }
}

static void *address(PyObject *x)
{
    return PyLong_AsVoidPtr(x);
}

/* setup(numpy.empty, &poepy_rnea, &poepy_aba, &poepy_crba) */
static PyObject *setup(PyObject *self, PyObject *args)
{
    PyObject *empty, *r, *a, *c;
    (void)self;
    if (!PyArg_ParseTuple(args, "OOOO", &empty, &r, &a, &c))
        return NULL;
    fns.rnea = (state3_fn)(uintptr_t)address(r);
    fns.aba = (state3_fn)(uintptr_t)address(a);
    fns.crba = (state1_fn)(uintptr_t)address(c);
    if (PyErr_Occurred())
        return NULL;
    Py_INCREF(empty);
    Py_XDECREF(fns.empty);
    fns.empty = empty;
    Py_RETURN_NONE;
}

/* bind(lock, model, data, n) -> capsule */
static PyObject *bind(PyObject *self, PyObject *args)
{
    PyObject *l, *m, *d, *capsule;
    Py_ssize_t n;
    bound *b;
    (void)self;
    if (!PyArg_ParseTuple(args, "OOOn", &l, &m, &d, &n))
        return NULL;
    if (!(b = PyMem_Calloc(1, sizeof *b)))
        return PyErr_NoMemory();
    b->lock = address(l);
    b->model = address(m);
    b->data = address(d);
    b->n = n;
    b->n_obj = PyLong_FromSsize_t(n);
    b->nn_shape = Py_BuildValue("(nn)", n, n);
    if (PyErr_Occurred() || !b->n_obj || !b->nn_shape ||
        !(capsule = PyCapsule_New(b, CAPSULE, bound_free))) {
        Py_XDECREF(b->n_obj);
        Py_XDECREF(b->nn_shape);
        PyMem_Free(b);
        return NULL;
    }
    return capsule;
}

/* x as one state: a C-contiguous buffer of n doubles of ndim 1; 0 if it is
 * not one (no Python error left set). */
static int state(PyObject *x, Py_ssize_t n, Py_buffer *view)
{
    if (PyObject_GetBuffer(x, view, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT) != 0) {
        PyErr_Clear();
        return 0;
    }
    if (view->ndim == 1 && view->shape[0] == n && view->itemsize == 8 && view->format &&
        strcmp(view->format, "d") == 0)
        return 1;
    PyBuffer_Release(view);
    return 0;
}

/* f3(bound, a, b, c) (three states) or f1(bound, a) (one): the result, of
 * shape (n,) or, if square, (n, n); None where the arguments are not all
 * single states or the call failed. */
static PyObject *run(PyObject *const *args, Py_ssize_t nargs, state3_fn f3, state1_fn f1,
                     int square)
{
    const int count = f3 ? 3 : 1;
    const bound *b;
    Py_buffer in[3], out;
    PyObject *result = NULL;
    long long code = -1;
    int k, got = 0;
    if (nargs != count + 1 || !(b = PyCapsule_GetPointer(args[0], CAPSULE))) {
        PyErr_Clear();
        Py_RETURN_NONE;
    }
    while (got < count && state(args[got + 1], b->n, &in[got]))
        ++got;
    if (got == count)
        result = PyObject_CallOneArg(fns.empty, square ? b->nn_shape : b->n_obj);
    if (result && PyObject_GetBuffer(result, &out, PyBUF_C_CONTIGUOUS | PyBUF_WRITABLE) == 0) {
        const double *x[3];
        for (k = 0; k < count; ++k)
            x[k] = (const double *)in[k].buf;
        Py_BEGIN_ALLOW_THREADS
        code = f3 ? f3(b->lock, b->model, b->data, 1, x[0], x[1], x[2], (double *)out.buf)
                  : f1(b->lock, b->model, b->data, 1, x[0], (double *)out.buf);
        Py_END_ALLOW_THREADS
        PyBuffer_Release(&out);
    }
    for (k = 0; k < got; ++k)
        PyBuffer_Release(&in[k]);
    if (code == 0)
        return result;
    Py_XDECREF(result);
    PyErr_Clear();
    Py_RETURN_NONE;
}

static PyObject *rnea(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    (void)self;
    return run(args, nargs, fns.rnea, NULL, 0);
}

static PyObject *aba(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    (void)self;
    return run(args, nargs, fns.aba, NULL, 0);
}

static PyObject *crba(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    (void)self;
    return run(args, nargs, NULL, fns.crba, 1);
}

static PyMethodDef methods[] = {
    {"setup", setup, METH_VARARGS, "setup(numpy.empty, rnea, aba, crba): the glue's addresses"},
    {"bind", bind, METH_VARARGS, "bind(lock, model, data, n): a Model's C objects"},
    {"rnea", (PyCFunction)(void (*)(void))rnea, METH_FASTCALL,
     "rnea(bound, q, qd, qdd): tau, or None"},
    {"aba", (PyCFunction)(void (*)(void))aba, METH_FASTCALL, "aba(bound, q, qd, tau): qdd, or None"},
    {"crba", (PyCFunction)(void (*)(void))crba, METH_FASTCALL, "crba(bound, q): M, or None"},
    {NULL, NULL, 0, NULL}};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "poe._fastcall",
                                    "One state per call for Model's fast path.", -1, methods,
                                    NULL, NULL, NULL, NULL};

PyMODINIT_FUNC PyInit__fastcall(void)
{
    return PyModule_Create(&module);
}
