#pragma once
/// Thread counts of a run: OpenMP (residual and Jacobian assembly) and OpenBLAS (the dense kernels
/// inside UMFPACK).
///
/// OpenMP: `--threads N` if given, else OMP_NUM_THREADS if set, else 1. One thread is the default
/// because on this 2-core machine two were not faster per Newton iterate, and a busy-waiting
/// second thread on a shared core slows a run many times over (docs/time-and-ale.md, Threads).
/// OpenBLAS: 1 unless OPENBLAS_NUM_THREADS is set (the factorization gained nothing from a second
/// BLAS thread; docs/numerics-steady.md).
#include <string>

namespace app {

struct ThreadSetting {
  int openmp = 1;      ///< threads of the OpenMP loops (1 without OpenMP)
  std::string source;  ///< "--threads", "OMP_NUM_THREADS" or "default"
};

/// Applies the rule above (requested = 0: no --threads). Throws std::invalid_argument for
/// requested < 0.
ThreadSetting configure_threads(int requested);

/// "threads: 1 (default; --threads N or OMP_NUM_THREADS to change)" and the like.
std::string describe(const ThreadSetting& t);

}  // namespace app
