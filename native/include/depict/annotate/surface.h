// Surfaces of generalized cylinders (thesis ch.3 §3.5.1): cross-sections
// offset along integral curves of a smoothed distance field (after Peng,
// Kristjansson and Zorin 2004), tangent-continuous end-caps with the
// thesis's cubic Bezier profile, and the 2D outline the interaction view
// shows.
//
// Mesh layout of cylinder_surface(gc, options), with S = #samples,
// M = options.segments, K = options.cap_rings:
//   rows [0, S M)                body: ring i (sample i), vertex k at
//                                angle theta_k = 2 pi k / M from d toward
//                                d_perp, row i M + k;
//   rows [S M, S M + K M)        start cap, ring j = 1..K outward, row
//                                S M + (j - 1) M + k;
//   rows [S M + K M, S M + 2 K M) end cap, likewise;
//   row S M + 2 K M              start tip, row S M + 2 K M + 1 end tip.
// Faces are counter-clockwise seen from outside. The mesh is a closed,
// oriented 2-manifold of genus 0 (watertight, no boundary) whenever the
// spine is valid (cylinder.h).
#pragma once

#include <vector>

#include <Eigen/Core>

#include "depict/annotate/cylinder.h"
#include "depict/annotate/types.h"
#include "depict/common/cancellation.h"

namespace depict::annotate {

// Mesh resolution and field parameters. The defaults are the "default
// resolution" of docs/performance.md.
struct SurfaceOptions {
  int segments = 24;   // vertices per cross-section ring, >= 3
  int cap_rings = 6;   // rings per end-cap between the end ring and the tip, >= 1
  int ellipsoid_rings = 16;  // latitude bands of an ellipsoid, >= 2
  // Smoothed distance field (see SmoothedDistanceField).
  int field_exponent = 4;          // k >= 1
  double field_radius_factor = 2.0;  // support R = factor * largest cross-section radius, > 1
  // Adaptive integration: a step is accepted when the field direction
  // turns by less than this (radians) over each half of it; a third of it
  // where the coherence is below slow_coherence + 0.2 (two branches of the
  // spine compete and curves from both sides come close).
  double turn_tolerance = 0.03;
  int max_steps = 64;  // per integral curve
  // Integral curves slow down, then stop, where the field's coherence (see
  // SmoothedDistanceField::direction) is low: there two branches of the
  // spine pull in opposite directions (parallel arms closer than two
  // scales, the middle of a hairpin turn) and the curves from both would
  // meet. The curve follows speed(c) grad f / |grad f| with speed 1 for
  // c >= slow_coherence, 0 for c <= stop_coherence and a smoothstep in
  // between; that field is continuous, so curves still never cross and
  // the surface is compressed instead of folding. A single straight branch
  // has coherence about 0.9 (k = 4), two branches meeting at a right angle
  // about 0.6 on their bisector. 0 <= stop_coherence < slow_coherence <= 1.
  double stop_coherence = 0.45;
  double slow_coherence = 0.6;
  // Threads that trace the rings' integral curves (each vertex is traced
  // on its own, so the mesh does not depend on it), >= 1.
  int threads = 2;
};

// Throws AnnotateError(kInvalidArgument) unless every field is in range.
void validate_surface_options(const SurfaceOptions& options);

// Smoothed distance to a 3D polyline (the spine, extended beyond both ends
// by straight segments of its end spacing, over a length R, so the field
// at the end rings is that of a continuing tube):
//
//   F(x) = sum_j l_j w(d_j(x) / R),   w(q) = q^-k (1 - q^2)^2 for q < 1, else 0,
//   f(x) = F(x)^(-1/k)  (up to a constant factor),
//
// d_j the distance to segment j and l_j its length. f is a smooth
// soft minimum of the segment distances: it behaves like the distance near
// one branch of the spine and blends the branches where two meet, so its
// integral curves bend instead of crossing (the surface does not pinch
// where the spine's curvature radius is below the cross-section scale).
// The support R bounds the work per query; R exceeds every offset, so the
// field is defined (F > 0) wherever the surface can reach.
//
// Evaluation cost: the segments are kept in chunks of kChunk consecutive
// ones with a bounding sphere each; a query skips every chunk whose sphere
// is farther than R (all its terms are exactly 0) and sums the others in
// segment order, so the result is that of the full sum, at the cost of the
// segments near the query only. The field is
// immutable after construction: queries from several threads are safe.
class SmoothedDistanceField {
 public:
  static constexpr int kChunk = 8;

  // spine is #S by 3 (S >= 2, distinct consecutive points); reach is the
  // largest distance any query will be from the spine (the largest
  // cross-section radius). The extensions continue the end chords over a
  // length R. Throws AnnotateError(kInvalidArgument).
  SmoothedDistanceField(const Vertices& spine, double reach, int exponent = 4,
                        double radius_factor = 2.0);

  // Same, with the extensions along the given outward unit directions
  // (the end tangents, so end-cap rings can start on them) and at least the
  // given lengths (the end-cap protrusions).
  SmoothedDistanceField(const Vertices& spine, double reach, int exponent, double radius_factor,
                        const Eigen::Vector3d& start_direction, double start_length,
                        const Eigen::Vector3d& end_direction, double end_length);

  double support_radius() const { return radius_; }

