/* libpoe/rnea_lanes.c compiled for AVX-512 (F, VL, DQ; with AVX2 and FMA),
 * as poepy_rnea_lanes_avx512, for the glue only: batch.c calls it when the
 * CPU has them all (__builtin_cpu_supports). The compiler keeps to 256-bit
 * vectors by default; the gain over the AVX2 build is the 32 vector
 * registers and the broadcasts folded into the arithmetic. */
#if defined(__x86_64__) && defined(__GNUC__) && !defined(POEPY_NO_AVX2)
#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx512f,avx512vl,avx512dq,avx2,fma"))), \
                             apply_to = function)
#else
#pragma GCC target("avx512f,avx512vl,avx512dq,avx2,fma")
#endif
#define poe_rnea_lanes poepy_rnea_lanes_avx512
#include "rnea_lanes.c"
#if defined(__clang__)
#pragma clang attribute pop
#endif
#else
typedef int poepy_lanes_avx512_unused; /* ISO C: a translation unit is not empty */
#endif
