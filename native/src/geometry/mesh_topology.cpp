#include "depict/geometry/mesh_topology.h"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

#include "depict/geometry/triangle_mesh.h"

namespace depict::geometry {
namespace {

using Kind = MeshError::Kind;

void check_face(const Eigen::Ref<const Faces>& F, Eigen::Index f, int n) {
  for (int k = 0; k < 3; ++k) {
    const int i = F(f, k);
    if (i < 0 || i >= n) {
      throw MeshError(Kind::kIndexOutOfRange, "face " + std::to_string(f) + " references vertex " +
                                                  std::to_string(i) + ", out of range [0, " + std::to_string(n) +
                                                  ")");
    }
  }
  const int a = F(f, 0), b = F(f, 1), c = F(f, 2);
  if (a == b || b == c || a == c) {
    throw MeshError(Kind::kDegenerateFace, "face " + std::to_string(f) + " is degenerate: vertex " +
                                               std::to_string(a == b || a == c ? a : b) + " is repeated");
  }
}

// Compressed rows: `count` items over `rows` rows, each row's items in
// their order. row_of(i) is item i's row and place(i, slot) stores item i at
// its slot; returns the rows' starts (rows + 1 entries).
template <typename RowOf, typename Place>
std::vector<int> compressed_rows(std::size_t rows, std::size_t count, RowOf row_of, Place place) {
  std::vector<int> start(rows + 1, 0);
  for (std::size_t i = 0; i < count; ++i) ++start[static_cast<std::size_t>(row_of(i)) + 1];
  std::partial_sum(start.begin(), start.end(), start.begin());
  std::vector<int> fill(start.begin(), start.end() - 1);
  for (std::size_t i = 0; i < count; ++i) {
    place(i, static_cast<std::size_t>(fill[static_cast<std::size_t>(row_of(i))]++));
  }
  return start;
}

}  // namespace

MeshTopology::MeshTopology(Eigen::Index num_vertices, const Eigen::Ref<const Faces>& F) {
  constexpr Eigen::Index kMax = std::numeric_limits<int>::max();
  if (num_vertices < 0 || num_vertices > kMax || 3 * F.rows() > kMax) {
    throw std::invalid_argument("MeshTopology: " + std::to_string(num_vertices) + " vertices and " +
                                std::to_string(F.rows()) + " faces are not indexable by int32");
  }
  num_vertices_ = static_cast<int>(num_vertices);
  const std::size_t n = static_cast<std::size_t>(num_vertices);
  const Eigen::Index m = F.rows();
  for (Eigen::Index f = 0; f < m; ++f) check_face(F, f, num_vertices_);
  const auto from = [&F](int h) { return F(h / 3, h % 3); };
  const auto to = [&F](int h) { return F(h / 3, (h % 3 + 1) % 3); };

  // Halfedge h = 3 f + k, bucketed by its smaller vertex (a counting sort),
  // each bucket sorted by (larger vertex, h): the edges come out in
  // lexicographic order and equal edges side by side.
  std::vector<std::uint64_t> key(static_cast<std::size_t>(3 * m));  // larger vertex << 32 | h
  const std::vector<int> bucket = compressed_rows(
      n, key.size(), [&](std::size_t h) { return std::min(from(static_cast<int>(h)), to(static_cast<int>(h))); },
      [&](std::size_t h, std::size_t slot) {
        const int larger_end = std::max(from(static_cast<int>(h)), to(static_cast<int>(h)));
        key[slot] = (static_cast<std::uint64_t>(larger_end) << 32) | static_cast<std::uint32_t>(h);
      });
  for (std::size_t v = 0; v < n; ++v) std::sort(key.begin() + bucket[v], key.begin() + bucket[v + 1]);

  face_adjacency_ = Faces::Constant(m, 3, -1);
  face_edges_.resize(m, 3);
  std::vector<int> edge_ends;  // a, b per edge
  edge_ends.reserve(static_cast<std::size_t>(3 * m));
  edge_faces_.reserve(static_cast<std::size_t>(3 * m / 2 + 1));
  const auto halfedge = [&key](std::size_t i) { return static_cast<int>(key[i] & 0xffffffffu); };
  const auto larger = [&key](std::size_t i) { return static_cast<int>(key[i] >> 32); };
  for (std::size_t v = 0; v < n; ++v) {
    const std::size_t end = static_cast<std::size_t>(bucket[v + 1]);
    for (std::size_t i = static_cast<std::size_t>(bucket[v]); i < end;) {
      std::size_t j = i + 1;
      while (j < end && larger(j) == larger(i)) ++j;
      const auto edge = [&] { return "(" + std::to_string(v) + ", " + std::to_string(larger(i)) + ")"; };
      if (j - i > 2) {
        std::string faces;
        for (std::size_t s = i; s < j; ++s) faces += (s == i ? "" : ", ") + std::to_string(halfedge(s) / 3);
        throw MeshError(Kind::kNonManifoldEdge, "non-manifold edge " + edge() + " is shared by " +
                                                    std::to_string(j - i) + " faces (" + faces + ")");
      }
      const int e = static_cast<int>(edge_faces_.size());
      const int h0 = halfedge(i);
      face_edges_(h0 / 3, h0 % 3) = e;
      if (j - i == 2) {
        const int h1 = halfedge(i + 1);
        if (from(h0) == from(h1)) {
          throw MeshError(Kind::kNonManifoldEdge, "faces " + std::to_string(h0 / 3) + " and " +
                                                      std::to_string(h1 / 3) +
                                                      " have inconsistent orientation: both traverse edge " + edge() +
                                                      " as " + std::to_string(from(h0)) + " -> " +
                                                      std::to_string(to(h0)));
        }
        face_edges_(h1 / 3, h1 % 3) = e;
        face_adjacency_(h0 / 3, h0 % 3) = h1 / 3;
        face_adjacency_(h1 / 3, h1 % 3) = h0 / 3;
      } else {
        boundary_.emplace_back(from(h0), to(h0));
      }
      edge_ends.push_back(static_cast<int>(v));
      edge_ends.push_back(larger(i));
      edge_faces_.push_back(static_cast<char>(j - i));
      i = j;
    }
  }
  const std::size_t num_edges = edge_faces_.size();
  edges_ = Eigen::Map<const Edges>(edge_ends.data(), static_cast<Eigen::Index>(num_edges), 2);

  // Neighbours, filled in edge order: each vertex first gets its smaller
  // neighbours (edges (u, v), u ascending), then its larger ones (edges
  // (v, w), w ascending), so every list is ascending.
  neighbour_.resize(2 * num_edges);
  neighbour_edge_.resize(2 * num_edges);
  neighbour_start_ = compressed_rows(
      n, edge_ends.size(), [&](std::size_t end) { return edge_ends[end]; },
      [&](std::size_t end, std::size_t slot) {
        neighbour_[slot] = edge_ends[end ^ 1];  // the edge's other end
        neighbour_edge_[slot] = static_cast<int>(end / 2);
      });

  vertex_face_.resize(static_cast<std::size_t>(3 * m));
  const auto corner_vertex = [&F](std::size_t corner) {
    return F(static_cast<Eigen::Index>(corner / 3), static_cast<Eigen::Index>(corner % 3));
  };
  vertex_face_start_ =
      compressed_rows(n, vertex_face_.size(), corner_vertex,
                      [&](std::size_t corner, std::size_t slot) { vertex_face_[slot] = static_cast<int>(corner / 3); });
}

void MeshTopology::require_size(Eigen::Index num_vertices, Eigen::Index num_faces, const char* caller) const {
  if (num_vertices != num_vertices_ || num_faces != this->num_faces()) {
    throw std::invalid_argument(std::string(caller) + ": the topology is of a mesh with " +
                                std::to_string(num_vertices_) + " vertices and " + std::to_string(this->num_faces()) +
                                " faces, not " + std::to_string(num_vertices) + " and " + std::to_string(num_faces));
  }
}

int MeshTopology::edge(int a, int b) const {
  if (a < 0 || b < 0 || a >= num_vertices_ || b >= num_vertices_) return -1;
  const IndexRange ring = neighbours(a);
  const int* it = std::lower_bound(ring.begin(), ring.end(), b);
  if (it == ring.end() || *it != b) return -1;
  return neighbour_edges(a)[static_cast<int>(it - ring.begin())];
}

std::vector<std::vector<int>> MeshTopology::boundary_loops() const {
  std::vector<std::vector<int>> loops;
  if (boundary_.empty()) return loops;
  std::vector<int> next(static_cast<std::size_t>(num_vertices_), -1);
  for (const auto& [a, b] : boundary_) {
    if (next[static_cast<std::size_t>(a)] >= 0) {
      throw MeshError(Kind::kNonManifoldVertex, "non-manifold vertex " + std::to_string(a) +
                                                    ": it starts two boundary edges (bowtie)");
    }
    next[static_cast<std::size_t>(a)] = b;
  }
  // The smallest vertex not yet on a loop starts the next loop, and is
  // that loop's smallest vertex.
  for (int start = 0; start < num_vertices_; ++start) {
    if (next[static_cast<std::size_t>(start)] < 0) continue;
    std::vector<int> loop;
    for (int v = start; next[static_cast<std::size_t>(v)] >= 0;) {
      loop.push_back(v);
      const int w = next[static_cast<std::size_t>(v)];
      next[static_cast<std::size_t>(v)] = -1;
      v = w;
    }
    loops.push_back(std::move(loop));
  }
  return loops;
}

}  // namespace depict::geometry
