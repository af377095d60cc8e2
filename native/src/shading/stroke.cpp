#include "depict/shading/stroke.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace depict::shading {
namespace {

[[noreturn]] void bad_attribute(const std::string& name, const std::string& range, double got) {
  throw std::invalid_argument("stroke " + name + " must be " + range + ", got " + std::to_string(got));
}

// Centripetal Catmull-Rom (Barry-Goldman pyramid) on the span p1 -> p2 at
// u in [0, 1].
Eigen::Vector2d catmull_rom(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1, const Eigen::Vector2d& p2,
                            const Eigen::Vector2d& p3, double u) {
  const auto knot = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return std::max(std::sqrt((b - a).norm()), 1e-9);
  };
  const double t0 = 0.0;
  const double t1 = t0 + knot(p0, p1);
  const double t2 = t1 + knot(p1, p2);
  const double t3 = t2 + knot(p2, p3);
  const double t = t1 + u * (t2 - t1);
  const Eigen::Vector2d a1 = ((t1 - t) * p0 + (t - t0) * p1) / (t1 - t0);
  const Eigen::Vector2d a2 = ((t2 - t) * p1 + (t - t1) * p2) / (t2 - t1);
  const Eigen::Vector2d a3 = ((t3 - t) * p2 + (t - t2) * p3) / (t3 - t2);
  const Eigen::Vector2d b1 = ((t2 - t) * a1 + (t - t0) * a2) / (t2 - t0);
  const Eigen::Vector2d b2 = ((t3 - t) * a2 + (t - t1) * a3) / (t3 - t1);
  return ((t2 - t) * b1 + (t - t1) * b2) / (t2 - t1);
}

}  // namespace

void StrokeAttributes::validate() const {
  if (!(width > 0.0) || !std::isfinite(width)) bad_attribute("width", "> 0 pixels", width);
  if (!(softness >= 0.0 && softness <= 1.0)) bad_attribute("softness", "in [0, 1]", softness);
  if (kind == StrokeKind::kShading) {
    if (!(opacity >= 0.0 && opacity <= 1.0)) bad_attribute("opacity", "in [0, 1]", opacity);
    const double max_value = mode == BlendMode::kReplace ? 1.0 : 1.5;
    if (!(value >= 0.0 && value <= max_value)) {
      bad_attribute("value", mode == BlendMode::kReplace ? "in [0, 1] in replace mode" : "in [0, 1.5] in multiply mode",
                    value);
    }
  }
}

double target_intensity(BlendMode mode, double original, double value, double opacity) {
  if (mode == BlendMode::kReplace) return opacity * value + (1.0 - opacity) * original;
  return opacity * std::min(1.0, value * original) + (1.0 - opacity) * original;
}

Curve2 smooth_base_curve(const Eigen::Ref<const Curve2>& points, double spacing, double step) {
  if (points.rows() == 0) throw std::invalid_argument("smooth_base_curve: the curve has no points");
  if (!points.allFinite()) throw std::invalid_argument("smooth_base_curve: the curve has non-finite points");
  if (!(spacing > 0.0) || !(step > 0.0)) {
    throw std::invalid_argument("smooth_base_curve: spacing and step must be > 0");
  }
  // Subsampling.
  std::vector<Eigen::Vector2d> kept{points.row(0).transpose()};
  for (Eigen::Index i = 1; i + 1 < points.rows(); ++i) {
    const Eigen::Vector2d p = points.row(i).transpose();
    if ((p - kept.back()).norm() >= spacing) kept.push_back(p);
  }
  if (points.rows() > 1) {
    const Eigen::Vector2d last = points.row(points.rows() - 1).transpose();
    if ((last - kept.back()).norm() >= spacing / 2.0) {
      kept.push_back(last);
    } else if (kept.size() > 1) {
      kept.back() = last;
    }
  }
  if (kept.size() == 1) return Curve2(kept.front().transpose());

  // Spline interpolation; end tangents by reflecting the neighbour.
  std::vector<Eigen::Vector2d> out{kept.front()};
  const std::size_t n = kept.size();
  for (std::size_t s = 0; s + 1 < n; ++s) {
    const Eigen::Vector2d& p1 = kept[s];
    const Eigen::Vector2d& p2 = kept[s + 1];
    const Eigen::Vector2d p0 = s > 0 ? kept[s - 1] : Eigen::Vector2d(2.0 * p1 - p2);
    const Eigen::Vector2d p3 = s + 2 < n ? kept[s + 2] : Eigen::Vector2d(2.0 * p2 - p1);
    const int pieces = std::max(1, static_cast<int>(std::ceil(4.0 * (p2 - p1).norm() / step)));
    for (int k = 1; k <= pieces; ++k) {
      const Eigen::Vector2d q = k == pieces ? p2 : catmull_rom(p0, p1, p2, p3, static_cast<double>(k) / pieces);
      // Guarantee the spacing even where the spline bulges.
      const Eigen::Vector2d prev = out.back();
      const double gap = (q - prev).norm();
      const int split = static_cast<int>(std::ceil(gap / step));
      for (int j = 1; j < split; ++j) out.push_back(prev + (q - prev) * (static_cast<double>(j) / split));
      out.push_back(q);
    }
  }
  Curve2 curve(static_cast<Eigen::Index>(out.size()), 2);
  for (std::size_t i = 0; i < out.size(); ++i) curve.row(static_cast<Eigen::Index>(i)) = out[i].transpose();
  return curve;
}

double curve_length(const Eigen::Ref<const Curve2>& curve) {
  double length = 0.0;
  for (Eigen::Index i = 1; i < curve.rows(); ++i) length += (curve.row(i) - curve.row(i - 1)).norm();
  return length;
}

double quadratic_bump(double t) {
  const double a = std::abs(t);
  if (a <= 0.5) return 1.0 - 2.0 * a * a;
  if (a <= 1.0) return 2.0 * (1.0 - a) * (1.0 - a);
  return 0.0;
}

double WeightProfile::operator()(double r) const {
  const double half = width / 2.0;
  const double s = std::abs(r);
  // Nearest boundary dip: at +w/2 for r >= 0; with overlapping dips
  // (d > w/2) the dip of the other boundary, at -w/2, may be deeper.
  double bump = quadratic_bump((s - half) / d);
  bump = std::max(bump, quadratic_bump((s + half) / d));
  return 1.0 - c * bump;
}

WeightProfile WeightProfile::from_softness(double width, double softness, double d, double min_weight) {
  WeightProfile h;
  h.width = width;
  h.d = std::clamp(d, 1e-6 * width, width / 2.0);
  h.c = std::clamp(1.0 - softness * h.d / (width / 2.0), 0.0, 1.0 - min_weight);
  return h;
}

}  // namespace depict::shading
