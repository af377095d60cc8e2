// An annotated drawing -> a 3D model (thesis ch.3 §3.4.2 and §3.5.2).
//
// A Model is the primitives placed over the drawing plus the annotations
// relating them, all plain data keyed by primitive id. build_model() turns
// it into meshes. Annotations take precedence over handle parameters and
// are applied in the thesis's order (§3.5):
//
//   1. same-scale   every referenced cross-section gets the set's mean scale
//                   (a scale handle is set, or inserted, at its t);
//   2. same-tilt    every referenced cross-section gets the set's mean
//                   |tilt|, keeping its own sign (a tilt handle is set or
//                   inserted); tilt angles to the image plane are unsigned;
//   3. connection   depth: a depth-first walk of the connection graph from
//                   the first primitive (model order) of each connected
//                   component; the root keeps its depth and each primitive
//                   reached through a connection is translated in z once,
//                   by the c minimising  integral [P_f(beta)_z - Q_f(beta)_z + c]^2
//                   over the connection curve beta (P the primitive being
//                   placed, Q the one already placed, f the chosen front or
//                   back surface): c = mean of Q_f - P_f over the curve
//                   samples that lie over both surfaces. A one-point curve
//                   is the drag variant: c = Q_f(a)_z - P_f(a)_z.
//   4. same-length  every primitive of the set gets the set's mean length
//                   (3D spine length, or ellipsoid long axis 2A) by scaling
//                   its spine about its pivot (its attachment origin toward
//                   its parent in the walk, else its centre; the
//                   cross-section scale is unchanged), or its 2D major axis
//                   (ellipsoid); the primitives attached below it in the
//                   walk are translated so that they stay connected;
//   5. alignment    one primitive: translated so that its attachment origin
//                   lies on the sheet owner's symmetry sheet (on the tangent
//                   plane at the sheet point closest to it). Two primitives:
//                   the smallest least-squares translations that make their
//                   attachment origins mirror images across the average of
//                   their two tangent planes. Attached primitives follow;
//   6. mirror       the primitive and (with_attached) its attached primitives are
//                   duplicated and reflected across the tangent plane of the
//                   sheet owner's symmetry sheet at the point closest to the
//                   primitive's attachment origin.
//
// "Attached primitives" of n with respect to m are those reachable from n
// in the connection graph without passing through m. The attachment
// origin of n with respect to m (§3.5.2) is n's centre (the spine point at
// t = 0.5 or the ellipsoid centre) or, for a cylinder, one of its two 3D
// spine end points, whichever is closest in 2D to the connection curve
// between n and m; the centre when they are not connected.
//
// Symmetry sheets: cylinder.h (closest_point_on_sheet); an ellipsoid's
// sheet is its symmetry plane (ellipsoid.h).
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "depict/annotate/cylinder.h"
#include "depict/annotate/ellipsoid.h"
#include "depict/annotate/surface.h"
#include "depict/annotate/types.h"
#include "depict/geometry/bvh.h"