  // Unit direction of grad f at x (away from the spine). Returns false
  // where F = 0 or the gradient vanishes. If `coherence` is given it
  // receives |grad f| / sum_j |term_j| in [0, 1], the gradient's length
  // relative to the summed lengths of its per-segment terms: high where one
  // branch of the spine dominates, 0 where branches cancel (a stagnation
  // point).
  bool direction(const Eigen::Vector3d& x, Eigen::Vector3d& out, double* coherence = nullptr) const;

  // End point of the integral curve of grad f / |grad f| that leaves
  // `start` (a spine sample) along the unit vector `initial` (perpendicular
  // to the spine) and runs for arc length `length`. The first 10% is
  // straight along `initial` (the field is singular on the spine), the
  // rest is integrated with the explicit midpoint rule, the step length
  // adapted so the direction turns by less than options.turn_tolerance from
  // the step's start to its middle and from its middle to its end (so no
  // step jumps across the place where two branches of the spine meet), at
  // most options.max_steps steps. Where the coherence is low the curve is
  // slowed down by the speed factor of SurfaceOptions (so it may end
  // before running the whole `length`).
  Eigen::Vector3d trace(const Eigen::Vector3d& start, const Eigen::Vector3d& initial, double length,
                        const SurfaceOptions& options) const;

  // Segments of the extended polyline (the spine and both extensions).
  int num_segments() const { return segments_; }

  // Whether queries use the AVX2 kernel (x86-64 CPUs that have it, even
  // exponents up to 6). Its results are bit for bit the scalar kernel's.
  bool vectorized() const;
  // Use the scalar kernel from now on (to compare the two); call before
  // any query from other threads.
  void use_scalar_kernel() { scalar_kernel_ = true; }

 private:
  // Sums the gradient terms and their lengths; K is the exponent when it
  // is a compile-time constant (2, 4, 6), 0 for any other.
  template <int K>
  void accumulate(const Eigen::Vector3d& x, double& gx, double& gy, double& gz, double& total) const;

  // Segments as structure of arrays for the inner loop, padded to whole
  // chunks with zero-weight copies of the last segment: start a, direction
  // ab = b - a, 1 / |ab|^2 and the weight l_j.
  std::vector<double> ax_, ay_, az_, abx_, aby_, abz_, inv_len2_, weight_;
  // Per chunk: bounding sphere centre and radius of its segments.
  std::vector<double> chunk_x_, chunk_y_, chunk_z_, chunk_radius_;
  int segments_ = 0;
  double radius_ = 1.0;
  int exponent_ = 4;
  bool scalar_kernel_ = false;
};

// A triangle mesh with one part id per vertex.
struct PrimitiveMesh {
  Vertices V;  // #V by 3
  Faces F;     // #F by 3, counter-clockwise seen from outside
};

// The surface of a solved cylinder (layout above). Ring i: every vertex
// k is the end of the integral curve that leaves spine(i) along
// cos(theta_k) d_i + sin(theta_k) d_perp_i for length scale_i * r_ik (r the
// blended cross-section radii). End-caps (§3.5.1): the end cross-section is
// swept along the outward end tangent T; at sweep distance x it is scaled
// by y(x) / s_0. Cap vertex k of the ring at x is the integral curve that
// leaves spine_end + x T (a point of the field's straight extension) along
// the end ring's direction k for length y(x) r_k: for an isolated tube
// this is exactly the sweep, and near another part of the spine the cap
// bends away instead of cutting through it. (x, y) is the cubic Bezier with
// control points
//   (0, s0), (e/2, s0 + s' e / 2), (e, (s0 + s' e) / 2), (e, 0),
// s0 the end scale, e the protrusion, s' the outward derivative of the
// scale with respect to 3D arc length (clamped to |s' e| <= s0 so the
// profile stays in y >= 0); cap ring j is at Bezier parameter j / (K + 1),
// the tip at parameter 1. With e = s0 and s' = 0 the cap is (nearly) a
// hemisphere. Throws AnnotateError(kInvalidArgument) for invalid options,
// and Cancelled (between rings) once `cancel` is cancelled.
PrimitiveMesh cylinder_surface(const GeneralizedCylinder& gc, const SurfaceOptions& options = {},
                               CancelToken* cancel = nullptr);

// The 2D outline of the cylinder as the interaction view draws it, a
// closed counter-clockwise polygon (last point not repeated): the spine
// samples offset by scale * w+ along n and scale * w- along -n (w+-, the
// cross-section's extents along +-n, see drag_scale_handle), joined at
// each end by the outer side of the convex hull of the projected end-cap
// rings (the tilted end ring projects to an ellipse, so the tilted cap's
// outline is the hull of ellipses). Exact for a straight spine with a
// circular section; for curved spines it is the usual offset curve.
Points2 cylinder_outline(const GeneralizedCylinder& gc, const SurfaceOptions& options = {});

// The intersection of the symmetry sheet with the surface (§3.4.1, shown in
// purple): the vertices of `mesh` (from cylinder_surface with the same
// options) that leave the spine along +d and along -d, as two open
// polylines from the start tip to the end tip. Empty when M is odd for
// the -d side (no vertex starts along -d).
std::vector<Vertices> symmetry_sheet_curves(const GeneralizedCylinder& gc, const PrimitiveMesh& mesh,
                                            const SurfaceOptions& options = {});

}  // namespace depict::annotate
