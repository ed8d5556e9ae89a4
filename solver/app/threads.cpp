/// Thread counts of a run (see threads.hpp).
#include "solver/app/threads.hpp"

#include <dlfcn.h>
#include <fmt/format.h>

#include <cstdlib>
#include <stdexcept>
#ifdef _OPENMP
#include <omp.h>
#endif

namespace app {

namespace {

/// OpenBLAS's own setter, looked up at run time: the BLAS behind UMFPACK may be another one
/// (Debian's alternatives), which has no threads to set.
void set_openblas_threads(int n) {
  using Setter = void (*)(int);
  if (void* sym = dlsym(RTLD_DEFAULT, "openblas_set_num_threads")) reinterpret_cast<Setter>(sym)(n);
}

}  // namespace

ThreadSetting configure_threads(int requested) {
  if (requested < 0)
    throw std::invalid_argument(fmt::format("--threads {}: allowed: 1 or more", requested));
  ThreadSetting t;
  if (requested > 0) {
    t.openmp = requested;
    t.source = "--threads";
  } else if (const char* env = std::getenv("OMP_NUM_THREADS"); env && *env) {
    t.source = "OMP_NUM_THREADS";
  } else {
    t.openmp = 1;
    t.source = "default";
  }
#ifdef _OPENMP
  if (t.source != "OMP_NUM_THREADS") omp_set_num_threads(t.openmp);
  t.openmp = omp_get_max_threads();
#else
  t.openmp = 1;
#endif
  const char* blas_env = std::getenv("OPENBLAS_NUM_THREADS");
  if (!blas_env || !*blas_env) set_openblas_threads(1);
  return t;
}

std::string describe(const ThreadSetting& t) {
  if (t.source == "default")
    return fmt::format("threads: {} (default; --threads N or OMP_NUM_THREADS to change)", t.openmp);
  return fmt::format("threads: {} ({})", t.openmp, t.source);
}

}  // namespace app
