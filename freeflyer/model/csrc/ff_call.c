/* A minimal CPython entry point that calls a CasADi-generated function on numpy buffers.
 *
 * call(fn, arg, res, iw, w, inputs, outputs, sizes) with fn, arg, res, iw, w as integer
 * addresses (the function pointer and its preallocated pointer/work arrays), inputs/outputs
 * tuples of C-contiguous float64 buffers and sizes the number of doubles of each input. It exists only because ctypes' per-call cost (~4 us) is ten
 * times the cost of the generated dynamics themselves.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <stddef.h>

typedef long long int ff_int;
typedef int (*ff_fn)(const double** arg, double** res, ff_int* iw, double* w, int mem);

/* Point slots[i] at the data of seq[i]; with sizes, seq[i] must be a C-contiguous float64
 * buffer of sizes[i] doubles, else a ValueError tells the caller to copy it instead. */
static int fill(PyObject* seq, void** slots, int writable, PyObject* sizes) {
  Py_ssize_t n = PyTuple_GET_SIZE(seq);
  int flags = (writable ? PyBUF_WRITABLE : 0) | PyBUF_C_CONTIGUOUS | PyBUF_FORMAT;
  for (Py_ssize_t i = 0; i < n; ++i) {
    Py_buffer view;
    if (PyObject_GetBuffer(PyTuple_GET_ITEM(seq, i), &view, flags) < 0) return -1;
    int ok = view.itemsize == 8 && view.format && view.format[0] == 'd' && view.format[1] == 0;
    if (ok && sizes) ok = view.len == 8 * PyLong_AsSsize_t(PyTuple_GET_ITEM(sizes, i));
    slots[i] = view.buf;
    PyBuffer_Release(&view); /* the caller keeps the arrays alive for the call */
    if (!ok) {
      PyErr_SetString(PyExc_ValueError, "argument is not a float64 vector of the expected size");
      return -1;
    }
  }
  return 0;
}

static PyObject* ff_call(PyObject* self, PyObject* const* args, Py_ssize_t nargs) {
  if (nargs != 8 || !PyTuple_Check(args[5]) || !PyTuple_Check(args[6]) || !PyTuple_Check(args[7])) {
    PyErr_SetString(PyExc_TypeError, "call(fn, arg, res, iw, w, inputs: tuple, outputs: tuple, sizes: tuple)");
    return NULL;
  }
  ff_fn fn = (ff_fn)PyLong_AsVoidPtr(args[0]);
  void** arg = (void**)PyLong_AsVoidPtr(args[1]);
  void** res = (void**)PyLong_AsVoidPtr(args[2]);
  ff_int* iw = (ff_int*)PyLong_AsVoidPtr(args[3]);
  double* w = (double*)PyLong_AsVoidPtr(args[4]);
  if (PyErr_Occurred()) return NULL;
  if (fill(args[5], arg, 0, args[7]) < 0 || fill(args[6], res, 1, NULL) < 0) return NULL;
  if (fn((const double**)arg, (double**)res, iw, w, 0)) {
    PyErr_SetString(PyExc_RuntimeError, "generated model function failed");
    return NULL;
  }
  Py_RETURN_NONE;
}

/* call_batch(fn, arg, res, iw, w, inputs, outputs, in_sizes, out_sizes, n): n calls; input i is
 * n * in_sizes[i] doubles (point k at offset k * in_sizes[i]) or in_sizes[i] doubles shared by
 * every point; output j is n * out_sizes[j] doubles.  All C-contiguous float64 (checked). */
#define FF_MAX_IO 16
static int views(PyObject* seq, PyObject* sizes, Py_ssize_t n, int writable, double** base, Py_ssize_t* stride) {
  Py_ssize_t m = PyTuple_GET_SIZE(seq);
  if (m > FF_MAX_IO || PyTuple_GET_SIZE(sizes) != m) {
    PyErr_SetString(PyExc_ValueError, "call_batch: argument and size tuples do not match");
    return -1;
  }
  int flags = (writable ? PyBUF_WRITABLE : 0) | PyBUF_C_CONTIGUOUS | PyBUF_FORMAT;
  for (Py_ssize_t i = 0; i < m; ++i) {
    Py_buffer view;
    if (PyObject_GetBuffer(PyTuple_GET_ITEM(seq, i), &view, flags) < 0) return -1;
    Py_ssize_t size = PyLong_AsSsize_t(PyTuple_GET_ITEM(sizes, i));
    int ok = view.itemsize == 8 && view.format && view.format[0] == 'd' && view.format[1] == 0;
    base[i] = (double*)view.buf;
    if (ok && view.len == 8 * size * n) stride[i] = size;
    else if (ok && !writable && view.len == 8 * size) stride[i] = 0;
    else ok = 0;
    PyBuffer_Release(&view);
    if (!ok) {
      PyErr_SetString(PyExc_ValueError, "call_batch: argument is not a float64 array of the expected size");
      return -1;
    }
  }
  return 0;
}

