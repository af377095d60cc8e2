// Generalized cylinders (thesis ch.3 §3.4.1 and §3.5.1): the user-facing
// specification edited by handles, its solve into per-sample 3D data, and
// the handle operations (scale drag, tilt, peeling, over-sketch).
//
// Parameter. Handles sit at t in [0, 1], the normalised 2D arc length of
// the spine (polyline.h); the 3D spine gets its samples at the same t.
//
// Frame at a spine sample (§3.5.1, fig. 3.19). T is the unit 3D tangent.
// n = normalize(z x T) is the unit vector of the image plane perpendicular
// to the spine (the 2D left normal): tilting rotates the cross-section
// about n. The symmetry director d is n rotated by the director angle phi
// about T, d = cos(phi) n + sin(phi) (T x n), so phi = 0 keeps d parallel
// to the image plane (the default) and phi = pi/2 points it toward the
// viewer. d_perp = T x d. A cross-section point (a1, a2) (cross_section.h)
// sits at a1 d + a2 d_perp times the scale.
//
// Tilt. The tilt of a cross-section is the angle between its plane and
// the plane perpendicular to the image through n, i.e. the slope of the
// spine in depth: dz/ds = tan(tilt), s the 2D arc length. tilt > 0 lifts the
// spine toward the viewer as t grows. A tilted circular cross-section of
// scale r projects to an ellipse with semi-axes r along n and r |sin(tilt)|
// along the 2D tangent; its front half (toward the viewer) bulges to the
// side of -sin(tilt) times the 2D tangent.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "depict/annotate/cross_section.h"
#include "depict/annotate/types.h"
#include "depict/annotate/view.h"

