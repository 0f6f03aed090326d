/* libpoe/rnea_lanes.c compiled for AVX2 and FMA, as poepy_rnea_lanes_avx2,
 * for the glue only: batch.c calls it when the CPU has both
 * (__builtin_cpu_supports), else the core's own build of poe_rnea_lanes.
 * The core's flags stay those of any x86-64. */
#if defined(__x86_64__) && defined(__GNUC__) && !defined(POEPY_NO_AVX2)
#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx2,fma"))), apply_to = function)
#else
#pragma GCC target("avx2,fma")
#endif
#define poe_rnea_lanes poepy_rnea_lanes_avx2
#include "rnea_lanes.c"
#if defined(__clang__)
#pragma clang attribute pop
#endif
#else
typedef int poepy_lanes_avx2_unused; /* ISO C: a translation unit is not empty */
#endif
