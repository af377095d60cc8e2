// Ellipsoids (thesis ch.3 §3.4.1 and §3.5.1): a 2D ellipse fitted to a
// stroke, and the ellipsoid it implies with the out-of-image-plane tilt of
// its circular cross-section.
//
// Geometry (§3.5.1). Let the 2D ellipse have centre c, semi-axes a >= b
// and major direction u (unit, in the image plane), and let v = z x u.
// The circular cross-section of radius b is tilted by `tilt` about v, so
// its plane's normal is N = cos(tilt) u + sin(tilt) z. The ellipsoid is a
// spheroid: two equal short semi-axes b spanning that plane (along v and
// N x v) and the long semi-axis A along N, with A chosen so that the
// silhouette projects onto the 2D ellipse exactly:
//
//   A^2 cos^2(tilt) + b^2 sin^2(tilt) = a^2.
//
// Its symmetry plane passes through the centre with normal N, so it is
// tied to the tilt handle.
#pragma once

#include <Eigen/Core>

#include "depict/annotate/surface.h"
#include "depict/annotate/types.h"
#include "depict/annotate/view.h"

namespace depict::annotate {

struct Ellipse2 {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double major = 1.0;  // semi-axis a > 0
  double minor = 1.0;  // semi-axis b, 0 < b <= a
  double angle = 0.0;  // direction of the major axis, radians from +x, in (-pi/2, pi/2]
};

// Least-squares 2D ellipse through #P >= 5 stroke points: the
// ellipse-specific direct fit (minimise the algebraic distance sum
// (a x^2 + b xy + c y^2 + d x + e y + f)^2 subject to 4ac - b^2 = 1, a
// generalised eigenproblem, after Fitzgibbon, Pilu and Fisher 1999) on
// points centred and scaled to unit spread for conditioning. Throws
// AnnotateError:
//   kInvalidArgument   a non-finite entry;
//   kDegenerateEllipse fewer than 5 distinct points, (nearly) collinear
//                      points, no real ellipse solution, minor / major
//                      < 1e-3, or a major axis over 20 times the stroke's
//                      bounding-box diagonal (a nearly straight arc).
Ellipse2 fit_ellipse(const Points2& points);

// n points on the ellipse, counter-clockwise from the +major end; n >= 3.
// Throws AnnotateError(kInvalidArgument) for a non-finite ellipse or one
// without 0 < minor <= major.
Points2 ellipse_points(const Ellipse2& ellipse, int n);

// What the user edits. The two shorter axes are equal by construction.
// Which plane through the centre is an ellipsoid's symmetry sheet. The
// thesis's (§3.4.1) is perpendicular to the long axis N, tied to the tilt
// handle; a character's head or body is symmetric left to right instead,
// across the plane through N and the view direction (normal v, in the image
// plane, perpendicular to the 2D major axis).
enum class EllipsoidSheet { kPerpendicularToLongAxis, kThroughLongAxis };

struct EllipsoidSpec {
  Ellipse2 ellipse;    // world units
  double tilt = 0.0;   // radians, |tilt| < pi/2; > 0 lifts the +major end toward the viewer
  double depth = 0.0;  // z of the centre
  EllipsoidSheet sheet = EllipsoidSheet::kPerpendicularToLongAxis;
};

// A new ellipsoid from a stroke in pixels: the fit, converted to world
// units, tilt 0, depth 0. Throws what fit_ellipse throws and
// kStrokeTooShort for a stroke shorter than min_stroke_length_px pixels.
EllipsoidSpec ellipsoid_from_stroke(const Points2& stroke_px, const View& view,
                                    double min_stroke_length_px = 10.0);

// Throws AnnotateError(kInvalidArgument) unless the spec is finite with
// 0 < minor <= major and |tilt| < pi/2.
void validate_ellipsoid(const EllipsoidSpec& spec);

struct Ellipsoid {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  // Columns: N (long axis), v, N x v; orthonormal, right-handed.
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
  Eigen::Vector3d radii = Eigen::Vector3d::Ones();  // (A, b, b)
  EllipsoidSheet sheet = EllipsoidSheet::kPerpendicularToLongAxis;
};

// The spheroid above. Throws what validate_ellipsoid throws.
Ellipsoid solve_ellipsoid(const EllipsoidSpec& spec);

// Throws AnnotateError(kInvalidArgument) unless the ellipsoid is what
// solve_ellipsoid returns: finite, radii > 0, orthonormal axes (1e-6). Every
// function below taking an Ellipsoid checks it first.
void validate_solved_ellipsoid(const Ellipsoid& ellipsoid);

// Symmetry plane: through the centre, normal N (kPerpendicularToLongAxis)
// or v (kThroughLongAxis).
Plane ellipsoid_symmetry_plane(const Ellipsoid& ellipsoid);

// Length of the long axis, 2 A (what same-length annotations equalise).
double ellipsoid_length(const Ellipsoid& ellipsoid);

// The 2D major semi-axis that gives a long semi-axis `long_radius` at the
// spec's tilt and minor axis: sqrt(A^2 cos^2 + b^2 sin^2). Same-length
// scales the 2D ellipse axis through it (§3.5.2).
double major_for_long_radius(const EllipsoidSpec& spec, double long_radius);

// Closed, oriented, genus-0 mesh: options.ellipsoid_rings latitude bands
// between the two poles on the long axis, options.segments meridians
// (circular cross-sections perpendicular to N are its rings). Vertex 0 is
// the -N pole, the last vertex the +N pole. Throws kInvalidArgument for
// invalid options.
PrimitiveMesh ellipsoid_surface(const Ellipsoid& ellipsoid, const SurfaceOptions& options = {});

// The tilted circular cross-section through the centre (radius b in the
// plane with normal N), n points in 3D, and its 2D projection (an ellipse
// with semi-axes b along v and b |sin(tilt)| along u), what the tilt handle
// shows.
Vertices ellipsoid_cross_section(const Ellipsoid& ellipsoid, int n);

}  // namespace depict::annotate
