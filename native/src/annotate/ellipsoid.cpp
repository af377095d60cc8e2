#include "depict/annotate/ellipsoid.h"

#include <algorithm>
#include <cmath>
#include <complex>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>

#include "common.h"
#include "depict/annotate/polyline.h"

namespace depict::annotate {

using detail::fail;
using detail::invalid;
using Eigen::Vector2d;
using Eigen::Vector3d;
using Kind = AnnotateError::Kind;

namespace {

[[noreturn]] void degenerate(const std::string& why) {
  fail(Kind::kDegenerateEllipse, "ellipse fit: " + why + "; draw a rounder closed stroke");
}

}  // namespace

Ellipse2 fit_ellipse(const Points2& points) {
  if (!points.allFinite()) invalid("ellipse fit: non-finite stroke point");
  const Points2 P = remove_close_points(points, 0.0);
  if (P.rows() < 5) degenerate("at least 5 distinct points are needed, got " + std::to_string(P.rows()));
  // Centre and scale to unit spread for conditioning.
  const Eigen::RowVector2d mean = P.colwise().mean();
  Points2 Q = P.rowwise() - mean;
  const double spread = std::sqrt(Q.squaredNorm() / static_cast<double>(Q.rows()));
  if (!(spread > 0.0)) degenerate("all points coincide");
  Q /= spread;
  const Eigen::Matrix2d cov = Q.transpose() * Q / static_cast<double>(Q.rows());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> ces(cov);
  if (ces.eigenvalues()(0) < 1e-8 * ces.eigenvalues()(1)) degenerate("the points are (nearly) collinear");

  // Direct least-squares fit, split into quadratic and linear parts.
  const Eigen::Index n = Q.rows();
  Eigen::MatrixXd D1(n, 3), D2(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double x = Q(i, 0), y = Q(i, 1);
    D1.row(i) << x * x, x * y, y * y;
    D2.row(i) << x, y, 1.0;
  }
  const Eigen::Matrix3d S1 = D1.transpose() * D1, S2 = D1.transpose() * D2, S3 = D2.transpose() * D2;
  const Eigen::FullPivLU<Eigen::Matrix3d> s3(S3);
  if (!s3.isInvertible()) degenerate("the points do not span the plane");
  const Eigen::Matrix3d T = -s3.solve(S2.transpose());
  const Eigen::Matrix3d M = S1 + S2 * T;
  // Premultiply by the inverse of the constraint matrix [0 0 2; 0 -1 0; 2 0 0].
  Eigen::Matrix3d R;
  R.row(0) = M.row(2) / 2.0;
  R.row(1) = -M.row(1);
  R.row(2) = M.row(0) / 2.0;
  const Eigen::EigenSolver<Eigen::Matrix3d> es(R);
  if (es.info() != Eigen::Success) degenerate("the eigenproblem failed");
  Eigen::Vector3d a1 = Eigen::Vector3d::Zero();
  bool found = false;
  double best = 0.0;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(es.eigenvalues()(k).imag()) > 1e-9 * (1.0 + std::abs(es.eigenvalues()(k).real()))) continue;
    const Eigen::Vector3d v = es.eigenvectors().col(k).real();
    const double cond = 4.0 * v(0) * v(2) - v(1) * v(1);
    if (cond > 0.0 && cond / v.squaredNorm() > best) {
      best = cond / v.squaredNorm();
      a1 = v;
      found = true;
    }
  }
  if (!found) degenerate("no ellipse fits the points");
  const Eigen::Vector3d a2 = T * a1;
  const double A = a1(0), B = a1(1), C = a1(2), D = a2(0), E = a2(1), F = a2(2);
  Eigen::Matrix2d Hm;
  Hm << 2 * A, B, B, 2 * C;
  const Vector2d c = Hm.fullPivLu().solve(Vector2d(-D, -E));
  const double F0 = A * c.x() * c.x() + B * c.x() * c.y() + C * c.y() * c.y() + D * c.x() + E * c.y() + F;
  Eigen::Matrix2d Qf;
  Qf << A, B / 2, B / 2, C;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> qes(Qf);
  const Vector2d lambda = qes.eigenvalues();  // ascending
  const double r0 = -F0 / lambda(0), r1 = -F0 / lambda(1);
  if (!(r0 > 0.0) || !(r1 > 0.0) || !std::isfinite(r0) || !std::isfinite(r1)) degenerate("the fitted conic is not a real ellipse");
  // |lambda| smaller -> longer axis.
  const bool first_major = std::abs(lambda(0)) <= std::abs(lambda(1));
  const double major = std::sqrt(first_major ? r0 : r1) * spread;
  const double minor = std::sqrt(first_major ? r1 : r0) * spread;
  Vector2d u = qes.eigenvectors().col(first_major ? 0 : 1);
  if (u.x() < 0.0 || (u.x() == 0.0 && u.y() < 0.0)) u = -u;
  Ellipse2 out;
  out.center = mean.transpose() + spread * c;
  out.major = major;
  out.minor = minor;
  out.angle = std::atan2(u.y(), u.x());
  if (out.angle <= -M_PI / 2) out.angle += M_PI;
  const double diagonal = (P.colwise().maxCoeff() - P.colwise().minCoeff()).norm();
  if (!(minor >= 1e-3 * major)) degenerate("the ellipse is a needle (axis ratio below 1e-3)");
  if (major > 20.0 * diagonal) degenerate("the stroke is nearly straight (the fitted ellipse is huge)");
  if (!out.center.allFinite()) degenerate("the fitted centre is not finite");
  return out;
}

