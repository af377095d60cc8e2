// Helpers shared by the annotate sources (not part of the public API).
#pragma once

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "depict/annotate/types.h"

namespace depict::annotate::detail {

[[noreturn]] inline void fail(AnnotateError::Kind kind, const std::string& message) {
  throw AnnotateError(kind, message);
}

[[noreturn]] inline void invalid(const std::string& message) {
  throw AnnotateError(AnnotateError::Kind::kInvalidArgument, message);
}

template <typename Derived>
bool all_finite(const Eigen::DenseBase<Derived>& m) {
  return m.allFinite();
}

// x in 6 significant digits (1e+300, not 300 digits), for messages.
inline std::string number(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", x);
  return text;
}

// AnnotateError(kInvalidArgument) "<what> must be finite and within
// +-1e12" unless every entry is (kMaxMagnitude).
inline void require_moderate(double x, const char* what) {
  if (!(std::abs(x) <= kMaxMagnitude)) {
    invalid(std::string(what) + " must be finite and within +-1e12, got " + number(x));
  }
}
template <typename Derived>
void require_moderate(const Eigen::DenseBase<Derived>& m, const char* what) {
  if (!(m.derived().array().abs() <= kMaxMagnitude).all()) {
    invalid(std::string(what) + " must be finite and within +-1e12");
  }
}

inline int to_int(Eigen::Index i) { return static_cast<int>(i); }

inline std::string shape_of(Eigen::Index rows, Eigen::Index cols) {
  return "(" + std::to_string(rows) + ", " + std::to_string(cols) + ")";
}

// Fritsch-Carlson monotone cubic Hermite interpolation of (x_k, y_k),
// x strictly increasing, constant beyond the ends.
double monotone_cubic(const std::vector<double>& x, const std::vector<double>& y, double at);

// Same, and its derivative d y / d at.
double monotone_cubic_derivative(const std::vector<double>& x, const std::vector<double>& y, double at);

inline double smoothstep(double u) {
  if (u <= 0.0) return 0.0;
  if (u >= 1.0) return 1.0;
  return u * u * (3.0 - 2.0 * u);
}

}  // namespace depict::annotate::detail

#include "depict/annotate/cylinder.h"

namespace depict::annotate::detail {

// Radii of every key for `segments` directions, in key order.
std::vector<Eigen::VectorXd> key_radii(const std::vector<SectionKey>& keys, int segments);

// Blend of the key radii at t: smoothstep between the neighbouring keys,
// constant beyond the first and last key; all ones without keys.
Eigen::VectorXd blend_radii(const std::vector<SectionKey>& keys, const std::vector<Eigen::VectorXd>& radii,
                            double t, int segments);

}  // namespace depict::annotate::detail
