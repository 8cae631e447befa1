// IRONFIT_VECTOR_CLONES: compile a per-sample loop twice, for AVX2 and for the x86-64 baseline,
// and let the loader pick the clone the processor runs (GCC function multi-versioning): 4
// doubles per instruction where the machine has them, and a binary that still runs where it
// has not. Elsewhere, or with clang, one plain version.
#ifndef IRONFIT_SOLVER_VECTOR_CLONES_H_
#define IRONFIT_SOLVER_VECTOR_CLONES_H_

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define IRONFIT_VECTOR_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define IRONFIT_VECTOR_CLONES
#endif

#endif  // IRONFIT_SOLVER_VECTOR_CLONES_H_
