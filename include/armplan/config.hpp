#pragma once
/// \file
/// Build contract between armplan and the code that includes its headers, and the few
/// compiler-specific constructs the headers use (GCC and Clang; others get plain fallbacks).
///
/// Eigen's memory layout and allocator depend on compiler flags: `-mavx` or `-march=native`
/// raise the alignment of fixed-size types (an `Isometry3d` member moves, a struct grows) and
/// switch dynamic matrices from `malloc` to a hand-made aligned allocator whose `free` is not
/// compatible with `malloc`'s (AddressSanitizer does the same). armplan's public types hold
/// Eigen members and are created on one side and destroyed on the other, so both sides must
/// agree. The `armplan::armplan` CMake target therefore exports three definitions that fix
/// Eigen's choices whatever the flags: `EIGEN_MAX_ALIGN_BYTES=16`,
/// `EIGEN_MAX_STATIC_ALIGN_BYTES=16` and `EIGEN_MALLOC_ALREADY_ALIGNED=1` (malloc is 16-byte
/// aligned on every 64-bit platform armplan supports). This header refuses to compile without
/// them; abi.hpp checks the result at run time.

#if !defined(EIGEN_MAX_ALIGN_BYTES) || EIGEN_MAX_ALIGN_BYTES != 16 ||               \
    !defined(EIGEN_MAX_STATIC_ALIGN_BYTES) || EIGEN_MAX_STATIC_ALIGN_BYTES != 16 || \
    !defined(EIGEN_MALLOC_ALREADY_ALIGNED) || EIGEN_MALLOC_ALREADY_ALIGNED != 1
#error \
    "armplan: compile with the armplan::armplan target's definitions EIGEN_MAX_ALIGN_BYTES=16, EIGEN_MAX_STATIC_ALIGN_BYTES=16 and EIGEN_MALLOC_ALREADY_ALIGNED=1 (link armplan::armplan in CMake, or pass them as -D flags)"
#endif

#if defined(__GNUC__) || defined(__clang__)
/// Marks the exported classes and functions: a shared armplan is built with hidden visibility,
/// so everything not marked (the implementation in src/) stays internal.
#define ARMPLAN_API [[gnu::visibility("default")]]
/// Forces inlining of a small hot helper.
#define ARMPLAN_ALWAYS_INLINE [[gnu::always_inline]] inline
/// Hints a cache-line fetch of `addr` (rw: 0 read, 1 write; locality 0..3).
#define ARMPLAN_PREFETCH(addr, rw, locality) __builtin_prefetch((addr), (rw), (locality))
#else
#define ARMPLAN_API
#define ARMPLAN_ALWAYS_INLINE inline
#define ARMPLAN_PREFETCH(addr, rw, locality) ((void)(addr))
#endif

/// Internal consistency checks in header code. They are on only when armplan itself was built
/// with ARMPLAN_ASSERTIONS=ON (the target exports the definition), never because of the
/// includer's NDEBUG, so every translation unit sees the same inline functions.
#if defined(ARMPLAN_ENABLE_ASSERTIONS)
#include <cstdio>
#include <cstdlib>
#define ARMPLAN_ASSERT(cond)                                                                  \
  ((cond) ? (void)0                                                                           \
          : (std::fprintf(stderr, "armplan: assertion failed: %s (%s:%d)\n", #cond, __FILE__, \
                          __LINE__),                                                          \
             std::abort()))
#else
#define ARMPLAN_ASSERT(cond) ((void)0)
#endif
