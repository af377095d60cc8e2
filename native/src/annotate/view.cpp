#include "depict/annotate/view.h"

#include "common.h"

namespace depict::annotate {

using detail::invalid;

void validate_view(const View& view) {
  auto ok = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!ok(view.width) || !ok(view.height) || !ok(view.pixel_size)) {
    invalid("view: width, height and pixel_size must be finite and > 0, got " + std::to_string(view.width) +
            ", " + std::to_string(view.height) + ", " + std::to_string(view.pixel_size));
  }
  detail::require_moderate(view.width, "view: width");
  detail::require_moderate(view.height, "view: height");
  detail::require_moderate(view.pixel_size, "view: pixel_size");
}

double view_width(const View& view) {
  validate_view(view);
  return view.width * view.pixel_size;
}

Points2 image_to_world(const View& view, const Points2& pixels) {
  validate_view(view);
  if (!pixels.allFinite()) invalid("image_to_world: non-finite pixel position");
  Points2 out(pixels.rows(), 2);
  out.col(0) = (pixels.col(0).array() - view.width / 2.0) * view.pixel_size;
  out.col(1) = (view.height / 2.0 - pixels.col(1).array()) * view.pixel_size;
  return out;
}

Points2 world_to_image(const View& view, const Points2& world) {
  validate_view(view);
  if (!world.allFinite()) invalid("world_to_image: non-finite world position");
  Points2 out(world.rows(), 2);
  out.col(0) = world.col(0).array() / view.pixel_size + view.width / 2.0;
  out.col(1) = view.height / 2.0 - world.col(1).array() / view.pixel_size;
  if (!out.allFinite()) invalid("world_to_image: the pixel positions overflow (pixel_size too small)");
  return out;
}

void validate_plane(const Plane& plane) {
  if (!plane.point.allFinite() || !plane.normal.allFinite() || !(std::abs(plane.normal.norm() - 1.0) <= 1e-6)) {
    invalid("plane: point and normal must be finite and the normal of unit length, got normal (" +
            std::to_string(plane.normal.x()) + ", " + std::to_string(plane.normal.y()) + ", " +
            std::to_string(plane.normal.z()) + ")");
  }
  detail::require_moderate(plane.point, "plane: point");
}

Vertices reflect_across(const Vertices& X, const Plane& plane) {
  validate_plane(plane);
  detail::require_moderate(X, "reflect_across: the points");
  Vertices out(X.rows(), 3);
  for (Eigen::Index i = 0; i < X.rows(); ++i) {
    out.row(i) = reflect_across(Eigen::Vector3d(X.row(i).transpose()), plane).transpose();
  }
  return out;
}

Eigen::Vector3d reflect_across(const Eigen::Vector3d& x, const Plane& plane) {
  validate_plane(plane);
  detail::require_moderate(x, "reflect_across: the point");
  return x - 2.0 * (x - plane.point).dot(plane.normal) * plane.normal;
}

double detail::monotone_cubic(const std::vector<double>& x, const std::vector<double>& y, double at) {
  const std::size_t n = x.size();
  if (n == 1 || at <= x.front()) return y.front();
  if (at >= x.back()) return y.back();
  // Segment k with x_k <= at < x_{k+1}.
  std::size_t k = 0;
  while (k + 2 < n && at >= x[k + 1]) ++k;
  auto slope = [&](std::size_t i) { return (y[i + 1] - y[i]) / (x[i + 1] - x[i]); };
  // Fritsch-Carlson tangents: harmonic-style limiting keeps monotone data monotone.
  auto tangent = [&](std::size_t i) {
    if (n == 2) return slope(0);
    if (i == 0 || i == n - 1) {
      // One-sided three-point end tangent, limited so the end stays monotone.
      const std::size_t a0 = i == 0 ? 0 : n - 2, a1 = i == 0 ? 1 : n - 3;
      const double h0 = x[a0 + 1] - x[a0], h1 = x[a1 + 1] - x[a1];
      const double d0 = slope(a0), d1 = slope(a1);
      double m = ((2.0 * h0 + h1) * d0 - h0 * d1) / (h0 + h1);
      if (m * d0 <= 0.0) m = 0.0;
      else if (d0 * d1 < 0.0 && std::abs(m) > 3.0 * std::abs(d0)) m = 3.0 * d0;
      return m;
    }
    const double a = slope(i - 1), b = slope(i);
    if (a * b <= 0.0) return 0.0;
    const double wa = 2.0 * (x[i + 1] - x[i]) + (x[i] - x[i - 1]);
    const double wb = (x[i + 1] - x[i]) + 2.0 * (x[i] - x[i - 1]);
    return (wa + wb) / (wa / a + wb / b);
  };
  const double h = x[k + 1] - x[k];
  const double u = (at - x[k]) / h;
  const double m0 = tangent(k) * h, m1 = tangent(k + 1) * h;
  const double u2 = u * u, u3 = u2 * u;
  return (2 * u3 - 3 * u2 + 1) * y[k] + (u3 - 2 * u2 + u) * m0 + (-2 * u3 + 3 * u2) * y[k + 1] +
         (u3 - u2) * m1;
}

double detail::monotone_cubic_derivative(const std::vector<double>& x, const std::vector<double>& y,
                                         double at) {
  // Central difference of the interpolant; it is C1, so this is accurate
  // to O(eps^2) and avoids duplicating the tangent logic.
  const double span = x.size() > 1 ? (x.back() - x.front()) : 1.0;
  const double eps = 1e-6 * (span > 0.0 ? span : 1.0);
  return (monotone_cubic(x, y, at + eps) - monotone_cubic(x, y, at - eps)) / (2.0 * eps);
}

}  // namespace depict::annotate
