/* The extension module shell: Python imports it, ctypes calls into it. */
#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include "kernels.h"

SM_EXPORT int64_t sm_abi_version(void) { return SM_KERNELS_ABI; }

static struct PyModuleDef kernels_module = {
    PyModuleDef_HEAD_INIT,
    "_kernels",
    "Compiled kernels of shapemorph, called through ctypes (see shapemorph.native).",
    -1,
    NULL,
};

PyMODINIT_FUNC PyInit__kernels(void) { return PyModule_Create(&kernels_module); }
