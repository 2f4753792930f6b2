#pragma once
// RECAL_SIMD_CLONES: compile a hot per-point kernel several times (baseline x86-64, AVX2 + FMA, AVX-512) and pick
// the widest one the running CPU supports, once, at load time (GCC function multi-versioning). The build itself
// stays at the baseline ISA (no -march=native); other compilers and targets get the plain function.
// A binary on a given CPU always runs the same clone, so results stay independent of the thread count.

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__)
#define RECAL_SIMD_CLONES __attribute__((target_clones("default", "arch=haswell", "arch=x86-64-v4")))
#else
#define RECAL_SIMD_CLONES
#endif
