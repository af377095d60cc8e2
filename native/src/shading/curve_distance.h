// Private to src/shading: distance queries from image points to a polyline,
// with runs of its segments bucketed in a uniform grid.
#pragma once

#include <limits>
#include <vector>

#include <Eigen/Core>

#include "depict/shading/stroke.h"

namespace depict::shading::detail {

class CurveDistance {
 public:
  // cell: grid cell size in pixels; pick it near the distances that will
  // be asked for (it is raised as needed to keep the grid under ~64k cells).
  explicit CurveDistance(const Eigen::Ref<const Curve2>& curve, double cell = 4.0);
  // Unsigned distance from q to the polyline (to its single point if it
  // has one row), or +infinity if that is more than `cutoff` (or the curve
  // is empty). Work grows with min(distance, cutoff) / cell size.
  double operator()(const Eigen::Vector2d& q, double cutoff = std::numeric_limits<double>::infinity()) const;

 private:
  double segment(const Eigen::Vector2d& q, int s) const;

  std::vector<Eigen::Vector2d> a_, ab_;  // segment start and direction
  std::vector<double> inv_len2_;
  Eigen::Vector2d lo_ = Eigen::Vector2d::Zero(), hi_ = Eigen::Vector2d::Zero();
  int nx_ = 0, ny_ = 0;
  double cell_ = 1.0;
  // Segments in runs of kChunk along the curve, each run with its box: a
  // query skips a run whose box is farther than the best distance so far.
  static constexpr int kChunk = 8;
  std::vector<Eigen::Vector2d> chunk_lo_, chunk_hi_;
  std::vector<int> offset_, bucket_;  // CSR: cell -> runs
  // Per cell, the chessboard distance in cells to the nearest cell holding
  // a segment: rings closer than that are empty and skipped, and a query
  // whose bound already exceeds its cutoff returns at once.
  std::vector<int> empty_rings_;
};

}  // namespace depict::shading::detail
