#include "depict/solver/thread_limits.h"

#include <dlfcn.h>

#include <initializer_list>

namespace depict::solver {
namespace {

// The loaded object this code is part of (the Python module, a test
// binary), or null. A handle's dlsym also searches that object's
// dependencies, whatever their file names: a wheel's bundled copies carry
// hashed names (libopenblasp-r0-1a2b3c4d.3.21.so), not the system's.
void* own_object() {
  static const char anchor = 0;
  static void* const handle = [] {
    Dl_info info{};
    return dladdr(&anchor, &info) && info.dli_fname ? dlopen(info.dli_fname, RTLD_LAZY | RTLD_NOLOAD)
                                                    : nullptr;
  }();
  return handle;
}

// `name` as the libraries under CHOLMOD see it: from the global scope when
// the program itself loads it (Debian's Blender links OpenBLAS and libgomp,
// and global definitions win over a module's own copies), else from this
// code's own object and its dependencies, else from the first of
// `libraries` already loaded that has it. RTLD_NOLOAD never loads a
// library; the handle's reference is kept, as the function pointer is used
// for the process's lifetime.
template <typename Function>
Function find_symbol(std::initializer_list<const char*> libraries, const char* name) {
  if (void* symbol = dlsym(RTLD_DEFAULT, name)) return reinterpret_cast<Function>(symbol);
  if (void* own = own_object()) {
    if (void* symbol = dlsym(own, name)) return reinterpret_cast<Function>(symbol);
  }
  for (const char* library : libraries) {
    if (void* handle = dlopen(library, RTLD_LAZY | RTLD_NOLOAD)) {
      if (void* symbol = dlsym(handle, name)) return reinterpret_cast<Function>(symbol);
      dlclose(handle);
    }
  }
  return nullptr;
}

template <typename Function>
Function find_blas(const char* name) {
  return find_symbol<Function>({"libopenblas.so.0", "libblas.so.3"}, name);
}

struct OpenMp {
  int (*get_dynamic)() = nullptr;
  void (*set_dynamic)(int) = nullptr;
  int (*get_max_threads)() = nullptr;
  void (*set_num_threads)(int) = nullptr;
  bool available() const { return get_dynamic && set_dynamic && get_max_threads && set_num_threads; }
};

const OpenMp& openmp() {
  static const OpenMp api = [] {
    const auto libraries = {"libgomp.so.1"};
    OpenMp a;
    a.get_dynamic = find_symbol<int (*)()>(libraries, "omp_get_dynamic");
    a.set_dynamic = find_symbol<void (*)(int)>(libraries, "omp_set_dynamic");
    a.get_max_threads = find_symbol<int (*)()>(libraries, "omp_get_max_threads");
    a.set_num_threads = find_symbol<void (*)(int)>(libraries, "omp_set_num_threads");
    return a;
  }();
  return api;
}

}  // namespace

bool set_blas_threads(int threads) {
  static const auto set = find_blas<void (*)(int)>("openblas_set_num_threads");
  if (!set || threads < 1) return false;
  set(threads);
  return true;
}

int blas_threads() {
  static const auto get = find_blas<int (*)()>("openblas_get_num_threads");
  return get ? get() : 0;
}

int openmp_max_threads() {
  const OpenMp& api = openmp();
  return api.available() ? api.get_max_threads() : 0;
}

bool openmp_dynamic() {
  const OpenMp& api = openmp();
  return api.available() && api.get_dynamic() != 0;
}

ScopedBlasThreads::ScopedBlasThreads(int threads) : before_(blas_threads()) {
  if (before_ == threads || !set_blas_threads(threads)) before_ = 0;
}

ScopedBlasThreads::~ScopedBlasThreads() {
  if (before_ > 0) set_blas_threads(before_);
}

ScopedOpenMpThreads::ScopedOpenMpThreads(int threads) : threads_before_(0), dynamic_before_(false) {
  const OpenMp& api = openmp();
  if (!api.available() || threads < 1) return;
  threads_before_ = api.get_max_threads();
  dynamic_before_ = api.get_dynamic() != 0;
  api.set_dynamic(1);
  api.set_num_threads(threads);
}

ScopedOpenMpThreads::~ScopedOpenMpThreads() {
  const OpenMp& api = openmp();
  if (threads_before_ < 1) return;
  api.set_dynamic(dynamic_before_ ? 1 : 0);
  api.set_num_threads(threads_before_);
}

}  // namespace depict::solver