Points2 ellipse_points(const Ellipse2& e, int n) {
  if (n < 3) invalid("ellipse_points: n must be >= 3");
  if (!e.center.allFinite() || !std::isfinite(e.angle) || !(e.minor > 0.0) || !(e.minor <= e.major) ||
      !std::isfinite(e.major)) {
    invalid("ellipse_points: need a finite ellipse with 0 < minor <= major, got minor " + std::to_string(e.minor) +
            ", major " + std::to_string(e.major));
  }
  detail::require_moderate(e.center, "ellipse_points: the centre");
  detail::require_moderate(e.major, "ellipse_points: major");
  const Vector2d u(std::cos(e.angle), std::sin(e.angle)), v(-u.y(), u.x());
  Points2 P(n, 2);
  for (int k = 0; k < n; ++k) {
    const double a = 2.0 * M_PI * k / n;
    P.row(k) = (e.center + e.major * std::cos(a) * u + e.minor * std::sin(a) * v).transpose();
  }
  return P;
}

EllipsoidSpec ellipsoid_from_stroke(const Points2& stroke_px, const View& view, double min_stroke_length_px) {
  validate_view(view);
  if (!stroke_px.allFinite()) invalid("ellipsoid_from_stroke: non-finite stroke point");
  detail::require_moderate(min_stroke_length_px, "ellipsoid_from_stroke: min_stroke_length_px");
  const Points2 cleaned = remove_close_points(stroke_px, 0.5);
  const double length = polyline_length(cleaned);
  if (cleaned.rows() < 2 || length < min_stroke_length_px || length <= 0.0) {
    fail(Kind::kStrokeTooShort, "ellipsoid_from_stroke: the stroke is too short (" + std::to_string(length) +
                                    " px, at least " + std::to_string(min_stroke_length_px) + " px needed)");
  }
  EllipsoidSpec spec;
  spec.ellipse = fit_ellipse(image_to_world(view, cleaned));
  return spec;
}

void validate_ellipsoid(const EllipsoidSpec& spec) {
  const Ellipse2& e = spec.ellipse;
  if (!e.center.allFinite() || !std::isfinite(e.major) || !std::isfinite(e.minor) || !std::isfinite(e.angle) ||
      !std::isfinite(spec.depth) || !std::isfinite(spec.tilt)) {
    invalid("ellipsoid: non-finite parameter");
  }
  if (!(e.minor > 0.0) || e.minor > e.major) {
    invalid("ellipsoid: need 0 < minor <= major, got minor " + std::to_string(e.minor) + ", major " +
            std::to_string(e.major));
  }
  if (std::abs(spec.tilt) >= M_PI / 2) invalid("ellipsoid: tilt must be in (-pi/2, pi/2)");
  detail::require_moderate(e.center, "ellipsoid: the centre");
  detail::require_moderate(e.major, "ellipsoid: major");
  detail::require_moderate(spec.depth, "ellipsoid: depth");
}

Ellipsoid solve_ellipsoid(const EllipsoidSpec& spec) {
  validate_ellipsoid(spec);
  const Ellipse2& e = spec.ellipse;
  const Vector3d u(std::cos(e.angle), std::sin(e.angle), 0.0);
  const Vector3d v = Vector3d::UnitZ().cross(u);
  const Vector3d N = std::cos(spec.tilt) * u + std::sin(spec.tilt) * Vector3d::UnitZ();
  const double s = std::sin(spec.tilt), c = std::cos(spec.tilt);
  const double A = std::sqrt(std::max(e.major * e.major - e.minor * e.minor * s * s, 0.0)) / c;
  Ellipsoid out;
  out.center = Vector3d(e.center.x(), e.center.y(), spec.depth);
  out.axes.col(0) = N;
  out.axes.col(1) = v;
  out.axes.col(2) = N.cross(v);
  out.radii = Vector3d(std::max(A, e.minor), e.minor, e.minor);
  out.sheet = spec.sheet;
  return out;
}

