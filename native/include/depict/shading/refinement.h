// Adaptive sqrt(3) refinement under a stroke (thesis ch.2 §2.6.1,
// Fig. 2.15): the mesh is refined where the stroke boundary (the image
// curve at distance w/2 from the base curve) overlaps edges longer than a
// threshold in pixels, until none is, so that thin or hard strokes can be
// reproduced on a coarse mesh.
//
// One round is Kobbelt's sqrt(3) step restricted to the marked faces:
// every marked face gets a vertex at its centroid and is split 1-to-3, then
// every old edge whose two faces were both split is flipped. An old edge
// with only one split side keeps its place until a later round splits the
// other side (the adaptive rule). Connectivity operations are OpenMesh's
// (split_copy, flip). OpenMesh's own adaptive composite subdivider is not
// used because it moves old vertices over its generations and does not
// expose the linear weights the add-on needs to carry UVs and colours.
//
// Only the faces near the stroke and two rings around them are handed to
// OpenMesh; faces on the border of that submesh are treated like faces on
// the mesh boundary.
//
// Faces with an edge on the mesh boundary are neither refined nor measured:
// sqrt(3)'s separate boundary rule is not implemented, and splitting them
// with the interior rule would leave their boundary edge unflippable and
// thin them round after round.
//
// Geometry: old vertices are never moved (the surface outside the stroke
// stays bit for bit the same). A new vertex starts at the face centroid and
// is lifted towards the corners' tangent planes (Phong tessellation,
// Boubekeur and Alexa 2008) by `phong_lift`, which stands in for sqrt(3)'s
// smoothing so that refined regions of curved meshes stay curved.
//
// Attribute transfer: `prolongation` gives every new vertex's attributes as
// a convex combination of old vertices' (the centroid rule applied to the
// attributes, without the lift); `face_parent` and `corner_barycentric`
// carry per-face and per-corner (face-corner, e.g. UV) attributes.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "depict/geometry/mesh_topology.h"
#include "depict/geometry/types.h"
#include "depict/shading/camera.h"
#include "depict/shading/stroke.h"

namespace depict::shading {

struct RefinementOptions {
  double max_edge_pixels = 4.0;  // threshold on image edge length under the boundary
  int max_rounds = 8;            // sqrt(3) rounds at most
  int max_new_vertices = 200000;
  double phong_lift = 0.75;      // 0: new vertices at centroids (flat)
  // Also refine edges crossed by the base curve to this length in pixels (0:
  // do not; beyond the thesis' criterion): vertex normals there then average
  // a smaller ring, so smooth shading along the base curve follows its
  // target more closely. Measured on the Fig. 2.2 patch (10-pixel cells,
  // hard stroke, I_trg = 0.7): 3.6% error unrefined, 1.1% at 3-4 pixels,
  // 2.0% at 2 pixels (the surface bends next to the constrained edges).
  double base_curve_edge_pixels = 4.0;
};

struct Refinement {
  geometry::Vertices V;  // #V' by 3; the first #V rows are the input vertices, unchanged
  // #F' by 3. Row f < #F is input face f, or one of its children if it was
  // split (or flipped); the other new faces follow.
  geometry::Faces F;
  // #V' by #V, rows sum to 1: attribute(new) = prolongation * attribute(old).
  // Rows of old vertices are the identity.
  geometry::SparseMatrix prolongation;
  // #F': the input face each output face lies in (after a flip a face spans
  // two input faces; it names one of them). Per-face attributes (material)
  // copy from it.
  Eigen::VectorXi face_parent;
  // #F' * 3 by 3: row 3 f + k holds the barycentric coordinates of corner k
  // of output face f relative to the corners of input face face_parent(f).
  // Interpolate face-corner attributes of the input face with them. They
  // may be slightly outside [0, 1] for a corner that lies in the neighbour
  // of face_parent(f) (after a flip).
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> corner_barycentric;
  int rounds = 0;
  // Longest image length of an edge under the stroke boundary, before and
  // after refinement, pixels (0 if no edge is under it), and the median
  // after. Faces next to the mesh boundary may keep the maximum above the
  // threshold (see above); the median shows what the stroke mostly sees.
  double max_edge_pixels_before = 0.0;
  double max_edge_pixels_after = 0.0;
  double median_edge_pixels_after = 0.0;
  bool changed() const { return V.rows() > prolongation.cols(); }
};

// Image lengths of the front-facing edges overlapped by the stroke boundary
// (see above). Edges of faces that are back-facing, behind a
// perspective camera or on the mesh boundary are ignored; so are faces
// none of whose vertices is in `allowed` (#V booleans, or empty for all).
// topology: MeshTopology(#V, F).
struct BoundaryEdges {
  double max = 0.0;     // pixels, 0 if count == 0
  double median = 0.0;  // pixels
  int count = 0;        // edges under the stroke boundary
};
BoundaryEdges boundary_edge_pixels(const Eigen::Ref<const geometry::Vertices>& V,
                                   const Eigen::Ref<const geometry::Faces>& F,
                                   const geometry::MeshTopology& topology, const Camera& camera,
                                   const Eigen::Ref<const Curve2>& curve, double width,
                                   const std::vector<bool>& allowed = {});

// Refines (V, F), which must be a valid mesh (validate_mesh) with
// topology MeshTopology(#V, F), under the stroke. Faces are marked when they are front-facing, have a vertex in
// `allowed` (empty: all), and one of their edges is overlapped by the
// stroke boundary and longer than max_edge_pixels in the image, or crossed
// by the base curve and longer than base_curve_edge_pixels. Edges
// between faces of different `face_labels` (#F ints, e.g. material
// indices; empty: none) and the edges listed in `locked_edges` (UV seams,
// #locked by 2 vertex pairs; a pair that is no edge of F locks nothing)
// are never flipped, so per-face and per-corner attributes stay consistent
// across them.
// Stops when no face is marked, after max_rounds, or before exceeding
// max_new_vertices. Returns the input unchanged (rounds = 0) if nothing is
// marked. Throws std::invalid_argument on mismatched sizes.
Refinement refine_under_stroke(const Eigen::Ref<const geometry::Vertices>& V,
                               const Eigen::Ref<const geometry::Faces>& F,
                               const geometry::MeshTopology& topology, const Camera& camera,
                               const Eigen::Ref<const Curve2>& curve, double width,
                               const RefinementOptions& options = {}, const std::vector<bool>& allowed = {},
                               const std::vector<int>& face_labels = {},
                               const Eigen::Ref<const Eigen::Matrix<int, Eigen::Dynamic, 2, Eigen::RowMajor>>&
                                   locked_edges = Eigen::Matrix<int, Eigen::Dynamic, 2, Eigen::RowMajor>());

}  // namespace depict::shading
