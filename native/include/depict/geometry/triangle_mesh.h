// Mesh validation and a connectivity-owning triangle mesh.
//
// validate_mesh() states what every Depict solver may assume about a mesh;
// TriangleMesh checks it once and answers connectivity queries (boundary,
// one-rings, adjacency, edges) from an OpenMesh halfedge structure, and
// holds the mesh's flat MeshTopology (mesh_topology.h) for the hot paths.
//
// Arrays follow types.h:
//   V  #V by 3 vertex positions (float64)
//   F  #F by 3 vertex indices (int32), counter-clockwise seen from outside
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "depict/geometry/mesh_topology.h"
#include "depict/geometry/types.h"

namespace depict::geometry {

// Thrown for a mesh that breaks the contract of validate_mesh(). what()
// names the problem and the offending vertex, face or edge indices.
class MeshError : public std::invalid_argument {
 public:
  enum class Kind {
    kEmpty,              // no vertices or no faces
    kIndexOutOfRange,    // F(f, k) < 0 or >= #V
    kNonFiniteVertex,    // NaN or inf coordinate
    kDegenerateFace,     // repeated index or (relatively) zero area
    kNonManifoldEdge,    // edge in > 2 faces, or traversed twice the same way
    kNonManifoldVertex,  // faces around a vertex form more than one fan
  };

  MeshError(Kind kind, const std::string& message)
      : std::invalid_argument(message), kind_(kind) {}

  Kind kind() const noexcept { return kind_; }

 private:
  Kind kind_;
};

// "empty", "index_out_of_range", ... (stable names for the Python side).
const char* to_string(MeshError::Kind kind);

// Default relative tolerance of the zero-area test in validate_mesh().
inline constexpr double kDegenerateFaceTolerance = 1e-12;

// Throws MeshError unless (V, F) is an oriented 2-manifold triangle mesh,
// possibly with boundary. Checks, in this order (the first failure throws):
//   1. #V > 0 and #F > 0;
//   2. every index 0 <= F(f, k) < #V (names the face and the value);
//   3. every coordinate of every vertex is finite (names the vertex);
//   4. no face is degenerate (names the face): no repeated index, and
//        2 area(f) > degenerate_tolerance * (longest edge of f)^2,
//      which bounds the sine of every angle of f from below, so it is
//      independent of scale and rejects needles as well as caps;
//   5. every edge is used by at most 2 faces, and in opposite directions
//      when used by 2 (consistent orientation; names the edge and faces);
//   6. the faces around every vertex form a single fan, i.e. no bowtie
//      (names the vertex).
// Loose vertices (referenced by no face) are allowed; step 3 still applies
// to them.
// Cost O(#V + #F log #F).
void validate_mesh(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F,
                   double degenerate_tolerance = kDegenerateFaceTolerance);

// validate_mesh() that returns the connectivity its step 5 builds
// (MeshTopology(#V, F), mesh_topology.h), for callers that need both.
MeshTopology validated_topology(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F,
                                double degenerate_tolerance = kDegenerateFaceTolerance);

// Per face, true where step 4 of validate_mesh() would refuse it: a
// repeated index, or 2 area <= degenerate_tolerance * (longest edge)^2 with
// finite corners (a face with a NaN or infinite corner is false here and
// left to step 3, which names the vertex). Throws MeshError for an index
// out of range. O(#F).
Eigen::Array<bool, Eigen::Dynamic, 1> degenerate_faces(const Eigen::Ref<const Vertices>& V,
                                                       const Eigen::Ref<const Faces>& F,
                                                       double degenerate_tolerance = kDegenerateFaceTolerance);

// Steps 1 and 2 of validate_mesh() only: throws MeshError if V or F is
// empty or an index is out of range. The minimum every geometry function
// needs to stay memory-safe; O(#F).
void validate_face_indices(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F);

// Steps 1 to 3 of validate_mesh() and the combinatorial half of step 4 (no
// face repeats a vertex): what the per-triangle functions (laplacian.h,
// normals.h) need for a finite result of the documented meaning. Faces of
// (nearly) zero area, non-manifold edges and bowties pass. O(#V + #F).
void validate_triangle_soup(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F);

// Step 3 of validate_mesh() alone: throws MeshError (kNonFiniteVertex)
// naming the first vertex with a NaN or inf coordinate. O(#V).
void validate_finite_vertices(const Eigen::Ref<const Vertices>& V);

// A face array without its vertices (patch_topology() in texture/patch.h):
// throws MeshError naming the face unless every F(f, k) >= 0
// (kIndexOutOfRange) and no face repeats a vertex (kDegenerateFace). An
// empty F passes. O(#F).
void validate_face_array(const Eigen::Ref<const Faces>& F);

// Triangulates polygons (Blender's faces: quads, n-gons) without the
// zero-area triangles a plain ear clipping makes at collinear corners.
// Polygon p has sizes(p) >= 3 corners, listed counter-clockwise (seen from
// outside) in `corners` after those of polygons 0..p-1; corners(c) is a
// vertex index. Returns sum(sizes - 2) triangles, polygon by polygon, each
// row three corner indices c (rows of `corners`, not vertex indices), in
// the polygon's winding. Each polygon is clipped in its Newell plane, one
// ear at a time, always the ear with the widest smallest angle
// (2 area / longest edge^2) that contains no other corner; so a polygon
// whose corners are not all collinear gets no zero-area triangle unless it
// overlaps itself. Throws MeshError for a vertex index out of range or a
// non-finite vertex of a polygon (naming the vertex), std::invalid_argument
// for sizes that are < 3 or do not add up to #corners. O(sum sizes^2).
Faces triangulate_polygons(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Eigen::VectorXi>& corners,
                           const Eigen::Ref<const Eigen::VectorXi>& sizes);

// An immutable triangle mesh that passed validate_mesh(), with its
// connectivity in an OpenMesh halfedge structure (kept in the .cpp so that
// includers do not compile OpenMesh). Vertex and face indices are the rows
// of V and F. Copies are cheap and share the immutable data.
class TriangleMesh {
 public:
  using Edges = Eigen::Matrix<int, Eigen::Dynamic, 2, Eigen::RowMajor>;

