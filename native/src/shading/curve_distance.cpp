#include "curve_distance.h"

#include <algorithm>
#include <cmath>

namespace depict::shading::detail {

CurveDistance::CurveDistance(const Eigen::Ref<const Curve2>& curve, double cell) {
  const Eigen::Index n = curve.rows();
  if (n == 0) return;
  const Eigen::Index segments = std::max<Eigen::Index>(n - 1, 1);
  for (Eigen::Index s = 0; s < segments; ++s) {
    const Eigen::Vector2d a = curve.row(s).transpose();
    const Eigen::Vector2d b = curve.row(std::min(s + 1, n - 1)).transpose();
    a_.push_back(a);
    ab_.push_back(b - a);
    const double len2 = (b - a).squaredNorm();
    inv_len2_.push_back(len2 > 0.0 ? 1.0 / len2 : 0.0);
  }
  lo_ = curve.colwise().minCoeff().transpose();
  hi_ = curve.colwise().maxCoeff().transpose();
  const Eigen::Vector2d extent = (hi_ - lo_).cwiseMax(1e-9);
  cell_ = std::max({cell, 1.0, std::sqrt(extent.x() * extent.y() / 65536.0)});
  cell_ = std::max(cell_, std::max(extent.x(), extent.y()) / 4096.0);
  nx_ = std::max(1, static_cast<int>(std::ceil(extent.x() / cell_)));
  ny_ = std::max(1, static_cast<int>(std::ceil(extent.y() / cell_)));
  const auto clamp_cell = [&](double x, int count) { return std::clamp(static_cast<int>(x / cell_), 0, count - 1); };
  // Runs of kChunk consecutive segments and their boxes, widened by far
  // more than rounding so that a box is never farther than a segment in it.
  const double margin = 1e-9 * std::max({1.0, extent.x(), extent.y()});
  std::vector<std::pair<int, int>> entries;  // (cell, chunk)
  for (std::size_t first = 0; first < a_.size(); first += kChunk) {
    const std::size_t last = std::min(first + kChunk, a_.size());
    Eigen::Vector2d lo = a_[first], hi = a_[first];
    for (std::size_t s = first; s < last; ++s) {
      lo = lo.cwiseMin(a_[s]).cwiseMin(a_[s] + ab_[s]);
      hi = hi.cwiseMax(a_[s]).cwiseMax(a_[s] + ab_[s]);
    }
    chunk_lo_.push_back(lo.array() - margin);
    chunk_hi_.push_back(hi.array() + margin);
    const int k = static_cast<int>(first / kChunk);
    const int i0 = clamp_cell(lo.x() - lo_.x(), nx_), i1 = clamp_cell(hi.x() - lo_.x(), nx_);
    const int j0 = clamp_cell(lo.y() - lo_.y(), ny_), j1 = clamp_cell(hi.y() - lo_.y(), ny_);
    for (int i = i0; i <= i1; ++i) {
      for (int j = j0; j <= j1; ++j) entries.emplace_back(i * ny_ + j, k);
    }
  }
  offset_.assign(static_cast<std::size_t>(nx_) * ny_ + 1, 0);
  for (const auto& e : entries) ++offset_[e.first + 1];
  for (std::size_t c = 1; c < offset_.size(); ++c) offset_[c] += offset_[c - 1];
  bucket_.resize(entries.size());
  std::vector<int> fill(offset_.begin(), offset_.end() - 1);
  for (const auto& e : entries) bucket_[fill[e.first]++] = e.second;
  // Chessboard distance transform: two raster passes with the 3 x 3 mask
  // are exact for it.
  const int far = nx_ + ny_;
  empty_rings_.assign(static_cast<std::size_t>(nx_) * ny_, far);
  for (int c = 0; c < nx_ * ny_; ++c) {
    if (offset_[c + 1] > offset_[c]) empty_rings_[c] = 0;
  }
  const auto relax = [&](int i, int j, int di, int dj) {
    const int a = i + di, b = j + dj;
    if (a < 0 || a >= nx_ || b < 0 || b >= ny_) return;
    int& d = empty_rings_[i * ny_ + j];
    d = std::min(d, empty_rings_[a * ny_ + b] + 1);
  };
  for (int i = 0; i < nx_; ++i) {
    for (int j = 0; j < ny_; ++j) {
      relax(i, j, -1, -1);
      relax(i, j, -1, 0);
      relax(i, j, -1, 1);
      relax(i, j, 0, -1);
    }
  }
  for (int i = nx_ - 1; i >= 0; --i) {
    for (int j = ny_ - 1; j >= 0; --j) {
      relax(i, j, 1, 1);
      relax(i, j, 1, 0);
      relax(i, j, 1, -1);
      relax(i, j, 0, 1);
    }
  }
}

double CurveDistance::segment(const Eigen::Vector2d& q, int s) const {
  const Eigen::Vector2d d = q - a_[s];
  const double t = std::clamp(d.dot(ab_[s]) * inv_len2_[s], 0.0, 1.0);
  return (d - t * ab_[s]).squaredNorm();
}

double CurveDistance::operator()(const Eigen::Vector2d& q, double cutoff) const {
  constexpr double inf = std::numeric_limits<double>::infinity();
  if (a_.empty() || !q.allFinite()) return inf;
  // Distance from q to the curve's box: every segment is at least that far.
  const double gx = std::max({lo_.x() - q.x(), q.x() - hi_.x(), 0.0});
  const double gy = std::max({lo_.y() - q.y(), q.y() - hi_.y(), 0.0});
  const double outside = std::hypot(gx, gy);
  if (outside > cutoff) return inf;
  const int ci = std::clamp(static_cast<int>((q.x() - lo_.x()) / cell_), 0, nx_ - 1);
  const int cj = std::clamp(static_cast<int>((q.y() - lo_.y()) / cell_), 0, ny_ - 1);
  double best2 = inf;
  const double cutoff2 = cutoff * cutoff;
  const int max_ring = std::max(nx_, ny_);
  // Points of ring r are at least (r - 1) cells from q's projection onto
  // the box, which is the box point nearest to q: hence the hypot bound.
  for (int r = empty_rings_[ci * ny_ + cj]; r <= max_ring; ++r) {
    const double bound = std::hypot(outside, std::max(0, r - 1) * cell_);
    if (bound > cutoff || best2 <= bound * bound) break;
    for (int i = std::max(ci - r, 0); i <= std::min(ci + r, nx_ - 1); ++i) {
      const bool edge_column = i == ci - r || i == ci + r;
      const int step = (edge_column || r == 0) ? 1 : 2 * r;
      for (int j = cj - r; j <= cj + r; j += step) {
        if (j < 0 || j >= ny_) continue;
        const int c = i * ny_ + j;
        for (int k = offset_[c]; k < offset_[c + 1]; ++k) {
          const int chunk = bucket_[k];
          const double gap2 = (chunk_lo_[chunk] - q).cwiseMax(q - chunk_hi_[chunk]).cwiseMax(0.0).squaredNorm();
          if (gap2 >= best2 || gap2 > cutoff2) continue;  // nothing in it is nearer
          const int end = std::min((chunk + 1) * kChunk, static_cast<int>(a_.size()));
          for (int s = chunk * kChunk; s < end; ++s) best2 = std::min(best2, segment(q, s));
        }
      }
    }
  }
  const double best = std::sqrt(best2);
  return best <= cutoff ? best : inf;
}

}  // namespace depict::shading::detail