void validate_solved_ellipsoid(const Ellipsoid& el) {
  if (!el.center.allFinite() || !el.axes.allFinite() || !el.radii.allFinite() || !(el.radii.minCoeff() > 0.0) ||
      !((el.axes.transpose() * el.axes - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() <= 1e-6)) {
    invalid("ellipsoid: need a finite centre, radii > 0 and orthonormal axes (use solve_ellipsoid)");
  }
  detail::require_moderate(el.center, "ellipsoid: the centre");
  detail::require_moderate(el.radii, "ellipsoid: radii");
}

Plane ellipsoid_symmetry_plane(const Ellipsoid& ellipsoid) {
  validate_solved_ellipsoid(ellipsoid);
  const int normal = ellipsoid.sheet == EllipsoidSheet::kThroughLongAxis ? 1 : 0;
  return Plane{ellipsoid.center, ellipsoid.axes.col(normal).normalized()};
}

double ellipsoid_length(const Ellipsoid& ellipsoid) {
  validate_solved_ellipsoid(ellipsoid);
  return 2.0 * ellipsoid.radii(0);
}

double major_for_long_radius(const EllipsoidSpec& spec, double long_radius) {
  validate_ellipsoid(spec);
  if (!(long_radius > 0.0) || !std::isfinite(long_radius)) invalid("major_for_long_radius: radius must be > 0");
  detail::require_moderate(long_radius, "major_for_long_radius: radius");
  const double s = std::sin(spec.tilt), c = std::cos(spec.tilt);
  const double b = spec.ellipse.minor;
  return std::sqrt(long_radius * long_radius * c * c + b * b * s * s);
}

PrimitiveMesh ellipsoid_surface(const Ellipsoid& el, const SurfaceOptions& options) {
  validate_surface_options(options);
  validate_solved_ellipsoid(el);
  const int M = options.segments, R = options.ellipsoid_rings;
  const Vector3d N = el.axes.col(0), v = el.axes.col(1), w = el.axes.col(2);
  PrimitiveMesh mesh;
  mesh.V.resize(2 + (R - 1) * M, 3);
  mesh.V.row(0) = (el.center - el.radii(0) * N).transpose();
  for (int r = 1; r < R; ++r) {
    const double a = M_PI * r / R;
    for (int k = 0; k < M; ++k) {
      const double b = 2.0 * M_PI * k / M;
      const Vector3d p = el.center - el.radii(0) * std::cos(a) * N +
                         std::sin(a) * (el.radii(1) * std::cos(b) * v + el.radii(2) * std::sin(b) * w);
      mesh.V.row(1 + (r - 1) * M + k) = p.transpose();
    }
  }
  const int top = 1 + (R - 1) * M;
  mesh.V.row(top) = (el.center + el.radii(0) * N).transpose();
  auto ring = [&](int r, int k) { return 1 + (r - 1) * M + (k % M); };
  mesh.F.resize(2 * M * (R - 2) + 2 * M, 3);
  Eigen::Index f = 0;
  for (int r = 1; r + 1 < R; ++r) {
    for (int k = 0; k < M; ++k) {
      mesh.F.row(f++) << ring(r, k), ring(r, k + 1), ring(r + 1, k + 1);
      mesh.F.row(f++) << ring(r, k), ring(r + 1, k + 1), ring(r + 1, k);
    }
  }
  for (int k = 0; k < M; ++k) {
    mesh.F.row(f++) << 0, ring(1, k + 1), ring(1, k);
    mesh.F.row(f++) << ring(R - 1, k), ring(R - 1, k + 1), top;
  }
  return mesh;
}

Vertices ellipsoid_cross_section(const Ellipsoid& el, int n) {
  if (n < 3) invalid("ellipsoid_cross_section: n must be >= 3");
  validate_solved_ellipsoid(el);
  Vertices out(n, 3);
  for (int k = 0; k < n; ++k) {
    const double b = 2.0 * M_PI * k / n;
    out.row(k) = (el.center + el.radii(1) * (std::cos(b) * el.axes.col(1) + std::sin(b) * el.axes.col(2))).transpose();
  }
  return out;
}

}  // namespace depict::annotate
