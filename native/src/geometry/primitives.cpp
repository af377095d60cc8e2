#include "depict/geometry/primitives.h"

#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

#include <Eigen/Geometry>

namespace depict::geometry {
namespace {

// Largest primitive made: 2^25 vertices (0.8 GB of positions), far past
// any test or tool, so that no count asks for gigabytes.
constexpr std::int64_t kMaxVertices = std::int64_t{1} << 25;

constexpr double kPi = 3.14159265358979323846;

void require(bool ok, const std::string& message) {
  if (!ok) throw std::invalid_argument(message);
}

// Both spheres are convex and centred at the origin: a face is outward when
// its normal points away from the centre, i.e. along its centroid.
void orient_outward(const Vertices& V, Faces& F) {
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::RowVector3d p0 = V.row(F(f, 0)), p1 = V.row(F(f, 1)), p2 = V.row(F(f, 2));
    if ((p1 - p0).cross(p2 - p0).dot(p0 + p1 + p2) < 0.0) std::swap(F(f, 1), F(f, 2));
  }
}

MeshData to_mesh(const std::vector<Eigen::RowVector3d>& points,
                 const std::vector<Eigen::RowVector3i>& triangles) {
  MeshData m;
  m.V.resize(static_cast<Eigen::Index>(points.size()), 3);
  m.F.resize(static_cast<Eigen::Index>(triangles.size()), 3);
  for (std::size_t i = 0; i < points.size(); ++i) m.V.row(static_cast<Eigen::Index>(i)) = points[i];
  for (std::size_t i = 0; i < triangles.size(); ++i)
    m.F.row(static_cast<Eigen::Index>(i)) = triangles[i];
  return m;
}

// Icosahedron inscribed in the unit sphere: its 12 vertices are the cyclic
// permutations of (0, ±1, ±φ), and its 20 faces are the vertex triples at
// pairwise distance 2 (the edge length before scaling).
MeshData icosahedron() {
  const double phi = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Eigen::RowVector3d> points;
  for (int axis = 0; axis < 3; ++axis) {
    for (const double a : {-1.0, 1.0}) {
      for (const double b : {-phi, phi}) {
        Eigen::RowVector3d p = Eigen::RowVector3d::Zero();
        p((axis + 1) % 3) = a;
        p((axis + 2) % 3) = b;
        points.push_back(p);
      }
    }
  }
  auto is_edge = [&points](int i, int j) {
    return std::abs((points[static_cast<std::size_t>(i)] - points[static_cast<std::size_t>(j)]).norm() - 2.0) < 1e-9;
  };
  std::vector<Eigen::RowVector3i> triangles;
  for (int i = 0; i < 12; ++i)
    for (int j = i + 1; j < 12; ++j)
      for (int k = j + 1; k < 12; ++k)
        if (is_edge(i, j) && is_edge(j, k) && is_edge(i, k)) triangles.emplace_back(i, j, k);
  for (auto& p : points) p.normalize();
  MeshData m = to_mesh(points, triangles);
  orient_outward(m.V, m.F);
  return m;
}

}  // namespace

MeshData grid_mesh(int nx, int ny, double width, double height) {
  require(nx >= 1 && ny >= 1, "grid_mesh: nx and ny must be >= 1, got " + std::to_string(nx) +
                                  " and " + std::to_string(ny));
  require(std::isfinite(width) && std::isfinite(height) && width > 0.0 && height > 0.0,
          "grid_mesh: width and height must be finite and > 0");
  const std::int64_t num_vertices = (std::int64_t{nx} + 1) * (std::int64_t{ny} + 1);
  require(num_vertices <= kMaxVertices, "grid_mesh: " + std::to_string(nx) + " x " + std::to_string(ny) +
                                           " cells make more than " + std::to_string(kMaxVertices) + " vertices");
  const int stride = nx + 1;
  MeshData m;
  m.V.resize(num_vertices, 3);
  for (int j = 0; j <= ny; ++j) {
    for (int i = 0; i <= nx; ++i) {
      m.V.row(i + j * stride) << width * i / nx, height * j / ny, 0.0;
    }
  }
  m.F.resize(2 * Eigen::Index{nx} * ny, 3);
  Eigen::Index f = 0;
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const int v00 = i + j * stride, v10 = v00 + 1, v01 = v00 + stride, v11 = v01 + 1;
      // Counter-clockwise seen from +z, split along the (i, j)-(i+1, j+1) diagonal.
      m.F.row(f++) << v00, v10, v11;
      m.F.row(f++) << v00, v11, v01;
    }
  }
  return m;
}

