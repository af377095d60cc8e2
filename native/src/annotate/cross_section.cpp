#include "depict/annotate/cross_section.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "common.h"

namespace depict::annotate {

using detail::invalid;
using Eigen::Vector2d;

namespace {

double cross2(const Vector2d& a, const Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

double signed_area(const Points2& P) {
  double a = 0.0;
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    const Eigen::Index j = (i + 1) % P.rows();
    a += P(i, 0) * P(j, 1) - P(j, 0) * P(i, 1);
  }
  return 0.5 * a;
}

// Angular increments around the origin all in (0, pi) and summing to 2 pi.
bool star_shaped_about_origin(const Points2& P) {
  double total = 0.0;
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    const Vector2d a = P.row(i).transpose(), b = P.row((i + 1) % P.rows()).transpose();
    if (a.norm() == 0.0 || b.norm() == 0.0) return false;
    const double step = std::atan2(cross2(a, b), a.dot(b));
    if (!(step > 0.0)) return false;
    total += step;
  }
  return std::abs(total - 2.0 * M_PI) < 1e-6;
}

// Points along the closed polygon through `corners`, the corners included,
// the rest spread proportionally to side length.
Points2 along_corners(const std::vector<Vector2d>& corners, int points) {
  const std::size_t m = corners.size();
  std::vector<double> len(m);
  double total = 0.0;
  for (std::size_t i = 0; i < m; ++i) {
    len[i] = (corners[(i + 1) % m] - corners[i]).norm();
    total += len[i];
  }
  const int extra = points - static_cast<int>(m);
  std::vector<int> per(m, 0);
  int given = 0;
  for (std::size_t i = 0; i < m; ++i) {
    per[i] = static_cast<int>(std::floor(extra * len[i] / total));
    given += per[i];
  }
  for (std::size_t i = 0; given < extra; i = (i + 1) % m, ++given) ++per[i];
  Points2 out(points, 2);
  Eigen::Index row = 0;
  for (std::size_t i = 0; i < m; ++i) {
    const Vector2d a = corners[i], b = corners[(i + 1) % m];
    for (int k = 0; k <= per[i]; ++k) {
      out.row(row++) = (a + (b - a) * (static_cast<double>(k) / (per[i] + 1))).transpose();
    }
  }
  return out;
}

}  // namespace

CrossSection normalize_cross_section(const Points2& drawn) {
  if (!drawn.allFinite()) invalid("cross-section: non-finite point");
  // Drop repeated consecutive points and a repeated closing point.
  const double extent = drawn.rows() > 0
                            ? (drawn.colwise().maxCoeff() - drawn.colwise().minCoeff()).norm()
                            : 0.0;
  const double tol = 1e-9 * std::max(extent, 1e-300);
  std::vector<Vector2d> pts;
  for (Eigen::Index i = 0; i < drawn.rows(); ++i) {
    const Vector2d p = drawn.row(i).transpose();
    if (pts.empty() || (p - pts.back()).norm() > tol) pts.push_back(p);
  }
  while (pts.size() > 1 && (pts.back() - pts.front()).norm() <= tol) pts.pop_back();
  if (pts.size() < 3) {
    invalid("cross-section: needs >= 3 distinct points, got " + std::to_string(pts.size()));
  }
  Points2 P(static_cast<Eigen::Index>(pts.size()), 2);
  for (std::size_t i = 0; i < pts.size(); ++i) P.row(static_cast<Eigen::Index>(i)) = pts[i].transpose();
  double area = signed_area(P);
  if (std::abs(area) <= 1e-12 * extent * extent) invalid("cross-section: the curve encloses no area");
  if (area < 0.0) {
    P = P.colwise().reverse().eval();
    area = -area;
  }
  // Area centroid.
  Vector2d c = Vector2d::Zero();
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    const Eigen::Index j = (i + 1) % P.rows();
    const double w = P(i, 0) * P(j, 1) - P(j, 0) * P(i, 1);
    c += w * (P.row(i) + P.row(j)).transpose();
  }
  c /= 6.0 * area;
  P.rowwise() -= c.transpose();
  const double rmax = P.rowwise().norm().maxCoeff();
  P /= rmax;
  if (!star_shaped_about_origin(P)) {
    detail::fail(AnnotateError::Kind::kNotStarShaped,
                 "cross-section: the curve is not star-shaped about its centroid (a ray from the "
                 "spine would cross it more than once); draw a convex or star-shaped curve");
  }
  return CrossSection{P};
}

