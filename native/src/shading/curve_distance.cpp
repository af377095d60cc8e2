#include "curve_distance.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace depict::shading::detail {

CurveDistance::CurveDistance(const Eigen::Ref<const Curve2>& curve) : curve_(curve) {
  if (curve_.rows() == 0) return;
  lo_ = curve_.colwise().minCoeff().transpose();
  hi_ = curve_.colwise().maxCoeff().transpose();
  const double extent = std::max((hi_ - lo_).maxCoeff(), 1.0);
  cells_ = std::clamp(static_cast<int>(std::sqrt(static_cast<double>(curve_.rows()))), 1, 256);
  cell_ = extent / cells_ * (1.0 + 1e-9);
  bucket_.resize(static_cast<std::size_t>(cells_) * cells_);
  const Eigen::Index segments = std::max<Eigen::Index>(curve_.rows() - 1, 1);
  for (Eigen::Index s = 0; s < segments; ++s) {
    const Eigen::Vector2d a = curve_.row(s).transpose();
    const Eigen::Vector2d b = curve_.row(std::min(s + 1, curve_.rows() - 1)).transpose();
    const auto [i0, j0] = cell_of(std::min(a.x(), b.x()), std::min(a.y(), b.y()));
    const auto [i1, j1] = cell_of(std::max(a.x(), b.x()), std::max(a.y(), b.y()));
    for (int i = i0; i <= i1; ++i) {
      for (int j = j0; j <= j1; ++j) bucket_[static_cast<std::size_t>(i) * cells_ + j].push_back(static_cast<int>(s));
    }
  }
}

std::pair<int, int> CurveDistance::cell_of(double x, double y) const {
  const int i = std::clamp(static_cast<int>((x - lo_.x()) / cell_), 0, cells_ - 1);
  const int j = std::clamp(static_cast<int>((y - lo_.y()) / cell_), 0, cells_ - 1);
  return {i, j};
}

double CurveDistance::segment(const Eigen::Vector2d& q, int s) const {
  const Eigen::Vector2d a = curve_.row(s).transpose();
  const Eigen::Vector2d b = curve_.row(std::min<Eigen::Index>(s + 1, curve_.rows() - 1)).transpose();
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((q - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (q - (a + t * ab)).norm();
}

double CurveDistance::operator()(const Eigen::Vector2d& q) const {
  if (curve_.rows() == 0 || !q.allFinite()) return std::numeric_limits<double>::infinity();
  const double gx = std::max({lo_.x() - q.x(), q.x() - hi_.x(), 0.0});
  const double gy = std::max({lo_.y() - q.y(), q.y() - hi_.y(), 0.0});
  const double outside = std::hypot(gx, gy);
  const auto [ci, cj] = cell_of(q.x(), q.y());
  double best = std::numeric_limits<double>::infinity();
  // Rings of cells around q's (clamped) cell. Points of ring r are at least
  // (r - 1) cells from q's projection onto the curve's box, and that
  // projection is the nearest box point to q, hence the hypot bound.
  for (int r = 0; r <= cells_; ++r) {
    if (best <= std::hypot(outside, std::max(0, r - 1) * cell_)) break;
    for (int i = ci - r; i <= ci + r; ++i) {
      if (i < 0 || i >= cells_) continue;
      const bool edge_row = i == ci - r || i == ci + r;
      for (int j = cj - r; j <= cj + r; j += (edge_row || r == 0) ? 1 : 2 * r) {
        if (j < 0 || j >= cells_) continue;
        for (int s : bucket_[static_cast<std::size_t>(i) * cells_ + j]) best = std::min(best, segment(q, s));
      }
    }
  }
  return best;
}

}  // namespace depict::shading::detail
