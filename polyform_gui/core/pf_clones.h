/*
 * Code compiled twice, for a wider instruction set and for the baseline, the loader
 * picking one by the CPU (GCC's target_clones, an ifunc: x86-64 Linux with glibc; musl's
 * loader has none, and other compilers and systems build the baseline alone).
 *
 * PF_CLONES_AVX2: for loops whose elements each see the same operations in the same
 * order whatever the width of the vector registers running them (no fused multiply-add:
 * AVX2 does not bring FMA, and setup.py turns contraction off), so both give the same
 * bits. PF_CLONES_FMA: for explicit fused multiply-adds (PF_FMA), one rounding each,
 * the same bits whether the FMA instruction or the C library's fma computes them.
 * -DPF_NO_CLONES builds the baseline alone, to compare the two.
 */
#ifndef PF_CLONES_H
#define PF_CLONES_H

#include <math.h>

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__) \
    && defined(__GLIBC__) && !defined(PF_NO_CLONES)
#define PF_CLONES_AVX2 __attribute__((target_clones("avx2", "default")))
#define PF_CLONES_FMA __attribute__((target_clones("fma", "default")))
#else
#define PF_CLONES_AVX2
#define PF_CLONES_FMA
#endif

#if defined(__GNUC__) || defined(__clang__)
#define PF_FMA __builtin_fma
#else
#define PF_FMA fma
#endif

#endif