CrossSection palette_cross_section(CrossSectionShape shape, int points) {
  if (points < 3) invalid("palette_cross_section: points must be >= 3, got " + std::to_string(points));
  Points2 P(points, 2);
  switch (shape) {
    case CrossSectionShape::kCircle:
    case CrossSectionShape::kEllipse: {
      const double ry = shape == CrossSectionShape::kEllipse ? 0.5 : 1.0;
      for (int k = 0; k < points; ++k) {
        const double a = 2.0 * M_PI * k / points;
        P.row(k) << std::cos(a), ry * std::sin(a);
      }
      break;
    }
    case CrossSectionShape::kSquare: {
      if (points < 4) invalid("palette_cross_section: a square needs >= 4 points");
      const double h = std::sqrt(0.5);
      P = along_corners({{h, -h}, {h, h}, {-h, h}, {-h, -h}}, points);
      break;
    }
    case CrossSectionShape::kTriangle: {
      std::vector<Vector2d> c;
      for (int k = 0; k < 3; ++k) {
        const double a = M_PI / 2 + 2.0 * M_PI * k / 3;
        c.emplace_back(std::cos(a), std::sin(a));
      }
      P = along_corners(c, points);
      break;
    }
    case CrossSectionShape::kHalfDisk: {
      if (points < 4) invalid("palette_cross_section: a half disk needs >= 4 points");
      const int flat = std::max(1, points / 4);  // interior points of the flat side
      const int arc = points - flat;              // arc points, both corners included
      Eigen::Index row = 0;
      for (int k = 0; k < arc; ++k) {
        const double a = M_PI * k / (arc - 1);
        P.row(row++) << std::cos(a), std::sin(a);
      }
      for (int k = 1; k <= flat; ++k) P.row(row++) << -1.0 + 2.0 * k / (flat + 1), 0.0;
      break;
    }
  }
  return normalize_cross_section(P);
}

void validate_cross_section(const CrossSection& section) {
  const Points2& P = section.points;
  if (P.rows() < 3) invalid("cross-section: needs >= 3 points, got " + std::to_string(P.rows()));
  if (!P.allFinite()) invalid("cross-section: non-finite point");
  const double area = signed_area(P);
  if (!(area > 0.0)) invalid("cross-section: must be counter-clockwise with positive area");
  Vector2d c = Vector2d::Zero();
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    const Eigen::Index j = (i + 1) % P.rows();
    c += (P(i, 0) * P(j, 1) - P(j, 0) * P(i, 1)) * (P.row(i) + P.row(j)).transpose();
  }
  c /= 6.0 * area;
  if (c.norm() > 1e-6) invalid("cross-section: its centroid must be the origin (use normalize_cross_section)");
  if (std::abs(P.rowwise().norm().maxCoeff() - 1.0) > 1e-6) {
    invalid("cross-section: its farthest point must be at radius 1 (use normalize_cross_section)");
  }
  if (!star_shaped_about_origin(P)) {
    detail::fail(AnnotateError::Kind::kNotStarShaped, "cross-section: not star-shaped about its centroid");
  }
}

Eigen::VectorXd cross_section_radii(const CrossSection& section, int segments) {
  if (segments < 3) invalid("cross_section_radii: segments must be >= 3, got " + std::to_string(segments));
  const Points2& P = section.points;
  Eigen::VectorXd r(segments);
  for (int j = 0; j < segments; ++j) {
    const double a = 2.0 * M_PI * j / segments;
    const Vector2d u(std::cos(a), std::sin(a));
    double best = 0.0;
    for (Eigen::Index i = 0; i < P.rows(); ++i) {
      const Vector2d p = P.row(i).transpose(), q = P.row((i + 1) % P.rows()).transpose();
      const Vector2d e = q - p;
      const double den = cross2(u, e);
      if (std::abs(den) < 1e-300) continue;
      // origin + s u = p + lambda e
      const double s = cross2(p, e) / den;
      const double lambda = cross2(p, u) / den;
      if (lambda >= -1e-12 && lambda <= 1.0 + 1e-12 && s > best) best = s;
    }
    r(j) = best;
  }
  return r;
}

}  // namespace depict::annotate