namespace depict::annotate {

enum class PrimitiveKind { kGeneralizedCylinder, kEllipsoid };

struct Primitive {
  int id = 0;  // unique within the model, any value
  PrimitiveKind kind = PrimitiveKind::kGeneralizedCylinder;
  CylinderSpec cylinder;    // used when kind == kGeneralizedCylinder
  EllipsoidSpec ellipsoid;  // used when kind == kEllipsoid
};

// A cross-section of a primitive: of a cylinder at t in [0, 1], of an
// ellipsoid its central circular one (t ignored).
struct CrossSectionRef {
  int primitive = 0;
  double t = 0.0;
};

enum class FaceSide { kFront, kBack };

struct Connection {
  int first = 0;   // primitive ids, first != second
  int second = 0;
  Points2 curve;   // #C >= 1 world xy points: the drawn intersection curve, or the dragged point
  FaceSide first_side = FaceSide::kFront;   // which surface of `first` the curve lies on
  FaceSide second_side = FaceSide::kFront;  // and of `second`
};

struct SameScale {
  std::vector<CrossSectionRef> sections;  // >= 2
};
struct SameTilt {
  std::vector<CrossSectionRef> sections;  // >= 2
};
struct SameLength {
  std::vector<int> primitives;  // >= 2 distinct ids
};
struct Alignment {
  int sheet_owner = 0;
  std::vector<int> primitives;  // 1 or 2 distinct ids, none the sheet owner
};
struct Mirror {
  int sheet_owner = 0;
  int primitive = 0;  // != sheet_owner
  // Copy the primitives attached to `primitive` too (§3.5.2); false: only
  // `primitive` itself, joined to the sheet owner.
  bool with_attached = true;
};

struct Annotations {
  std::vector<SameScale> same_scale;
  std::vector<SameTilt> same_tilt;
  std::vector<Connection> connections;
  std::vector<SameLength> same_length;
  std::vector<Alignment> alignments;
  std::vector<Mirror> mirrors;
};

struct Model {
  std::vector<Primitive> primitives;
  Annotations annotations;
};

// Throws AnnotateError unless the model is consistent:
//   kDuplicatePrimitiveId  two primitives share an id;
//   kMissingPrimitive      an annotation names an id no primitive has (the
//                          message names the annotation and the id);
//   kCyclicConnections     a connection joins a primitive to itself, or the
//                          connections contain a cycle (two connections
//                          between the same pair included);
//   kInvalidArgument       an annotation with too few or repeated members,
//                          a t outside [0, 1], an empty or non-finite
//                          connection curve;
// and what validate_cylinder / validate_ellipsoid throw for a primitive.
void validate_model(const Model& model);

// One connected piece of the output, a primitive or a mirrored copy.
struct Part {
  int primitive = 0;  // id of the primitive (of the original, for a copy)
  int mirror = -1;    // index into annotations.mirrors that made this copy; -1 for an original
  PrimitiveKind kind = PrimitiveKind::kGeneralizedCylinder;
  Vertices V;  // the part's closed mesh
  Faces F;
  // The final axis, for armatures: a cylinder's 3D spine (#S by 3, t from
  // 0 to 1), an ellipsoid's long axis (2 by 3, -N end first).
  Vertices spine;
  double length = 0.0;  // 3D spine length, or 2A
  // After same-scale and same-tilt: a cylinder's per-sample scale s(t) and
  // tilt (#S each); an ellipsoid's short semi-axis b and tilt (1 entry each).
  Eigen::VectorXd scale;
  Eigen::VectorXd tilt;
  // Symmetry: for an ellipsoid its symmetry plane; for a cylinder the
  // tangent plane of its sheet at the spine midpoint.
  Plane symmetry;
  int parent = -1;  // index into parts of the part it is attached to in the walk; -1 for a root
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();  // applied after the solve (steps 3-5)
};

// Where a child part meets its parent, for armatures: the child's
// attachment origin with respect to the parent.
struct Joint {
  int parent = 0;  // part indices
  int child = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
};

struct ModelResult {
  // Parts: first one per primitive in model order, then the mirrored
  // copies, mirror annotation by mirror annotation.
  std::vector<Part> parts;
  std::vector<Joint> joints;  // one per parent link
  std::vector<Plane> mirror_planes;  // one per mirror annotation
  // All parts concatenated in order (disjoint closed components) and the
  // part index of every vertex.
  Vertices V;
  Faces F;
  Eigen::VectorXi vertex_part;
};

// Builds the 3D model (steps above). Throws what validate_model throws,
// kInvalidArgument for invalid options, and
// kConnectionOutsideOverlap when no sample of a connection curve lies over
// both chosen surfaces (the message names the two ids). With a `cancel`
// token: its progress is the fraction of primitives solved and meshed, and
// once it is cancelled the build throws Cancelled at the next primitive or
// surface ring.
ModelResult build_model(const Model& model, const SurfaceOptions& options = {}, CancelToken* cancel = nullptr);

// build_model() that remembers, per primitive id, the solved geometry and
// meshes of its last build: a primitive whose spec (after same-scale and
// same-tilt) is unchanged is not solved or meshed again, nor re-scaled when
// its same-length scalings are unchanged; only translations are redone.
// One builder per editing session makes a handle drag regenerate only the
// dragged primitive and those an annotation ties to it. The result equals
// build_model()'s up to rounding (cached meshes are translated, not
// regenerated in place). A failed build() keeps the previous cache.
class ModelBuilder {
 public:
  // Throws AnnotateError(kInvalidArgument) for invalid options.
  explicit ModelBuilder(const SurfaceOptions& options = {});

  // `cancel` as for build_model(); a cancelled build keeps the previous cache.
  ModelResult build(const Model& model, CancelToken* cancel = nullptr);

  // Forget every cached primitive.
  void clear();

  const SurfaceOptions& options() const { return options_; }
  // Primitive surfaces meshed by the last build() (a cache miss each).
  int surfaces_generated() const { return generated_; }
  // Primitive ids currently cached.
  int cached_primitives() const { return static_cast<int>(cache_.size()); }

 private:
  struct Entry;
  class Pass;  // one build(): the state its stages share
  SurfaceOptions options_;
  std::map<int, std::shared_ptr<Entry>> cache_;
  int generated_ = 0;
};

// Depth of the front or back surface of a mesh over image points (the P_f
// and Q_f of §3.5.2). Owns a copy of the mesh and a BVH over it.
class SurfaceDepth {
 public:
  // Throws AnnotateError(kInvalidArgument) for an empty mesh or a face
  // index out of range, and what geometry::TriangleBvh throws for
  // non-finite vertices.
  explicit SurfaceDepth(const PrimitiveMesh& mesh);

  // Only the faces whose xy bounding box meets the box [lo, hi]: queries
  // inside that box are answered exactly as by the whole mesh, and the BVH
  // is small (a connection curve covers a small part of a primitive).
  SurfaceDepth(const PrimitiveMesh& mesh, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi);

  // The largest z of the surface over xy (front) or the smallest (back);
  // nullopt off the mesh. Cast along z from just beyond the mesh's depth
  // range; z is interpolated from the hit triangle's corners, so it is
  // exact up to rounding.
  std::optional<double> at(const Eigen::Vector2d& xy, FaceSide side) const;

 private:
  Vertices V_;
  Faces F_;
  geometry::TriangleBvh bvh_;
  double z_min_ = 0.0, z_max_ = 0.0;
};

// The connection's depth offset c for `moving` relative to the already
// placed `fixed` (step 3); nullopt when no curve sample lies over both. A
// curve of more than one point is resampled to `samples` points uniformly
// in arc length.
std::optional<double> connection_depth_offset(const SurfaceDepth& moving, const SurfaceDepth& fixed,
                                              const Points2& curve, FaceSide moving_side, FaceSide fixed_side,
                                              int samples = 32);

}  // namespace depict::annotate
