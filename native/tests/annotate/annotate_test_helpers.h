// Test-only helpers for the annotate tests: rasterised silhouettes and IoU,
// mesh closedness, orientation and a brute-force self-intersection check.
#pragma once

#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "depict/annotate/types.h"
#include "depict/geometry/triangle_mesh.h"

namespace depict::annotate::testing {

// The kind of the AnnotateError that f() throws, nullopt if it throws none.
template <typename F>
std::optional<AnnotateError::Kind> thrown_kind(F&& f) {
  try {
    f();
  } catch (const AnnotateError& e) {
    return e.kind();
  }
  return std::nullopt;
}

// A square grid of pixel centres over a 2D box.
struct Grid {
  Eigen::Vector2d lo, hi;
  int n = 200;
  Eigen::Vector2d centre(int i, int j) const {
    return {lo.x() + (i + 0.5) * (hi.x() - lo.x()) / n, lo.y() + (j + 0.5) * (hi.y() - lo.y()) / n};
  }
};

inline Grid grid_around(const Points2& a, const Vertices& b, int n, double margin = 0.05) {
  Eigen::Vector2d lo = a.colwise().minCoeff().transpose(), hi = a.colwise().maxCoeff().transpose();
  lo = lo.cwiseMin(b.leftCols<2>().colwise().minCoeff().transpose());
  hi = hi.cwiseMax(b.leftCols<2>().colwise().maxCoeff().transpose());
  const Eigen::Vector2d pad = margin * (hi - lo);
  // Square pixels: same extent on both axes.
  const double side = std::max(hi.x() - lo.x(), hi.y() - lo.y()) + 2 * pad.maxCoeff();
  const Eigen::Vector2d mid = 0.5 * (lo + hi);
  return Grid{mid.array() - side / 2, mid.array() + side / 2, n};
}

// Pixels covered by the projection of the mesh onto the xy plane.
inline std::vector<char> rasterize_mesh(const Vertices& V, const Faces& F, const Grid& g) {
  std::vector<char> mask(static_cast<std::size_t>(g.n * g.n), 0);
  const double px = (g.hi.x() - g.lo.x()) / g.n, py = (g.hi.y() - g.lo.y()) / g.n;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector2d a = V.row(F(f, 0)).head<2>().transpose(), b = V.row(F(f, 1)).head<2>().transpose(),
                          c = V.row(F(f, 2)).head<2>().transpose();
    const double area = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
    if (std::abs(area) < 1e-300) continue;
    const Eigen::Vector2d lo = a.cwiseMin(b).cwiseMin(c), hi = a.cwiseMax(b).cwiseMax(c);
    const int i0 = std::max(0, static_cast<int>(std::floor((lo.x() - g.lo.x()) / px)));
    const int i1 = std::min(g.n - 1, static_cast<int>(std::ceil((hi.x() - g.lo.x()) / px)));
    const int j0 = std::max(0, static_cast<int>(std::floor((lo.y() - g.lo.y()) / py)));
    const int j1 = std::min(g.n - 1, static_cast<int>(std::ceil((hi.y() - g.lo.y()) / py)));
    for (int j = j0; j <= j1; ++j) {
      for (int i = i0; i <= i1; ++i) {
        const Eigen::Vector2d p = g.centre(i, j);
        auto edge = [&](const Eigen::Vector2d& u, const Eigen::Vector2d& v) {
          return ((v - u).x() * (p - u).y() - (v - u).y() * (p - u).x()) / area;
        };
        if (edge(a, b) >= 0 && edge(b, c) >= 0 && edge(c, a) >= 0) mask[static_cast<std::size_t>(j * g.n + i)] = 1;
      }
    }
  }
  return mask;
}

// Pixels inside a closed polygon (even-odd rule).
inline std::vector<char> rasterize_polygon(const Points2& P, const Grid& g) {
  std::vector<char> mask(static_cast<std::size_t>(g.n * g.n), 0);
  for (int j = 0; j < g.n; ++j) {
    for (int i = 0; i < g.n; ++i) {
      const Eigen::Vector2d p = g.centre(i, j);
      bool inside = false;
      for (Eigen::Index k = 0, l = P.rows() - 1; k < P.rows(); l = k++) {
        const double yk = P(k, 1), yl = P(l, 1);
        if ((yk > p.y()) != (yl > p.y())) {
          const double x = P(k, 0) + (p.y() - yk) * (P(l, 0) - P(k, 0)) / (yl - yk);
          if (p.x() < x) inside = !inside;
        }
      }
      mask[static_cast<std::size_t>(j * g.n + i)] = inside ? 1 : 0;
    }
  }
  return mask;
}

