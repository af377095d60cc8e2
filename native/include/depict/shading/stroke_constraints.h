// From an image-space stroke to constraints on the mesh (thesis ch.2
// §2.5.2, §2.5.3, §2.6.1):
//
//   1. trace_stroke: project the base curve onto the visible, front-facing
//      mesh and intersect it with the mesh edges;
//   2. find_highlights: highlights, found by thresholding vertex intensity;
//   3. stroke_targets: per crossed edge e, the edge normal n_e, the target
//      normal n_e^trg (minimal rotation about the stroke tangent, eq. 2.2)
//      and the target edge vector e^trg (the edge rotated by the minimal
//      rotation taking n_e to n_e^trg).
//
// Arrays follow geometry/types.h: V is #V by 3 float64, F is #F by 3 int32,
// counter-clockwise seen from outside.
#pragma once

#include <vector>

#include <Eigen/Core>

#include <functional>
#include <optional>

#include "depict/geometry/bvh.h"
#include "depict/geometry/mesh_topology.h"
#include "depict/geometry/types.h"
#include "depict/shading/camera.h"
#include "depict/shading/shading_model.h"
#include "depict/shading/stroke.h"

namespace depict::shading {

// One crossing of the projected base curve with a mesh edge (v0, v1):
//   p = a x_v0 + (1 - a) x_v1,  a in [0, 1]   (the thesis' p_e, a_e).
struct EdgeCrossing {
  int v0 = -1;
  int v1 = -1;
  double a = 0.5;
  int face_from = -1;  // face the curve leaves through the edge
  int face_to = -1;    // face it enters
  Eigen::Vector3d point = Eigen::Vector3d::Zero();        // p
  Eigen::Vector2d image_point = Eigen::Vector2d::Zero();  // P(p), pixels
  Eigen::Vector2d image_tangent = Eigen::Vector2d::UnitX();  // unit curve direction at p
  double arc_length = 0.0;  // along the base curve from its first point, pixels
};

// A point of the base curve on the surface.
struct SurfacePoint {
  int face = -1;
  Eigen::Vector3d barycentric = Eigen::Vector3d::Zero();  // of F(face, 0..2)
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  double arc_length = 0.0;
};

struct StrokeTrace {
  std::vector<EdgeCrossing> crossings;  // in curve order
  SurfacePoint first;                   // first curve point on the mesh
  SurfacePoint last;                    // last curve point on the mesh
  // Parts of the curve off the mesh (outside it in the image, beyond a
  // mesh boundary, over back-facing faces or behind an occluder) are
  // skipped; true if any was.
  bool left_mesh = false;
  // The curve ran onto a silhouette (a back-facing face) or behind another
  // part of the surface, first at arc length clipped_at. The stroke is
  // clipped there (§2.5: silhouettes are fixed): the walk resumes only where
  // the curve comes back onto the same stretch of surface.
  bool clipped_at_silhouette = false;
  double clipped_at = 0.0;
};

// Traces the polyline `curve` (pixels, see smooth_base_curve) over the
// mesh. The first curve point that hits the mesh (first BVH hit of its
// view ray, which must be a front-facing face) starts a walk that follows
// the curve across faces in the image plane, recording every edge it
// crosses. The walk stops at a boundary edge and restarts at the next
// curve point whose ray hits the mesh.
//
// When the walk enters a back-facing face, or a curve point's surface is
// hidden behind another part, the stroke is clipped there
// (clipped_at_silhouette): it resumes at a later curve point only if that
// point's surface is within a few image gaps of the last one (a small fold
// of a scanned surface), and ends otherwise.
//
// face_adjacency is MeshTopology::face_adjacency() of (V, F); bvh is built
// on the same (V, F). Throws StrokeError:
//   kZeroLength          curve has fewer than 2 points or zero length;
//   kMissesMesh          no curve point hits a front-facing face.
StrokeTrace trace_stroke(const Eigen::Ref<const geometry::Vertices>& V,
                         const Eigen::Ref<const geometry::Faces>& F,
                         const Eigen::Ref<const geometry::Faces>& face_adjacency,
                         const geometry::TriangleBvh& bvh, const Camera& camera,
                         const Eigen::Ref<const Curve2>& curve);

// The closest hit of a ray with (V, F), t >= t_min: what trace_stroke and
// find_highlights ask of a BVH. The overloads taking one let a caller
// answer from several trees (ShadingEditor: the tree of the mesh before
// refinement plus one over the faces refinement changed).
using RayQuery = std::function<std::optional<geometry::RayHit>(const Eigen::Vector3d& origin,
                                                               const Eigen::Vector3d& direction, double t_min)>;
StrokeTrace trace_stroke(const Eigen::Ref<const geometry::Vertices>& V,
                         const Eigen::Ref<const geometry::Faces>& F,
                         const Eigen::Ref<const geometry::Faces>& face_adjacency, const RayQuery& rays,
                         const Camera& camera, const Eigen::Ref<const Curve2>& curve);

// A highlight: a connected set of front-facing vertices whose intensity is
// within `tolerance` of a local maximum of vertex intensity (the peak).
struct Highlight {
  int peak = -1;                // vertex with the largest intensity
  double intensity = 0.0;       // at the peak
  Eigen::Vector2d image_position = Eigen::Vector2d::Zero();  // P(x_peak)
  double image_radius = 0.0;    // 2 x the largest standard deviation of P(x), pixels
  // The same for the core: the vertices within tolerance / 4 of the peak.
  // On a bump above a plane almost as bright as its highlight, the
  // highlight at tolerance can spread over the whole plane; its core stays
  // around the peak.
  double core_radius = 0.0;
  // A point highlight (a strict 2D maximum, as on a sphere) rather than a
  // highlight line or area: its extent shrinks when the tolerance does.
  bool is_point = false;
  std::vector<int> vertices;    // ascending
};

struct HighlightOptions {
  // A local maximum is a highlight if its intensity is at least this
  // fraction of ShadingModel::max_intensity for its eye direction.
  double min_fraction = 0.8;
  // Vertices within this intensity of the peak belong to the highlight.
  double tolerance = 0.05;
  // is_point when the highlight's image extent at tolerance is at least
  // this many times its extent at tolerance / 4 (about 2 for a quadratic
  // peak, 1 for a line or an area of constant intensity).
  double point_extent_ratio = 1.4;
};

// Highlights of the visible part of the mesh, brightest first. Vertices
// count as visible when their normal faces the eye and their view ray's
// first hit lies on one of their faces. intensities is vertex_intensities()
// of (V, F), topology MeshTopology(#V, F) (for the one-rings).
std::vector<Highlight> find_highlights(const Eigen::Ref<const geometry::Vertices>& V,
                                       const Eigen::Ref<const geometry::Faces>& F,
                                       const geometry::MeshTopology& topology,
                                       const Eigen::Ref<const Eigen::VectorXd>& intensities,
                                       const geometry::TriangleBvh& bvh, const Camera& camera,
                                       const ShadingModel& shading, const HighlightOptions& options = {});
std::vector<Highlight> find_highlights(const Eigen::Ref<const geometry::Vertices>& V,
                                       const Eigen::Ref<const geometry::Faces>& F,
                                       const geometry::MeshTopology& topology,
                                       const Eigen::Ref<const Eigen::VectorXd>& intensities, const RayQuery& rays,
                                       const Camera& camera, const ShadingModel& shading,
                                       const HighlightOptions& options = {});

// Target of one crossed edge.
struct EdgeTarget {
  Eigen::Vector3d edge_normal = Eigen::Vector3d::UnitZ();    // n_e: normalised sum of its faces' normals
  Eigen::Vector3d tangent = Eigen::Vector3d::UnitX();        // t: unit stroke tangent in n_e's tangent plane
  double original_intensity = 0.0;                           // I_0 = rho(n_e)
  double target_intensity = 0.0;                             // I_trg (shading strokes)
  double angle = 0.0;                                        // alpha of eq. 2.2, radians
  Eigen::Vector3d target_normal = Eigen::Vector3d::UnitZ();  // n_e^trg = n(alpha)
  Eigen::Vector3d target_edge = Eigen::Vector3d::Zero();     // e^trg, target of x_v0 - x_v1
  bool reached = true;  // false if no alpha gives I_trg (the closest is used)
};

// Full positional target for a surface point (highlight motion, Fig. 2.12):
// sum_k barycentric[k] x_{F(face, k)} = target.
struct PointTarget {
  SurfacePoint where;
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
};

// An edge of a face where the chain of crossed edges begins or ends,
// turned with the rotation of that face's crossed edge: x_v0 - x_v1 = target.
struct EndEdgeTarget {
  int v0 = -1, v1 = -1;
  std::size_t crossing = 0;  // whose rotation it takes
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
};

struct StrokeTargets {
  std::vector<EdgeCrossing> crossings;  // trace.crossings, possibly cut at a highlight
  std::vector<EdgeTarget> edges;        // one per crossing
  std::vector<PointTarget> points;      // highlight motion only
  // The end faces of each run of crossings (where the curve starts, ends or
  // leaves the mesh): a face between two crossed edges has both constrained,
  // which fixes its normal, but an end face has one only, and its normal
  // (half of the end crossing's edge normal) would be left to the
  // smoothness energy. Its edge from the third vertex to v0 gets the
  // crossing's rotation too, so the shading is on target up to the ends.
  std::vector<EndEdgeTarget> end_edges;
  // +1 or -1: the direction of rotation about t shared by the whole stroke
  // (after flip_slope); 0 if every angle is 0.
  int rotation_sign = 0;
  // A darkening stroke is terminated at a highlight (§2.5.3): the crossings
  // kept are those between arc lengths started_at and terminated_at of the
  // base curve. started_past_highlight: the stroke started on a highlight
  // and begins past it; terminated_at_highlight: it was cut before one.
  bool started_past_highlight = false;
  double started_at = 0.0;
  bool terminated_at_highlight = false;
  double terminated_at = 0.0;
  // The trace's: the stroke was clipped at a silhouette at this arc length.
  bool clipped_at_silhouette = false;
  double clipped_at = 0.0;
};

struct TargetOptions {
  HighlightOptions highlights;
  // Split a darkening stroke where its preferred rotation, averaged over
  // a stroke width, exceeds the opposite one by more than this
  // (radians) after favouring it: the direction jump of §2.5.3.
  double direction_jump = 0.35;
};

// Minimal rotation taking unit vector from to unit vector to (about
// from x to; the identity if equal; about any axis perpendicular to from if
// opposite).
Eigen::Matrix3d minimal_rotation(const Eigen::Vector3d& from, const Eigen::Vector3d& to);

// The minimal |alpha| in each direction with rho(cos a n0 + sin a b) = I,
// b = t x n0 (eq. 2.2): plus in (0, pi], minus in [-pi, 0). Where I is not
// reached in a direction, that entry is the angle whose intensity is closest
// to I, and reached_* is false. Exposed for tests.
struct RotationRoots {
  double plus = 0.0, minus = 0.0;
  bool reached_plus = false, reached_minus = false;
};
RotationRoots rotation_roots(const ShadingModel& shading, const Eigen::Vector3d& n0, const Eigen::Vector3d& b,
                             const Eigen::Vector3d& to_eye, double target);

// Per-crossing targets for a stroke of the given kind (§2.5.2, §2.5.3).
//   kShading:  I_trg from I_0 by the blend mode; alpha is the minimal
//              rotation reaching it, in one direction for the whole stroke
//              (the direction with the smaller total |alpha|, reversed by
//              flip_slope). A darkening stroke is terminated where it
//              passes a highlight: where its preferred direction of
//              rotation jumps (by more than direction_jump), half a width
//              before and after, and within the core of a point highlight.
//              The first part left that is at least as long as the stroke
//              is wide is kept, else the longest (StrokeError
//              kStartsOnHighlight if nothing is left). With or without
//              gloss: the brightest diffuse point is a local maximum of
//              rho, a highlight in the thesis' sense.
//   kSilhouette: n(alpha) perpendicular to the view direction.
//   kHighlightMotion: the stroke moves the highlight under its start: the
//              one whose peak is nearest in the image among those within
//              w/2 + core_radius of it (else kNotOnHighlight). With x_old
//              its peak and x_new the
//              last curve point on the surface: x_new's target keeps its
//              image position at x_old's depth and gets the brightest
//              normal; x_old's target keeps its image position at x_new's
//              depth with normal perpendicular to x_new^trg - x_old^trg;
//              crossed edges interpolate the two rotations (slerp by arc
//              length).
// highlights is find_highlights() of the same mesh (may be empty for
// silhouette strokes).
StrokeTargets stroke_targets(const Eigen::Ref<const geometry::Vertices>& V,
                             const Eigen::Ref<const geometry::Faces>& F, const StrokeTrace& trace,
                             const Camera& camera, const ShadingModel& shading,
                             const StrokeAttributes& attributes, const std::vector<Highlight>& highlights,
                             const TargetOptions& options = {});

}  // namespace depict::shading