  // Validates (throws MeshError, see validate_mesh) and builds topology().
  // Copies V and F. The OpenMesh halfedge structure behind edges(),
  // boundary and one-ring queries is built on the first of them (once,
  // thread-safe): callers of V, F and topology() only never pay for it.
  TriangleMesh(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F,
               double degenerate_tolerance = kDegenerateFaceTolerance);

  int num_vertices() const;
  int num_faces() const;
  int num_edges() const;  // undirected edges
  const Vertices& vertices() const;
  const Faces& faces() const;

  // #E by 2 undirected edges, each row (a, b) with a < b, rows sorted
  // lexicographically.
  Edges edges() const;

  // True if v lies on a boundary loop. Loose vertices are not boundary.
  bool is_boundary_vertex(int v) const;
  // True if no face references v.
  bool is_loose_vertex(int v) const;

  // All boundary vertices, ascending.
  std::vector<int> boundary_vertices() const;

  // One vector per boundary loop (hole or outer boundary). Within a loop,
  // consecutive vertices (and last -> first) are a directed edge of the
  // face on that boundary edge, so for a disk with faces counter-clockwise
  // seen from +z the outer loop runs counter-clockwise. Each loop starts at
  // its smallest vertex index; loops are sorted by that first vertex.
  // Empty for a closed mesh.
  std::vector<std::vector<int>> boundary_loops() const;

  // Neighbours of v, counter-clockwise around v seen from outside, so that
  // consecutive entries span a face of v. For an interior vertex the ring
  // is cyclic and starts at an unspecified neighbour; for a boundary vertex
  // it starts and ends at v's two boundary neighbours (consecutive pairs
  // are exactly v's faces). Empty for a loose vertex. Throws
  // std::out_of_range unless 0 <= v < #V.
  std::vector<int> vertex_one_ring(int v) const;

  // #F by 3: entry (f, k) is the face across edge (F(f, k), F(f, (k+1) % 3))
  // of face f, or -1 on a boundary edge.
  Faces face_adjacency() const;

  // The same connectivity in flat arrays (mesh_topology.h), built by the
  // validation and shared by every copy.
  const MeshTopology& topology() const;

 private:
  struct Impl;
  std::shared_ptr<const Impl> impl_;
};

}  // namespace depict::geometry