inline double iou(const std::vector<char>& a, const std::vector<char>& b) {
  std::size_t inter = 0, uni = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    inter += (a[k] && b[k]) ? 1 : 0;
    uni += (a[k] || b[k]) ? 1 : 0;
  }
  return uni == 0 ? 1.0 : static_cast<double>(inter) / static_cast<double>(uni);
}

inline double silhouette_iou(const Vertices& V, const Faces& F, const Points2& outline, int n = 256) {
  const Grid g = grid_around(outline, V, n);
  return iou(rasterize_mesh(V, F, g), rasterize_polygon(outline, g));
}

// Enclosed volume (positive for outward orientation of a closed mesh).
inline double signed_volume(const Vertices& V, const Faces& F) {
  double vol = 0.0;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0)).transpose(), b = V.row(F(f, 1)).transpose(),
                          c = V.row(F(f, 2)).transpose();
    vol += a.dot(b.cross(c)) / 6.0;
  }
  return vol;
}

// True if validate_mesh accepts it and it has no boundary.
inline bool closed_manifold(const Vertices& V, const Faces& F) {
  try {
    const geometry::TriangleMesh mesh(V, F);
    return mesh.boundary_loops().empty();
  } catch (const geometry::MeshError&) {
    return false;
  }
}

// Segment [p, q] crosses triangle (a, b, c) in its interior (strictly).
inline bool segment_hits_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& q, const Eigen::Vector3d& a,
                                  const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d d = q - p, e1 = b - a, e2 = c - a;
  const Eigen::Vector3d h = d.cross(e2);
  const double det = e1.dot(h);
  if (std::abs(det) < 1e-300) return false;
  const Eigen::Vector3d s = p - a;
  const double u = s.dot(h) / det;
  const Eigen::Vector3d qv = s.cross(e1);
  const double v = d.dot(qv) / det;
  const double t = e2.dot(qv) / det;
  const double eps = 1e-9;
  return u > eps && v > eps && u + v < 1 - eps && t > eps && t < 1 - eps;
}

// Number of pairs of faces that share no vertex and intersect (an edge of
// one crosses the other). Sweep over x to keep it near-linear.
inline int self_intersections(const Vertices& V, const Faces& F) {
  struct Box {
    Eigen::Vector3d lo, hi;
    Eigen::Index f;
  };
  std::vector<Box> boxes;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    Eigen::Vector3d lo = V.row(F(f, 0)).transpose(), hi = lo;
    for (int k = 1; k < 3; ++k) {
      lo = lo.cwiseMin(V.row(F(f, k)).transpose());
      hi = hi.cwiseMax(V.row(F(f, k)).transpose());
    }
    boxes.push_back({lo, hi, f});
  }
  std::sort(boxes.begin(), boxes.end(), [](const Box& a, const Box& b) { return a.lo.x() < b.lo.x(); });
  int count = 0;
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    for (std::size_t j = i + 1; j < boxes.size() && boxes[j].lo.x() <= boxes[i].hi.x(); ++j) {
      const Box &A = boxes[i], &B = boxes[j];
      if ((A.hi.array() < B.lo.array()).any() || (B.hi.array() < A.lo.array()).any()) continue;
      const Eigen::Index f = A.f, g = B.f;
      bool shared = false;
      for (int a = 0; a < 3; ++a) {
        for (int b = 0; b < 3; ++b) shared = shared || F(f, a) == F(g, b);
      }
      if (shared) continue;
      auto P = [&](Eigen::Index face, int k) { return Eigen::Vector3d(V.row(F(face, k)).transpose()); };
      bool hit = false;
      for (int k = 0; k < 3 && !hit; ++k) {
        hit = segment_hits_triangle(P(f, k), P(f, (k + 1) % 3), P(g, 0), P(g, 1), P(g, 2)) ||
              segment_hits_triangle(P(g, k), P(g, (k + 1) % 3), P(f, 0), P(f, 1), P(f, 2));
      }
      count += hit ? 1 : 0;
    }
  }
  return count;
}

// Points of a circular arc of the given radius and angle span, in the plane.
inline Points2 arc(const Eigen::Vector2d& centre, double radius, double from, double to, int n) {
  Points2 P(n, 2);
  for (int k = 0; k < n; ++k) {
    const double a = from + (to - from) * k / (n - 1);
    P.row(k) << centre.x() + radius * std::cos(a), centre.y() + radius * std::sin(a);
  }
  return P;
}

inline Points2 segment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, int n) {
  Points2 P(n, 2);
  for (int k = 0; k < n; ++k) P.row(k) = (a + (b - a) * (static_cast<double>(k) / (n - 1))).transpose();
  return P;
}

}  // namespace depict::annotate::testing