namespace depict::annotate {

struct ScaleHandle {
  double t = 0.0;
  double scale = 0.0;  // cross-section scale (radius of the unit circle), world units, > 0
};

struct TiltHandle {
  double t = 0.0;
  double angle = 0.0;  // radians, |angle| < pi/2
};

struct DirectorHandle {
  double t = 0.0;
  double angle = 0.0;  // phi, radians
};

struct SectionKey {
  double t = 0.0;
  CrossSection shape;  // normalised (cross_section.h)
};

// What the user edits. Plain data; the add-on stores it in the .blend.
struct CylinderSpec {
  Points2 spine;                             // #S by 2 world xy, #S >= 3; #S is the sample count
  std::vector<ScaleHandle> scale_handles;    // >= 1
  std::vector<TiltHandle> tilt_handles;      // >= 1
  std::vector<DirectorHandle> director_handles;  // >= 0; none means phi = 0
  std::vector<SectionKey> sections;          // >= 0; none means circular
  // End-cap protrusion at t = 0 and t = 1, as a multiple of the scale at
  // that end: 1 is the default hemispherical cap, 0 a flat cap. >= 0.
  double cap_start = 1.0;
  double cap_end = 1.0;
  // Translation along z of the whole primitive (connections, §3.5.2).
  double depth = 0.0;
};

struct CylinderOptions {
  int spine_samples = 48;                // samples of the resampled spine, >= 3
  double default_scale_fraction = 0.05;  // §3.4.1: scale 5% of the view width
  double min_stroke_length_px = 10.0;    // shorter strokes are rejected (kStrokeTooShort)
  int smoothing_iterations = 3;          // umbrella passes on the raw stroke (polyline.h)
};

// A new cylinder from a free-form spine stroke in pixels (#P by 2), with the
// §3.4.1 defaults: circular cross-section, director parallel to the image
// plane (one director handle at t = 0.5, phi = 0), no tilt (tilt handles
// at t = 0 and 1), scale default_scale_fraction of the view width (scale
// handles at t = 0 and 1), hemispherical caps, depth 0.
// The stroke is cleaned (points closer than half a pixel dropped),
// smoothed and resampled uniformly to spine_samples points. Throws
// AnnotateError:
//   kInvalidArgument       invalid view or options, non-finite stroke;
//   kStrokeTooShort        fewer than 2 distinct points or shorter than
//                          min_stroke_length_px pixels;
//   kSelfIntersectingSpine the resampled spine crosses itself.
CylinderSpec cylinder_from_stroke(const Points2& stroke_px, const View& view,
                                  const CylinderOptions& options = {});

// Throws AnnotateError unless spec is well formed: kInvalidArgument for a
// spine with < 3 points or a non-finite entry, no scale or no tilt handle,
// a handle t outside [0, 1] or non-finite, two handles of one type closer
// than 1e-9 in t, scale <= 0, |tilt| >= pi/2, a cap protrusion < 0, a
// section that is not normalised (or kNotStarShaped);
// kStrokeTooShort for a spine of zero length; kSelfIntersectingSpine.
void validate_cylinder(const CylinderSpec& spec);

// Per-sample 3D description, what the surface generator consumes (§3.5.1:
// gamma(t), s(t), d(t), alpha_t).
struct GeneralizedCylinder {
  Vertices spine;         // #S by 3: the 2D spine with its solved z (plus depth)
  Eigen::VectorXd t;      // #S normalised 2D arc length of each sample
  Eigen::VectorXd scale;  // #S, s(t) > 0
  Eigen::VectorXd tilt;   // #S, atan(dz/ds) at each sample
  Eigen::VectorXd director_angle;  // #S, phi(t)
  Vertices tangent;       // #S by 3 unit T
  Vertices director;      // #S by 3 unit d, perpendicular to T
  Vertices binormal;      // #S by 3 unit d_perp = T x d
  std::vector<SectionKey> sections;  // sorted by t; empty = circular
  double cap_start = 0.0;  // end-cap protrusions e_0, e_1 in world units
  double cap_end = 0.0;
};

// Solves the spec (§3.5.1). Throws what validate_cylinder throws.
//   z: minimises the discrete integral of (d^2 z / ds^2)^2 along the 2D
//      spine subject to the tangent constraints dz/ds = tan(angle) at every
//      tilt handle (hard, via a KKT system), and mean z = 0; then depth is
//      added. With all tilts 0 the spine stays in the plane z = depth.
//      The sample derivative is the central difference (one-sided at the
//      ends); a handle constrains the derivative at its nearest sample
//      (handles sharing a sample are averaged), so the cross-section there
//      has exactly the handle's tilt.
//   s(t), phi(t): monotone piecewise-cubic Hermite interpolation of the
//      handle values in t (Fritsch-Carlson), constant beyond the first and
//      last handle; so s stays within the handle values (positive).
//   T = normalize(2D unit tangent, dz/ds); so tilt(t) = atan(dz/ds) exactly
//      and equals the handle angle at the handle's sample.
//   alpha_t: the section keys, blended between neighbouring keys with
//      smoothstep weights in t (cross-section radii, see surface.h).
GeneralizedCylinder solve_cylinder(const CylinderSpec& spec);

// Throws AnnotateError(kInvalidArgument) unless gc has the shape
// solve_cylinder gives it: >= 2 samples, every per-sample array #S long and
// finite, t non-decreasing in [0, 1], scale > 0, unit tangents and
// directors, finite cap protrusions >= 0 and valid sections. Every function
// below taking a GeneralizedCylinder checks it first (O(#S)), so a cylinder
// edited from Python never yields NaN.
void validate_solved_cylinder(const GeneralizedCylinder& gc);

// Interpolated s(t) and phi(t) of the spec, as solve_cylinder computes them.
// Throws AnnotateError(kInvalidArgument) for a non-finite t or handle value.
double cylinder_scale_at(const CylinderSpec& spec, double t);
double cylinder_director_angle_at(const CylinderSpec& spec, double t);

// Solved values at any t in [0, 1] (linear interpolation of the samples).
double cylinder_tilt_at(const GeneralizedCylinder& gc, double t);
Eigen::Vector3d cylinder_spine_point(const GeneralizedCylinder& gc, double t);

// Length of the 3D spine polyline (what same-length annotations equalise).
double cylinder_spine_length(const GeneralizedCylinder& gc);

// Cross-section radii at sample i for `segments` directions (surface.h).
Eigen::VectorXd cylinder_section_radii(const GeneralizedCylinder& gc, int sample, int segments);

// The cross-section curve at t (nearest sample frame), n points in 3D:
// spine + scale * r(theta) (cos theta d + sin theta d_perp), and its 2D
// projection (what the tilt handle shows). n >= 3.
Vertices cross_section_curve(const GeneralizedCylinder& gc, double t, int n);
Points2 cross_section_projection(const GeneralizedCylinder& gc, double t, int n);

// Symmetry sheet (§3.4.1): the ruled surface of the director lines
// gamma(t) + lambda d(t). closest_point_on_sheet finds (t, lambda)
// minimising |gamma(t) + lambda d(t) - p| with gamma and d interpolated
// linearly between samples (d renormalised), and returns the point and the
// unit normal of the sheet's tangent plane there, d x (gamma' + lambda d').
struct SheetPoint {
  Plane tangent_plane;  // point on the sheet, unit normal
  double t = 0.0;
  double lambda = 0.0;
};
SheetPoint closest_point_on_sheet(const GeneralizedCylinder& gc, const Eigen::Vector3d& p);

// ---- Handle operations. Each returns the edited spec and leaves the input
// unchanged. Call them with the spec as it was when the drag started and
// the current mouse position, so a drag never accumulates drift.

// Cross-section scale handle (§3.4.1, fig. 3.7). side = +1 drags the
// silhouette point on the n side of the spine, -1 the other one. The
// silhouette half-widths at the handle are scale * w+ and scale * w- (the
// cross-section's extents along +-n). Asymmetric: the opposite silhouette
// point stays fixed, the new scale makes the dragged point reach the mouse
// (its projection on the n line), and the spine sample nearest the handle
// moves to the new centre; the rest of the spine follows by Laplacian curve
// editing (curve_editing.h) with the samples of the other scale handles
// fixed (the far spine end if there is none), then is resampled uniformly.
// Symmetric: the spine stays, both silhouette points move. The scale is
// clamped to >= 1e-3 of the spine's 2D length. Throws
// AnnotateError(kInvalidArgument) for a bad handle index or side, a
// non-finite mouse, and what validate_cylinder throws.
CylinderSpec drag_scale_handle(const CylinderSpec& spec, int handle, int side,
                               const Eigen::Vector2d& mouse, bool symmetric);

// Tilt handle: the angle that makes the front-most point of the circular
// cross-section at t project onto the mouse's component along the 2D
// tangent, angle = asin(-(mouse - centre) . tangent2 / (scale * w)), with
// w the section's extent along n, clamped to |angle| <= max_angle
// (< pi/2). The add-on stores it in the tilt handle.
double tilt_from_drag(const GeneralizedCylinder& gc, double t, const Eigen::Vector2d& mouse,
                      double max_angle = 1.4);

// End-cap handle (§3.4.1, fig. 3.11): the protrusion, as a multiple of the
// end scale, that puts the cap tip's projection at the mouse's distance
// beyond the spine end along the projected end tangent; >= 0. end = 0 for
// t = 0, 1 for t = 1.
double cap_protrusion_from_drag(const GeneralizedCylinder& gc, int end, const Eigen::Vector2d& mouse);

// Spine peeling (§3.4.1, fig. 3.10): the sample nearest grab_t is dragged
// to `target`. The region of influence grows with the drag, as if peeling
// the spine off the page: samples farther (in 2D arc length) from the
// grabbed one than max(2 sample spacings, peel_rate * |target - grabbed|)
// stay fixed; the others follow by Laplacian curve editing. If the region
// covers the whole spine it translates. Throws kInvalidArgument for
// non-finite input or peel_rate <= 0, kSelfIntersectingSpine if the result
// crosses itself.
CylinderSpec peel_spine(const CylinderSpec& spec, double grab_t, const Eigen::Vector2d& target,
                        double peel_rate = 1.0);

// Over-sketch (§3.4.1, fig. 3.10) with a stroke in world units. A stroke
// end is "on the spine" if within snap_distance of it. Both ends on the
// spine: the part between their closest points is replaced. Only the
// start on the spine: the spine is cut there and continued by the stroke,
// keeping the part the stroke turns away from (the stroke's initial
// direction against the spine tangent decides). Only the end: likewise,
// mirrored. Neither: the stroke replaces the whole spine. Handles keep
// their t. The result is resampled to the spec's sample count. Throws
// kStrokeTooShort, kSelfIntersectingSpine, kInvalidArgument.
CylinderSpec oversketch_spine(const CylinderSpec& spec, const Points2& stroke, double snap_distance);

// Handle bookkeeping that keeps at least one handle of each type. add_*
// inserts a handle at t, in t order (after any handle at the same t), with
// the current interpolated value (scale: s(t),
// tilt: the solved tilt, director: phi(t)); remove_* throws
// AnnotateError(kLastHandle) when removing the last handle of its type and
// kInvalidArgument for a bad index. All six throw what validate_cylinder
// throws for the spec they are given.
CylinderSpec add_scale_handle(const CylinderSpec& spec, double t);
CylinderSpec add_tilt_handle(const CylinderSpec& spec, double t);
CylinderSpec add_director_handle(const CylinderSpec& spec, double t);
CylinderSpec remove_scale_handle(const CylinderSpec& spec, int index);
CylinderSpec remove_tilt_handle(const CylinderSpec& spec, int index);
CylinderSpec remove_director_handle(const CylinderSpec& spec, int index);

}  // namespace depict::annotate