static PyObject* ff_call_batch(PyObject* self, PyObject* const* args, Py_ssize_t nargs) {
  if (nargs != 10 || !PyTuple_Check(args[5]) || !PyTuple_Check(args[6]) || !PyTuple_Check(args[7]) ||
      !PyTuple_Check(args[8])) {
    PyErr_SetString(PyExc_TypeError, "call_batch(fn, arg, res, iw, w, inputs, outputs, in_sizes, out_sizes, n)");
    return NULL;
  }
  ff_fn fn = (ff_fn)PyLong_AsVoidPtr(args[0]);
  const double** arg = (const double**)PyLong_AsVoidPtr(args[1]);
  double** res = (double**)PyLong_AsVoidPtr(args[2]);
  ff_int* iw = (ff_int*)PyLong_AsVoidPtr(args[3]);
  double* w = (double*)PyLong_AsVoidPtr(args[4]);
  Py_ssize_t n = PyLong_AsSsize_t(args[9]);
  if (PyErr_Occurred()) return NULL;
  double* in_base[FF_MAX_IO];
  double* out_base[FF_MAX_IO];
  Py_ssize_t in_stride[FF_MAX_IO], out_stride[FF_MAX_IO];
  if (views(args[5], args[7], n, 0, in_base, in_stride) < 0) return NULL;
  if (views(args[6], args[8], n, 1, out_base, out_stride) < 0) return NULL;
  Py_ssize_t n_in = PyTuple_GET_SIZE(args[5]), n_out = PyTuple_GET_SIZE(args[6]);
  int failed = 0;
  void* saved[FF_MAX_IO];
  for (Py_ssize_t j = 0; j < n_out; ++j) saved[j] = res[j];
  for (Py_ssize_t k = 0; k < n && !failed; ++k) {
    for (Py_ssize_t i = 0; i < n_in; ++i) arg[i] = in_base[i] + k * in_stride[i];
    for (Py_ssize_t j = 0; j < n_out; ++j) res[j] = out_base[j] + k * out_stride[j];
    failed = fn(arg, res, iw, w, 0);
  }
  for (Py_ssize_t j = 0; j < n_out; ++j) res[j] = saved[j]; /* the single-call paths own these slots */
  if (failed) {
    PyErr_SetString(PyExc_RuntimeError, "generated model function failed");
    return NULL;
  }
  Py_RETURN_NONE;
}

/* Bound(fn, arg, res, iw, w, sizes, bound, views): a callable over one generated function with
 * its trailing inputs fixed (``bound``, kept alive here) and its outputs written to the
 * preallocated buffers the res slots point at; ``views`` are numpy views of those buffers in the
 * shape to return, each copied per call.  Arguments must be C-contiguous float64 buffers of
 * sizes[i] doubles, else ValueError (the Python caller then converts and retries). */
typedef struct {
  PyObject_HEAD
  vectorcallfunc vectorcall;
  ff_fn fn;
  void** arg;
  void** res;
  ff_int* iw;
  double* w;
  Py_ssize_t n_free;
  Py_ssize_t n_in;
  Py_ssize_t sizes[FF_MAX_IO];
  void* bound_ptr[FF_MAX_IO];
  Py_ssize_t n_out;
  void* res_ptr[FF_MAX_IO];
  PyObject* bound;
  PyObject* views;
} Bound;

static void bound_dealloc(Bound* self) {
  Py_XDECREF(self->bound);
  Py_XDECREF(self->views);
  Py_TYPE(self)->tp_free((PyObject*)self);
}

static PyObject* bound_vectorcall(PyObject* obj, PyObject* const* args, size_t nargsf, PyObject* kwnames) {
  Bound* self = (Bound*)obj;
  Py_ssize_t nargs = PyVectorcall_NARGS(nargsf);
  if (kwnames || nargs != self->n_free) {
    PyErr_Format(PyExc_TypeError, "expected %zd positional arguments", self->n_free);
    return NULL;
  }
  for (Py_ssize_t i = 0; i < nargs; ++i) {
    Py_buffer view;
    if (PyObject_GetBuffer(args[i], &view, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT) < 0) {
      PyErr_Clear();
      PyErr_SetString(PyExc_ValueError, "argument is not a float64 vector of the expected size");
      return NULL;
    }
    int ok = view.itemsize == 8 && view.format && view.format[0] == 'd' && view.format[1] == 0 &&
             view.len == 8 * self->sizes[i];
    self->arg[i] = view.buf;
    PyBuffer_Release(&view); /* the caller keeps the arrays alive for the call */
    if (!ok) {
      PyErr_SetString(PyExc_ValueError, "argument is not a float64 vector of the expected size");
      return NULL;
    }
  }
  /* the arg slots are shared by every Bound of one function (e.g. several mass models) */
  for (Py_ssize_t k = self->n_free; k < self->n_in; ++k) self->arg[k] = self->bound_ptr[k];
  for (Py_ssize_t j = 0; j < self->n_out; ++j) self->res[j] = self->res_ptr[j]; /* call_batch moves them */
  if (self->fn((const double**)self->arg, (double**)self->res, self->iw, self->w, 0)) {
    PyErr_SetString(PyExc_RuntimeError, "generated model function failed");
    return NULL;
  }
  Py_ssize_t n_out = PyTuple_GET_SIZE(self->views);
  if (n_out == 1) return PyObject_CallMethod(PyTuple_GET_ITEM(self->views, 0), "copy", NULL);
  PyObject* out = PyTuple_New(n_out);
  if (!out) return NULL;
  for (Py_ssize_t j = 0; j < n_out; ++j) {
    PyObject* c = PyObject_CallMethod(PyTuple_GET_ITEM(self->views, j), "copy", NULL);
    if (!c) {
      Py_DECREF(out);
      return NULL;
    }
    PyTuple_SET_ITEM(out, j, c);
  }
  return out;
}

