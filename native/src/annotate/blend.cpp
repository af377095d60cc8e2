#include "depict/annotate/blend.h"

#include <algorithm>
#include <limits>
#include <utility>

#include <Eigen/Geometry>

#include "common.h"
#include "depict/geometry/bvh.h"

namespace depict::annotate {

using detail::invalid;

namespace {

void validate(const Vertices& V, const std::vector<PartSurface>& parts, double radius) {
  if (!V.allFinite()) invalid("blend: non-finite vertex");
  detail::require_moderate(V, "blend: the vertices");
  if (!std::isfinite(radius) || radius <= 0.0 || radius > kMaxMagnitude) {
    invalid("blend: the radius must be finite, > 0 and at most 1e12, got " + detail::number(radius));
  }
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const PartSurface& p = parts[i];
    if (p.V.rows() == 0 || p.F.rows() == 0) invalid("blend: part " + std::to_string(i) + " has no triangles");
    if (!p.V.allFinite()) invalid("blend: part " + std::to_string(i) + " has a non-finite vertex");
    detail::require_moderate(p.V, "blend: a part's vertices");
    if (p.F.minCoeff() < 0 || p.F.maxCoeff() >= p.V.rows()) {
      invalid("blend: part " + std::to_string(i) + " has a face index outside its " +
              std::to_string(p.V.rows()) + " vertices");
    }
  }
}

}  // namespace

Eigen::VectorXd junction_weights(const Vertices& V, const std::vector<PartSurface>& parts, double radius,
                                 CancelToken* cancel) {
  validate(V, parts, radius);
  Eigen::VectorXd w = Eigen::VectorXd::Zero(V.rows());
  if (parts.size() < 2) return w;
  std::vector<geometry::TriangleBvh> trees;
  std::vector<Eigen::AlignedBox3d> boxes;
  trees.reserve(parts.size());
  for (const PartSurface& p : parts) {
    trees.emplace_back(p.V, p.F);
    Eigen::AlignedBox3d box;
    for (Eigen::Index i = 0; i < p.V.rows(); ++i) box.extend(Eigen::Vector3d(p.V.row(i).transpose()));
    boxes.push_back(box);
  }
  constexpr double kInf = std::numeric_limits<double>::infinity();
  for (Eigen::Index v = 0; v < V.rows(); ++v) {
    if (v % 1024 == 0) {
      check_cancelled(cancel);
      report_progress(cancel, static_cast<double>(v), 2.0 * static_cast<double>(V.rows()));
    }
    const Eigen::Vector3d x = V.row(v).transpose();
    double d1 = kInf, d2 = kInf;  // nearest and second-nearest part surface
    for (std::size_t i = 0; i < trees.size(); ++i) {
      if (boxes[i].exteriorDistance(x) >= std::min(d2, radius)) continue;  // cannot be one of the two nearest
      const auto c = trees[i].closest_point(x, std::min(d2, radius));
      if (!c) continue;
      if (c->distance < d1) {
        d2 = d1;
        d1 = c->distance;
      } else if (c->distance < d2) {
        d2 = c->distance;
      }
    }
    if (d2 < radius) w[v] = detail::smoothstep(1.0 - d2 / radius);
  }
  return w;
}

Vertices blend_junctions(const Vertices& V, const Faces& F, const std::vector<PartSurface>& parts, double radius,
                         int iterations, CancelToken* cancel) {
  if (iterations < 0 || iterations > 10000) {
    invalid("blend_junctions: iterations must be in [0, 10000], got " + std::to_string(iterations));
  }
  if (F.rows() > 0 && (F.minCoeff() < 0 || F.maxCoeff() >= V.rows())) {
    invalid("blend_junctions: a face index is outside the " + std::to_string(V.rows()) + " vertices");
  }
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    if (F(f, 0) == F(f, 1) || F(f, 1) == F(f, 2) || F(f, 0) == F(f, 2)) {
      invalid("blend_junctions: face " + std::to_string(f) + " repeats a vertex");
    }
  }
  const Eigen::VectorXd w = junction_weights(V, parts, radius, cancel);
  // Unique edges in compressed rows: each vertex's neighbours once.
  std::vector<std::pair<int, int>> edges;
  edges.reserve(static_cast<std::size_t>(F.rows()) * 6);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      edges.emplace_back(a, b);
      edges.emplace_back(b, a);
    }
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  std::vector<int> start(static_cast<std::size_t>(V.rows()) + 1, 0);
  for (const auto& e : edges) ++start[static_cast<std::size_t>(e.first) + 1];
  for (std::size_t i = 1; i < start.size(); ++i) start[i] += start[i - 1];

  std::vector<int> moving;  // only vertices with weight move
  for (Eigen::Index v = 0; v < V.rows(); ++v) {
    if (w[v] > 0.0 && start[v + 1] > start[v]) moving.push_back(static_cast<int>(v));
  }
  Vertices X = V, next = V;
  for (int it = 0; it < iterations; ++it) {
    check_cancelled(cancel);
    report_progress(cancel, iterations + it, 2.0 * iterations);
    for (std::size_t k = 0; k < moving.size(); ++k) {
      const int v = moving[k];
      Eigen::RowVector3d mean = Eigen::RowVector3d::Zero();
      for (int e = start[v]; e < start[v + 1]; ++e) mean += X.row(edges[e].second);
      mean /= static_cast<double>(start[v + 1] - start[v]);
      next.row(v) = X.row(v) + 0.5 * w[v] * (mean - X.row(v));
    }
    for (const int v : moving) X.row(v) = next.row(v);
  }
  return X;
}

}  // namespace depict::annotate
