// Open 2D polylines: the spine strokes of generalized cylinders (thesis
// ch.3 §3.4.1). P is #P by 2 (world or pixel units, the functions do not
// care). "t" is the normalised arc-length parameter: t = 0 at the first
// point, t = 1 at the last, t proportional to the length walked in between.
//
// Unless stated otherwise every function throws AnnotateError
// (kInvalidArgument) for a non-finite entry, and (kStrokeTooShort) when P
// has fewer than 2 points or zero length.
#pragma once

#include <Eigen/Core>

#include "depict/annotate/types.h"

namespace depict::annotate {

// Total length, sum of |P_{i+1} - P_i|. 0 for fewer than 2 points. Throws
// AnnotateError(kInvalidArgument) for a non-finite point.
double polyline_length(const Points2& P);

// #P vector of normalised arc-length parameters, 0 first, 1 last,
// non-decreasing. Repeated points get equal parameters.
Eigen::VectorXd arc_length_parameters(const Points2& P);

// P without the points that lie within min_distance of the previously kept
// point (the last point is always kept, replacing the kept point before it
// if the two are too close). Use it to clean raw strokes: mouse events
// often repeat a position. Throws only for a non-finite entry or a
// negative min_distance; may return fewer than 2 points.
Points2 remove_close_points(const Points2& P, double min_distance);

// n points, uniformly spaced in arc length along P, the first and last
// equal to P's. Throws kInvalidArgument unless n >= 2.
Points2 resample_polyline(const Points2& P, int n);

// `iterations` passes of the umbrella smoothing p_i <- (p_{i-1} + 2 p_i +
// p_{i+1}) / 4 on the interior points; both endpoints stay put. Removes the
// jitter of hand-drawn strokes before resampling. Throws kInvalidArgument
// for iterations < 0.
Points2 smooth_polyline(const Points2& P, int iterations);

// Point and unit tangent (direction of increasing t) at parameter t,
// clamped to [0, 1]. The tangent at a vertex is that of the segment that
// starts there (of the last segment at t = 1).
Eigen::Vector2d polyline_point(const Points2& P, double t);
Eigen::Vector2d polyline_tangent(const Points2& P, double t);

// Point of P nearest to q.
struct PolylinePoint {
  double t = 0.0;                                   // normalised arc length
  Eigen::Vector2d point = Eigen::Vector2d::Zero();  // on P
  double distance = 0.0;                            // |point - q|
  int segment = 0;                                  // point is on segment [segment, segment + 1]
};
PolylinePoint closest_point_on_polyline(const Points2& P, const Eigen::Vector2d& q);

// Smallest distance between q and any point of P (no throw for < 2 points:
// the distance to the single point, or +inf for none).
double distance_to_polyline(const Points2& P, const Eigen::Vector2d& q);

// True if two segments of P that are not neighbours intersect or touch
// (closed segments), or neighbours overlap (the stroke folds back on
// itself). A closed loop (last point on the first segment) counts as an
// intersection. O(#P^2) with bounding-box rejection, fine for strokes.
bool polyline_self_intersects(const Points2& P);

}  // namespace depict::annotate
