#include "depict/annotate/stroke_width.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "common.h"
#include "depict/annotate/polyline.h"

namespace depict::annotate {

using detail::invalid;

std::optional<double> radius_from_alpha(const Points2& stroke, const AlphaImage& alpha, double threshold,
                                        int samples) {
  if (!stroke.allFinite()) invalid("radius_from_alpha: non-finite stroke point");
  if (alpha.rows() == 0 || alpha.cols() == 0) invalid("radius_from_alpha: the image is empty");
  if (samples < 1 || samples > 4096) {
    invalid("radius_from_alpha: samples must be in [1, 4096], got " + std::to_string(samples));
  }
  if (!(threshold > 0.0 && threshold <= 1.0)) {
    invalid("radius_from_alpha: the threshold must be in (0, 1], got " + std::to_string(threshold));
  }
  if (stroke.rows() < 2) invalid("radius_from_alpha: the stroke needs 2 distinct points");
  const double length = polyline_length(stroke);
  if (!(length > 0.0) || !std::isfinite(length)) invalid("radius_from_alpha: the stroke needs 2 distinct points");
  const Eigen::Index width = alpha.cols(), height = alpha.rows();
  auto opaque = [&](const Eigen::Vector2d& p) {
    const double x = std::floor(p.x()), y = std::floor(p.y());
    if (x < 0.0 || y < 0.0 || x >= static_cast<double>(width) || y >= static_cast<double>(height)) return false;
    return alpha(static_cast<Eigen::Index>(y), static_cast<Eigen::Index>(x)) >= threshold;
  };
  const int reach = static_cast<int>(std::max(width, height));
  std::vector<double> radii;
  Eigen::Index segment = 0;
  double walked = 0.0;  // arc length at the start of `segment`
  for (int k = 0; k < samples; ++k) {
    const double at = length * (k + 0.5) / samples;
    auto seg_length = [&](Eigen::Index i) { return (stroke.row(i + 1) - stroke.row(i)).norm(); };
    while (segment + 2 < stroke.rows() && walked + seg_length(segment) < at) walked += seg_length(segment++);
    const Eigen::Vector2d a = stroke.row(segment).transpose(), b = stroke.row(segment + 1).transpose();
    const double l = (b - a).norm();
    if (!(l > 0.0)) continue;
    const Eigen::Vector2d tangent = (b - a) / l, normal(-tangent.y(), tangent.x());
    const Eigen::Vector2d p = a + std::clamp((at - walked) / l, 0.0, 1.0) * (b - a);
    if (!opaque(p)) continue;
    int left = 0, right = 0;
    while (left < reach && opaque(p + (left + 1) * normal)) ++left;
    while (right < reach && opaque(p - (right + 1) * normal)) ++right;
    radii.push_back(0.5 * (left + right + 1));
  }
  if (2 * radii.size() < static_cast<std::size_t>(samples)) return std::nullopt;
  std::nth_element(radii.begin(), radii.begin() + radii.size() / 2, radii.end());
  return radii[radii.size() / 2];
}

}  // namespace depict::annotate
