// Private to src/shading: distance queries from image points to a polyline,
// with the segments bucketed in a uniform grid.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "depict/shading/stroke.h"

namespace depict::shading::detail {

class CurveDistance {
 public:
  explicit CurveDistance(const Eigen::Ref<const Curve2>& curve);
  // Unsigned distance from q to the polyline (to its single point if it
  // has one row); +infinity for an empty curve.
  double operator()(const Eigen::Vector2d& q) const;

 private:
  std::pair<int, int> cell_of(double x, double y) const;
  double segment(const Eigen::Vector2d& q, int s) const;

  Curve2 curve_;
  Eigen::Vector2d lo_, hi_;
  int cells_ = 1;
  double cell_ = 1.0;
  std::vector<std::vector<int>> bucket_;
};

}  // namespace depict::shading::detail
