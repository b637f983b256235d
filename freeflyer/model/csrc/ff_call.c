/* A minimal CPython entry point that calls a CasADi-generated function on numpy buffers.
 *
 * call(fn, arg, res, iw, w, inputs, outputs, sizes) with fn, arg, res, iw, w as integer
 * addresses (the function pointer and its preallocated pointer/work arrays), inputs/outputs
 * tuples of C-contiguous float64 buffers and sizes the number of doubles of each input. It exists only because ctypes' per-call cost (~4 us) is ten
 * times the cost of the generated dynamics themselves.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>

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
  for (Py_ssize_t k = 0; k < n && !failed; ++k) {
    for (Py_ssize_t i = 0; i < n_in; ++i) arg[i] = in_base[i] + k * in_stride[i];
    for (Py_ssize_t j = 0; j < n_out; ++j) res[j] = out_base[j] + k * out_stride[j];
    failed = fn(arg, res, iw, w, 0);
  }
  if (failed) {
    PyErr_SetString(PyExc_RuntimeError, "generated model function failed");
    return NULL;
  }
  Py_RETURN_NONE;
}

static PyMethodDef methods[] = {{"call", (PyCFunction)(void (*)(void))ff_call, METH_FASTCALL, "call a generated function"},
                                {"call_batch", (PyCFunction)(void (*)(void))ff_call_batch, METH_FASTCALL,
                                 "call a generated function over many points"},
                                {NULL, NULL, 0, NULL}};
static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_ff_call", NULL, -1, methods};
PyMODINIT_FUNC PyInit__ff_call(void) { return PyModule_Create(&module); }