MeshData icosphere(int subdivisions) {
  require(subdivisions >= 0 && subdivisions <= 10,
          "icosphere: subdivisions must be in [0, 10], got " + std::to_string(subdivisions));
  MeshData m = icosahedron();
  for (int level = 0; level < subdivisions; ++level) {
    std::vector<Eigen::RowVector3d> points(static_cast<std::size_t>(m.V.rows()));
    for (Eigen::Index v = 0; v < m.V.rows(); ++v) points[static_cast<std::size_t>(v)] = m.V.row(v);
    // One new vertex per edge, shared by the edge's two faces.
    std::unordered_map<std::uint64_t, int> midpoint;
    midpoint.reserve(static_cast<std::size_t>(2 * m.F.rows()));
    auto split = [&](int a, int b) {
      const std::uint64_t key = (std::uint64_t(std::min(a, b)) << 32) | std::uint64_t(std::max(a, b));
      const auto [it, inserted] = midpoint.try_emplace(key, static_cast<int>(points.size()));
      if (inserted) {
        const Eigen::RowVector3d mid = 0.5 * (points[static_cast<std::size_t>(a)] + points[static_cast<std::size_t>(b)]);
        points.push_back(mid.normalized());
      }
      return it->second;
    };
    std::vector<Eigen::RowVector3i> triangles;
    triangles.reserve(static_cast<std::size_t>(4 * m.F.rows()));
    for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
      const int a = m.F(f, 0), b = m.F(f, 1), c = m.F(f, 2);
      const int ab = split(a, b), bc = split(b, c), ca = split(c, a);
      // Corner triangles and the middle one keep the parent's orientation.
      triangles.emplace_back(a, ab, ca);
      triangles.emplace_back(b, bc, ab);
      triangles.emplace_back(c, ca, bc);
      triangles.emplace_back(ab, bc, ca);
    }
    m = to_mesh(points, triangles);
  }
  return m;
}

MeshData uv_sphere(int segments, int rings) {
  require(segments >= 3 && rings >= 2, "uv_sphere: need segments >= 3 and rings >= 2, got " +
                                           std::to_string(segments) + " and " +
                                           std::to_string(rings));
  require(std::int64_t{segments} * rings <= kMaxVertices,
          "uv_sphere: " + std::to_string(segments) + " segments x " + std::to_string(rings) +
              " rings make more than " + std::to_string(kMaxVertices) + " vertices");
  std::vector<Eigen::RowVector3d> points;
  points.emplace_back(0.0, 0.0, 1.0);
  for (int r = 1; r < rings; ++r) {
    const double theta = kPi * r / rings;
    for (int s = 0; s < segments; ++s) {
      const double phi = 2.0 * kPi * s / segments;
      points.emplace_back(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                          std::cos(theta));
    }
  }
  points.emplace_back(0.0, 0.0, -1.0);
  const int south = static_cast<int>(points.size()) - 1;
  auto ring_vertex = [segments](int r, int s) { return 1 + (r - 1) * segments + s % segments; };
  std::vector<Eigen::RowVector3i> triangles;
  for (int s = 0; s < segments; ++s) {
    triangles.emplace_back(0, ring_vertex(1, s), ring_vertex(1, s + 1));
    for (int r = 1; r + 1 < rings; ++r) {
      const int a = ring_vertex(r, s), b = ring_vertex(r, s + 1);
      const int c = ring_vertex(r + 1, s + 1), d = ring_vertex(r + 1, s);
      triangles.emplace_back(a, d, c);
      triangles.emplace_back(a, c, b);
    }
    triangles.emplace_back(south, ring_vertex(rings - 1, s + 1), ring_vertex(rings - 1, s));
  }
  MeshData m = to_mesh(points, triangles);
  orient_outward(m.V, m.F);
  return m;
}

}  // namespace depict::geometry