static PyObject* bound_new(PyTypeObject* type, PyObject* a, PyObject* kw) {
  PyObject *fn, *arg, *res, *iw, *w, *sizes, *bound, *views;
  if (!PyArg_ParseTuple(a, "OOOOOO!O!O!", &fn, &arg, &res, &iw, &w, &PyTuple_Type, &sizes, &PyTuple_Type, &bound,
                        &PyTuple_Type, &views))
    return NULL;
  Py_ssize_t n_in = PyTuple_GET_SIZE(sizes), n_bound = PyTuple_GET_SIZE(bound);
  if (n_in > FF_MAX_IO || n_bound > n_in) {
    PyErr_SetString(PyExc_ValueError, "Bound: too many inputs");
    return NULL;
  }
  Bound* self = (Bound*)type->tp_alloc(type, 0);
  if (!self) return NULL;
  self->vectorcall = bound_vectorcall;
  self->fn = (ff_fn)PyLong_AsVoidPtr(fn);
  self->arg = (void**)PyLong_AsVoidPtr(arg);
  self->res = (void**)PyLong_AsVoidPtr(res);
  self->iw = (ff_int*)PyLong_AsVoidPtr(iw);
  self->w = (double*)PyLong_AsVoidPtr(w);
  self->n_free = n_in - n_bound;
  self->n_in = n_in;
  for (Py_ssize_t i = 0; i < n_in; ++i) self->sizes[i] = PyLong_AsSsize_t(PyTuple_GET_ITEM(sizes, i));
  if (PyErr_Occurred()) {
    Py_DECREF(self);
    return NULL;
  }
  for (Py_ssize_t i = 0; i < n_bound; ++i) {
    Py_buffer view;
    Py_ssize_t k = self->n_free + i;
    if (PyObject_GetBuffer(PyTuple_GET_ITEM(bound, i), &view, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT) < 0) {
      Py_DECREF(self);
      return NULL;
    }
    int ok = view.itemsize == 8 && view.len == 8 * self->sizes[k];
    self->bound_ptr[k] = view.buf;
    PyBuffer_Release(&view); /* kept alive by self->bound */
    if (!ok) {
      PyErr_SetString(PyExc_ValueError, "Bound: a bound input has the wrong size");
      Py_DECREF(self);
      return NULL;
    }
  }
  self->n_out = PyTuple_GET_SIZE(views);
  if (self->n_out > FF_MAX_IO) {
    PyErr_SetString(PyExc_ValueError, "Bound: too many outputs");
    Py_DECREF(self);
    return NULL;
  }
  for (Py_ssize_t j = 0; j < self->n_out; ++j) self->res_ptr[j] = self->res[j];
  Py_INCREF(bound);
  Py_INCREF(views);
  self->bound = bound;
  self->views = views;
  return (PyObject*)self;
}

static PyTypeObject BoundType = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "_ff_call.Bound",
    .tp_basicsize = sizeof(Bound),
    .tp_dealloc = (destructor)bound_dealloc,
    .tp_vectorcall_offset = offsetof(Bound, vectorcall),
    .tp_call = PyVectorcall_Call,
    .tp_flags = Py_TPFLAGS_DEFAULT | Py_TPFLAGS_HAVE_VECTORCALL,
    .tp_new = bound_new,
};

static PyMethodDef methods[] = {{"call", (PyCFunction)(void (*)(void))ff_call, METH_FASTCALL, "call a generated function"},
                                {"call_batch", (PyCFunction)(void (*)(void))ff_call_batch, METH_FASTCALL,
                                 "call a generated function over many points"},
                                {NULL, NULL, 0, NULL}};
static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_ff_call", NULL, -1, methods};
PyMODINIT_FUNC PyInit__ff_call(void) {
  if (PyType_Ready(&BoundType) < 0) return NULL;
  PyObject* m = PyModule_Create(&module);
  if (!m) return NULL;
  Py_INCREF(&BoundType);
  if (PyModule_AddObject(m, "Bound", (PyObject*)&BoundType) < 0) {
    Py_DECREF(&BoundType);
    Py_DECREF(m);
    return NULL;
  }
  return m;
}
