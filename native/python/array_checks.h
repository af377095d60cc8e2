// Boundary checks for NumPy arrays handed to the native core.
//
// Bindings take Eigen::Ref<const ...> with py::arg().noconvert(), so an
// array whose dtype or layout would need a copy is refused instead of being
// silently converted. pybind11 then only says "incompatible function
// arguments" (TypeError); these helpers turn that into a ValueError naming
// what was received and what was expected. Typical use is a fallback
// overload registered after the Ref one (see bind_geometry.cpp):
//
//   m.def("f", &f, py::arg("V").noconvert(), py::arg("F").noconvert());
//   m.def("f", [](py::object V, py::object F) {
//     require_vertices(V, "V"); require_faces(F, "F"); throw_unmatched("f");
//   }, py::arg("V"), py::arg("F"));
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

namespace depict::python {

// "(4, 2)" for a 2-d array; "(7,)" for 1-d.
inline std::string shape_string(const pybind11::array& a) {
  std::string s = "(";
  for (pybind11::ssize_t d = 0; d < a.ndim(); ++d) {
    s += (d ? ", " : "") + std::to_string(a.shape(d));
  }
  return s + (a.ndim() == 1 ? ",)" : ")");
}

// What the caller passed, for error messages: "an array of dtype int64 and
// shape (4, 2)", "... that is not C-contiguous", or "an object of type list".
inline std::string describe(pybind11::handle obj) {
  if (!pybind11::isinstance<pybind11::array>(obj)) {
    return "an object of type " +
           std::string(pybind11::str(pybind11::type::handle_of(obj).attr("__name__")));
  }
  const auto a = pybind11::reinterpret_borrow<pybind11::array>(obj);
  std::string s = "an array of dtype " + std::string(pybind11::str(a.dtype())) + " and shape " +
                  shape_string(a);
  if (!(a.flags() & pybind11::array::c_style)) s += " that is not C-contiguous";
  return s;
}

// Throws ValueError unless obj is a C-contiguous NumPy array of dtype
// Scalar with shape (n, cols), n >= 0: exactly what a noconvert
// Eigen::Ref<const Matrix<Scalar, Dynamic, cols, RowMajor>> accepts.
template <typename Scalar>
void require_matrix(pybind11::handle obj, const char* name, pybind11::ssize_t cols,
                    const char* dtype_name) {
  bool ok = pybind11::isinstance<pybind11::array_t<Scalar>>(obj);
  if (ok) {
    const auto a = pybind11::reinterpret_borrow<pybind11::array>(obj);
    ok = a.ndim() == 2 && a.shape(1) == cols && (a.flags() & pybind11::array::c_style);
  }
  if (!ok) {
    throw pybind11::value_error(std::string(name) + " must be a C-contiguous " + dtype_name +
                                " array of shape (n, " + std::to_string(cols) + "); got " +
                                describe(obj));
  }
}

// Vertex positions: float64, (n, 3), C-contiguous (types.h Vertices).
inline void require_vertices(pybind11::handle obj, const char* name = "V") {
  require_matrix<double>(obj, name, 3, "float64");
}

// Triangles: int32, (m, 3), C-contiguous (types.h Faces).
inline void require_faces(pybind11::handle obj, const char* name = "F") {
  require_matrix<std::int32_t>(obj, name, 3, "int32");
}

// Scalars and small fixed vectors (points, directions, weights) at the
// boundary: ValueError naming the argument unless every entry is finite,
// so that NaN or inf never comes back out as a result.
inline double require_finite(double x, const char* name) {
  if (!std::isfinite(x)) {
    throw pybind11::value_error(std::string(name) + " must be finite; got " + std::to_string(x));
  }
  return x;
}
template <typename Derived>
const Derived& require_finite(const Eigen::MatrixBase<Derived>& x, const char* name) {
  if (!x.allFinite()) {
    std::string values;
    for (Eigen::Index r = 0; r < x.rows(); ++r)
      for (Eigen::Index c = 0; c < x.cols(); ++c) values += (values.empty() ? "" : ", ") + std::to_string(x(r, c));
    throw pybind11::value_error(std::string(name) + " must be finite; got (" + values + ")");
  }
  return x.derived();
}

// Coordinates, lengths and factors of the drawing-scale areas (annotate,
// shading, touch: pixels, world units of a scene, millimetres of a touch
// pad): ValueError naming the argument past kMaxMagnitude, far beyond any
// image or scene, so that no product of a few of them overflows to inf.
constexpr double kMaxMagnitude = 1e12;
inline std::string short_number(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", x);
  return text;
}
inline double require_moderate(double x, const char* name) {
  if (!(std::abs(x) <= kMaxMagnitude)) {
    throw pybind11::value_error(std::string(name) + " must be finite and within +-1e12; got " + short_number(x));
  }
  return x;
}
template <typename Derived>
const Derived& require_moderate(const Eigen::MatrixBase<Derived>& x, const char* name) {
  for (Eigen::Index r = 0; r < x.rows(); ++r)
    for (Eigen::Index c = 0; c < x.cols(); ++c)
      if (!(std::abs(x(r, c)) <= kMaxMagnitude)) {
        throw pybind11::value_error(std::string(name) + " must be finite and within +-1e12; got " +
                                    short_number(x(r, c)) + " at [" + std::to_string(r) +
                                    (x.cols() > 1 ? ", " + std::to_string(c) : std::string()) + "]");
      }
  return x.derived();
}

// Counts that size an allocation or a loop (samples, segments, smoothing
// iterations): ValueError outside [lo, hi], so that no caller can ask the
// core for gigabytes or hours. kMaxCount is far above any drawing's or
// mesh's need (a million samples of one curve).
constexpr int kMaxCount = 1 << 20;
inline int require_count(long long n, const char* name, long long lo = 0, long long hi = kMaxCount) {
  if (n < lo || n > hi) {
    throw pybind11::value_error(std::string(name) + " must be between " + std::to_string(lo) + " and " +
                                std::to_string(hi) + "; got " + std::to_string(n));
  }
  return static_cast<int>(n);
}

// A sparse matrix as COO triplets (rows int32 (nnz,), cols int32 (nnz,),
// values float64 (nnz,), shape (rows, cols)), entries in storage order:
// scipy.sparse.coo_array((values, (rows, cols)), shape=shape) rebuilds it.
template <typename Scalar, int Options, typename Index>
pybind11::tuple to_coo(const Eigen::SparseMatrix<Scalar, Options, Index>& A) {
  const auto nnz = static_cast<pybind11::ssize_t>(A.nonZeros());
  pybind11::array_t<std::int32_t> rows(nnz), cols(nnz);
  pybind11::array_t<double> values(nnz);
  auto r = rows.mutable_unchecked<1>();
  auto c = cols.mutable_unchecked<1>();
  auto v = values.mutable_unchecked<1>();
  pybind11::ssize_t k = 0;
  for (Eigen::Index j = 0; j < A.outerSize(); ++j) {
    for (typename Eigen::SparseMatrix<Scalar, Options, Index>::InnerIterator it(A, j); it; ++it, ++k) {
      r(k) = static_cast<std::int32_t>(it.row());
      c(k) = static_cast<std::int32_t>(it.col());
      v(k) = static_cast<double>(it.value());
    }
  }
  return pybind11::make_tuple(rows, cols, values, pybind11::make_tuple(A.rows(), A.cols()));
}

// A bool array of shape (n,) (NumPy's bool dtype, any layout) as one flag
// per entry; ValueError naming `what` (e.g. "one entry per vertex") otherwise.
inline std::vector<bool> to_bool_mask(pybind11::handle obj, const char* name, Eigen::Index n, const char* what) {
  const bool ok = pybind11::isinstance<pybind11::array_t<bool>>(obj) &&
                  pybind11::reinterpret_borrow<pybind11::array>(obj).ndim() == 1 &&
                  pybind11::reinterpret_borrow<pybind11::array>(obj).shape(0) == n;
  if (!ok) {
    throw pybind11::value_error(std::string(name) + " must be a bool array of shape (" + std::to_string(n) +
                                ",), " + what + "; got " + describe(obj));
  }
  const auto view = pybind11::reinterpret_borrow<pybind11::array_t<bool>>(obj).unchecked<1>();
  std::vector<bool> mask(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) mask[static_cast<std::size_t>(i)] = view(i);
  return mask;
}

// Flags (std::vector<bool>, or <char> with nonzero = set) as a NumPy bool
// array of shape (n,); an empty mask means all clear.
template <typename Flag>
pybind11::array_t<bool> to_bool_array(const std::vector<Flag>& mask, std::size_t n) {
  pybind11::array_t<bool> out(static_cast<pybind11::ssize_t>(n));
  auto w = out.mutable_unchecked<1>();
  for (std::size_t i = 0; i < n; ++i) w(static_cast<pybind11::ssize_t>(i)) = !mask.empty() && mask[i];
  return out;
}
template <typename Flag>
pybind11::array_t<bool> to_bool_array(const std::vector<Flag>& mask) {
  return to_bool_array(mask, mask.size());
}

// For a fallback overload whose array checks all passed: some other
// argument has the wrong type.
[[noreturn]] inline void throw_unmatched(const char* function) {
  throw pybind11::type_error(std::string(function) + ": incompatible argument types");
}

}  // namespace depict::python
