// The connectivity of a triangle mesh in flat arrays: compressed (CSR)
// vertex adjacency and vertex-face incidence, the face across each edge,
// the undirected edges with their lookup, and the boundary loops.
//
// Built once per mesh from (#V, F) alone, without positions and without a
// halfedge structure, in O(#V + #F) plus a sort of each vertex's edges
// (O(#F log d) for vertex degree d): the hot paths (the shading editor,
// the stroke solver, refinement, texture patches) build it for every
// refined mesh and share it with everything that walks the mesh.
// TriangleMesh (triangle_mesh.h) holds one for its mesh (topology()).
//
// Arrays follow types.h: F is #F by 3 vertex indices, counter-clockwise
// seen from outside. Conventions:
//   - edge k of face f is the directed edge F(f, k) -> F(f, (k + 1) % 3);
//   - edges are undirected, numbered 0 .. #E-1 in lexicographic order of
//     (a, b) with a < b, as TriangleMesh::edges() lists them.
#pragma once

#include <utility>
#include <vector>

#include <Eigen/Core>

#include "depict/geometry/types.h"

namespace depict::geometry {

// A contiguous run of indices inside one of MeshTopology's arrays; valid
// while the topology lives.
class IndexRange {
 public:
  IndexRange(const int* begin, const int* end) : begin_(begin), end_(end) {}
  const int* begin() const { return begin_; }
  const int* end() const { return end_; }
  int size() const { return static_cast<int>(end_ - begin_); }
  bool empty() const { return begin_ == end_; }
  int operator[](int i) const { return begin_[i]; }

 private:
  const int* begin_;
  const int* end_;
};

class MeshTopology {
 public:
  using Edges = Eigen::Matrix<int, Eigen::Dynamic, 2, Eigen::RowMajor>;

  // No vertices, no faces.
  MeshTopology() = default;

  // The connectivity of faces F over num_vertices vertices. Requires, and
  // checks (throws MeshError, triangle_mesh.h, naming the face or edge):
  //   - 0 <= F(f, k) < num_vertices (kIndexOutOfRange);
  //   - no face repeats a vertex (kDegenerateFace);
  //   - every edge in at most 2 faces, in opposite directions when in 2
  //     (kNonManifoldEdge): steps 2, 5 and the combinatorial half of 4 of
  //     validate_mesh(). Vertex fans (step 6) are not checked here; see
  //     boundary_loops().
  // Loose vertices (in no face) are allowed and have no neighbours.
  // Throws std::invalid_argument unless 0 <= num_vertices < 2^31.
  MeshTopology(Eigen::Index num_vertices, const Eigen::Ref<const Faces>& F);

  int num_vertices() const { return num_vertices_; }
  int num_faces() const { return static_cast<int>(face_adjacency_.rows()); }
  int num_edges() const { return static_cast<int>(edges_.rows()); }
  // Throws std::invalid_argument, naming `caller`, unless this topology has
  // num_vertices vertices and num_faces faces: a function handed the
  // topology of another mesh would read out of bounds.
  void require_size(Eigen::Index num_vertices, Eigen::Index num_faces, const char* caller) const;

  // The vertices sharing an edge with v, ascending, each once. O(1).
  // Precondition 0 <= v < #V (unchecked).
  IndexRange neighbours(int v) const {
    return {neighbour_.data() + neighbour_start_[v], neighbour_.data() + neighbour_start_[v + 1]};
  }
  // The edge to each of neighbours(v), in the same order.
  IndexRange neighbour_edges(int v) const {
    return {neighbour_edge_.data() + neighbour_start_[v], neighbour_edge_.data() + neighbour_start_[v + 1]};
  }
  // The faces with v as a corner, ascending. O(1), unchecked as above.
  IndexRange vertex_faces(int v) const {
    return {vertex_face_.data() + vertex_face_start_[v], vertex_face_.data() + vertex_face_start_[v + 1]};
  }

  // The CSR arrays behind neighbours(): #V + 1 offsets (offsets[v] ..
  // offsets[v + 1] index `neighbour_list`), 2 #E entries.
  const std::vector<int>& neighbour_offsets() const { return neighbour_start_; }
  const std::vector<int>& neighbour_list() const { return neighbour_; }

  // #F by 3: entry (f, k) is the face across edge k of face f, or -1 on a
  // boundary edge; TriangleMesh::face_adjacency()'s convention.
  const Faces& face_adjacency() const { return face_adjacency_; }
  // #F by 3: entry (f, k) is the edge number of edge k of face f.
  const Faces& face_edges() const { return face_edges_; }

  // #E by 2, row e = (a, b) with a < b, rows in lexicographic order.
  const Edges& edges() const { return edges_; }
  // The number of edge {a, b} (either order), or -1 if a and b share no
  // edge or either is out of range. O(log d).
  int edge(int a, int b) const;
  // True if edge e lies in one face only. Precondition 0 <= e < #E.
  bool is_boundary_edge(int e) const { return edge_faces_[static_cast<std::size_t>(e)] == 1; }

  // One vector per boundary loop (hole or outer boundary), with
  // TriangleMesh::boundary_loops()'s convention: consecutive vertices (and
  // last -> first) are edge k of the one face on that edge, so a disk with
  // faces counter-clockwise seen from +z has its loop counter-clockwise;
  // each loop starts at its smallest vertex; loops are sorted by it. Empty
  // for a closed mesh. Throws MeshError (kNonManifoldVertex) naming the
  // vertex if one vertex starts two boundary edges (a bowtie on the
  // boundary). O(#V).
  std::vector<std::vector<int>> boundary_loops() const;

 private:
  int num_vertices_ = 0;
  std::vector<int> neighbour_start_{0}, neighbour_, neighbour_edge_;
  std::vector<int> vertex_face_start_{0}, vertex_face_;
  Faces face_adjacency_, face_edges_;
  Edges edges_;
  std::vector<char> edge_faces_;                 // 1 or 2 per edge
  std::vector<std::pair<int, int>> boundary_;  // boundary edges as their face runs them
};

}  // namespace depict::geometry
