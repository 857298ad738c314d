/* Shared declarations of shapemorph's compiled kernels.
 *
 * The kernels are plain C functions on contiguous float64 / int64 arrays,
 * loaded with ctypes by shapemorph.native; each has a numpy twin that gives
 * the same results and is used when the extension is not built.
 */
#ifndef SHAPEMORPH_KERNELS_H
#define SHAPEMORPH_KERNELS_H

#include <stdint.h>

#if defined(_WIN32)
#define SM_EXPORT __declspec(dllexport)
#else
#define SM_EXPORT __attribute__((visibility("default")))
#endif

#if defined(_MSC_VER) && !defined(__cplusplus) && (!defined(__STDC_VERSION__) || __STDC_VERSION__ < 199901L)
#define restrict __restrict
#endif

/* Bumped whenever a kernel's signature changes; checked by shapemorph.native. */
#define SM_KERNELS_ABI 2

SM_EXPORT int64_t sm_abi_version(void);

#endif
