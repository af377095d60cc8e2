// Python bindings of depict/solver: the thread limits of the libraries
// under CHOLMOD (thread_limits.h) and FactorizationError, a RuntimeError
// with a `kind` ("not_positive_definite", ...; sparse_factorization.h).
#include <pybind11/pybind11.h>

#include "bindings.h"
#include "depict/solver/sparse_factorization.h"
#include "depict/solver/thread_limits.h"
#include "errors.h"

namespace py = pybind11;

namespace depict::python {
namespace {

void bind_thread_limits(py::module_& m) {
  m.def("blas_threads", &solver::blas_threads,
        "The BLAS thread count under CHOLMOD, or 0 when the loaded BLAS does not say (netlib).");
  m.def("set_blas_threads", &solver::set_blas_threads, py::arg("threads"),
        "Sets the BLAS thread count (>= 1); False when the loaded BLAS has no thread control.");
  m.def("openmp_max_threads", &solver::openmp_max_threads,
        "The calling thread's OpenMP team limit in the loaded libgomp, or 0 without it.");
}

}  // namespace

void bind_solver(py::module_& m) {
  register_error<solver::FactorizationError>(m, "FactorizationError", PyExc_RuntimeError);
  bind_thread_limits(m);
}

}  // namespace depict::python
