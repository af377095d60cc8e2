#include "depict/solver/blas_threads.h"

#include <dlfcn.h>

namespace depict::solver {
namespace {

template <typename Function>
Function find_symbol(const char* name) {
  return reinterpret_cast<Function>(dlsym(RTLD_DEFAULT, name));
}

}  // namespace

bool set_blas_threads(int threads) {
  static const auto set = find_symbol<void (*)(int)>("openblas_set_num_threads");
  if (!set || threads < 1) return false;
  set(threads);
  return true;
}

int blas_threads() {
  static const auto get = find_symbol<int (*)()>("openblas_get_num_threads");
  return get ? get() : 0;
}

}  // namespace depict::solver
