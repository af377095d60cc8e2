// Thread counts of the libraries under CHOLMOD: its BLAS and its OpenMP
// runtime, read and set at run time, with scoped guards that restore them.
//
// BLAS: Debian's OpenBLAS (pthread build) starts one worker per core. When
// Depict already runs two factorizations side by side, those workers
// oversubscribe the cores and spin, which made a 46k-vertex shading stroke
// 2-3x slower than with one BLAS thread. The BLAS is picked at run time
// (Debian's alternatives), so the control is looked up at run time too.
//
// OpenMP: Debian's CHOLMOD asks for num_threads(4) in its supernodal loops
// whatever the machine; on two cores a factorization ran ~4x slower. With
// dynamic adjustment on, libgomp caps a team at the calling thread's
// nthreads-var, which ScopedOpenMpThreads sets (per thread: two threads
// factoring side by side each keep their own limit).
//
// Each function is looked up where CHOLMOD's calls go: the global scope
// when the program loads the library itself (Debian's Blender), else among
// the dependencies of the object this code is linked into (inside a Python
// extension module its libraries are not global, and a wheel's bundled
// copies carry hashed names), else in the library loaded under its system
// name (libopenblas.so.0 or the libblas.so.3 alternative; libgomp.so.1).
// With any other BLAS or OpenMP runtime (or none) these calls do nothing.
#pragma once

namespace depict::solver {

// Sets the BLAS thread count (>= 1). Returns false when the loaded BLAS
// has no thread control (netlib, for instance).
bool set_blas_threads(int threads);

// The BLAS thread count, or 0 when the loaded BLAS does not say.
int blas_threads();

// The calling thread's OpenMP team limit (omp_get_max_threads) and whether
// dynamic adjustment is on; 0 and false without libgomp.
int openmp_max_threads();
bool openmp_dynamic();

// `threads` (>= 1) BLAS threads while it lives, then the count before. Does
// nothing when the BLAS has no thread control or already runs `threads`.
class ScopedBlasThreads {
 public:
  explicit ScopedBlasThreads(int threads);
  ~ScopedBlasThreads();
  ScopedBlasThreads(const ScopedBlasThreads&) = delete;
  ScopedBlasThreads& operator=(const ScopedBlasThreads&) = delete;

 private:
  int before_;  // 0: left as it was
};

// At most `threads` (>= 1) threads in the OpenMP teams the calling thread
// starts while it lives (dynamic adjustment on, nthreads-var = threads),
// then both settings as before. Does nothing without libgomp.
class ScopedOpenMpThreads {
 public:
  explicit ScopedOpenMpThreads(int threads);
  ~ScopedOpenMpThreads();
  ScopedOpenMpThreads(const ScopedOpenMpThreads&) = delete;
  ScopedOpenMpThreads& operator=(const ScopedOpenMpThreads&) = delete;

 private:
  int threads_before_;  // 0: left as it was
  bool dynamic_before_;
};

}  // namespace depict::solver
