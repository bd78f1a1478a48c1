#pragma once
// Internal: straight-line loops over lanes of doubles, compiled twice on x86-64 (baseline SSE2
// and AVX2, the one the CPU runs picked once at load time by an ifunc). AVX2 without FMA: every
// lane's add, multiply, divide and square root rounds as in the baseline build, so both give
// the same bits. A kernel's helpers must be inlined into it (ARMPLAN_LANE_INLINE) to run in
// its instruction set. Kernels are free functions, not templates or members (clang's
// restriction), with names unique in the library (clang gives an internal kernel's resolver
// external linkage).
#if defined(__x86_64__) && !defined(__AVX2__) && defined(__linux__) && \
    (defined(__GNUC__) || defined(__clang__)) && !defined(ARMPLAN_NO_LANE_CLONES)
#define ARMPLAN_LANE_KERNEL __attribute__((target_clones("avx2", "default")))
#else
#define ARMPLAN_LANE_KERNEL
#endif
#if defined(__GNUC__) || defined(__clang__)
#define ARMPLAN_LANE_INLINE [[gnu::always_inline]] inline
#define ARMPLAN_LANE_LAMBDA __attribute__((always_inline))
#else
#define ARMPLAN_LANE_INLINE inline
#define ARMPLAN_LANE_LAMBDA
#endif
