// Bounding volume hierarchy over a triangle mesh, for picking (mouse ray ->
// surface point) and closest-point queries (strokes, constraints).
//
// Conventions (see types.h): V is #V by 3 float64, F is #F by 3 int32.
// Barycentric coordinates are returned as w = (w0, w1, w2), w0 + w1 + w2 = 1,
// each in [0, 1], and the surface point of face f is
//
//   p = w0 * V.row(F(f, 0)) + w1 * V.row(F(f, 1)) + w2 * V.row(F(f, 2)).
//
// The tree is built once (binned surface-area heuristic) and stored as a flat
// array of 64-byte nodes in depth-first order; the triangles' corner positions
// are copied into leaf order so a leaf's triangles are contiguous in memory.
// refit(V) updates positions and boxes after vertices move, keeping the
// topology of the tree: queries stay exact, only their speed degrades if the
// mesh deforms a lot (then rebuild by constructing a new TriangleBvh).
//
// Queries are const and may run concurrently from several threads.
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "depict/geometry/types.h"

namespace depict::geometry {

// Closest intersection of a ray with the mesh.
struct RayHit {
  int face = -1;                                          // row of F
  Eigen::Vector3d barycentric = Eigen::Vector3d::Zero();  // (w0, w1, w2), see above
  // Ray parameter: the hit point is origin + t * direction. It is the
  // Euclidean distance when direction has unit length.
  double t = 0.0;
};

// Point of the mesh nearest to a query point.
struct ClosestPoint {
  int face = -1;                                          // row of F
  Eigen::Vector3d barycentric = Eigen::Vector3d::Zero();  // (w0, w1, w2), see above
  Eigen::Vector3d point = Eigen::Vector3d::Zero();        // the nearest surface point
  double distance = 0.0;                                  // |point - query|
};

// Results of TriangleBvh::intersect_many, one row per ray.
struct RayHits {
  Eigen::VectorXi face;  // #rays; -1 where the ray misses
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> barycentric;  // #rays by 3; 0 on a miss
  Eigen::VectorXd t;     // #rays; +inf on a miss
};

using Rays = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;

// The ray/triangle test of TriangleBvh::intersect (documented there) for one
// triangle with corners a, b, c; the result's face is -1. Exposed so tests
// and brute-force fallbacks use exactly the same arithmetic.
std::optional<RayHit> intersect_triangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                         const Eigen::Vector3d& c, const Eigen::Vector3d& origin,
                                         const Eigen::Vector3d& direction, double t_min, double t_max);

// Nearest point to p of the closed triangle a, b, c; barycentric is relative
// to (a, b, c) and the result's face is -1. A degenerate triangle (collinear
// or coincident corners) is treated as the union of its three sides.
ClosestPoint closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                       const Eigen::Vector3d& b, const Eigen::Vector3d& c);

class TriangleBvh {
 public:
  // Leaves hold at most this many triangles.
  static constexpr int kMaxLeafSize = 8;

  // An empty tree: every query misses.
  TriangleBvh() = default;

  // Builds the tree over all faces of (V, F). Degenerate (zero-area) faces
  // are allowed; rays never hit them, closest_point handles them as
  // segments. Throws MeshError (triangle_mesh.h, a std::invalid_argument)
  // naming the face if some F(f, k) is outside [0, #V), or the vertex if V
  // has a non-finite entry.
  TriangleBvh(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F);

  // Takes new positions for the same vertices (same #V, same F as at
  // construction), then recomputes every box bottom-up in O(#F) without
  // changing the tree. Throws std::invalid_argument if V.rows() differs from
  // the #V given at construction, MeshError naming the vertex if V has a
  // non-finite entry.
  void refit(const Eigen::Ref<const Vertices>& V);

  // Closest hit of the ray origin + t * direction with t in [t_min, t_max],
  // or std::nullopt. direction need not be normalised but must be nonzero
  // (a zero direction misses). Ties at equal t go to the lowest face index.
  //
  // The triangle test is Möller–Trumbore's barycentric solve written as
  // three signed volumes of (origin, edge, direction), each accepted down to
  // minus a bound on its rounding error. So a ray whose exact intersection
  // lies on the closed triangle, including its edges and corners, is never
  // rejected: a ray through a shared edge or vertex hits at least one of the
  // faces around it (no cracks). Hits within that rounding bound outside the
  // triangle are accepted too and their barycentrics clamped to [0, 1].
  // Both sides of a face are hit. Rays parallel to a face's plane do not
  // hit it.
  std::optional<RayHit> intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                                  double t_min = 0.0,
                                  double t_max = std::numeric_limits<double>::infinity()) const;

  // intersect() for each row of origins and directions (both #rays by 3).
  // Throws std::invalid_argument if their row counts differ.
  RayHits intersect_many(const Eigen::Ref<const Rays>& origins, const Eigen::Ref<const Rays>& directions,
                         double t_min = 0.0,
                         double t_max = std::numeric_limits<double>::infinity()) const;

  // Nearest point of the mesh to p among points closer than max_distance,
  // or std::nullopt if there is none (or the tree is empty). Ties go to the
  // lowest face index.
  std::optional<ClosestPoint> closest_point(
      const Eigen::Vector3d& p, double max_distance = std::numeric_limits<double>::infinity()) const;

  int num_faces() const { return static_cast<int>(face_of_slot_.size()); }
  int num_vertices() const { return num_vertices_; }
  int num_nodes() const { return static_cast<int>(nodes_.size()); }
  // Number of levels (1 for a single leaf, 0 when empty).
  int depth() const { return depth_; }

 private:
  // One node: its box, then either a leaf's triangle range (count > 0,
  // triangles [first, first + count) in slot order) or, for an inner node
  // (count == 0), the index of its second child; the first child is the
  // next node.
  struct alignas(64) Node {
    double lo[3];
    double hi[3];
    std::int32_t first_or_second_child;
    std::int32_t count;
  };
  static_assert(sizeof(Node) == 64, "a node should fill exactly one cache line");

  // A triangle's corners, copied from V in leaf order.
  struct Triangle {
    Eigen::Vector3d a, b, c;
  };

  struct BuildItem;  // a face's box and centroid, during build()
  void build(std::vector<BuildItem>& items);
  void refit_boxes();

  std::vector<Node> nodes_;
  std::vector<Triangle> triangles_;   // slot order
  std::vector<int> face_of_slot_;     // slot -> row of F
  Faces faces_in_slot_order_;         // F permuted to slot order, for refit
  int num_vertices_ = 0;
  int depth_ = 0;
};

}  // namespace depict::geometry
