// Cross-section curves of generalized cylinders (thesis ch.3 §3.4.1,
// "Cross-section shape adjustment mode").
//
// A cross-section lives in its own 2D frame: x along the symmetry director
// d(t), y along d_perp(t) = T(t) x d(t) (T the spine tangent), the origin
// on the spine. A normalised cross-section is a closed polygon
// (#P by 2, the last point NOT repeated), counter-clockwise, whose area
// centroid is the origin, whose farthest point is at distance exactly 1
// (it fits inside the unit circle), and which is star-shaped about the
// origin: every ray from the origin leaves it exactly once. Star-shapedness
// is what lets the surface generator (surface.h) send one integral curve
// per direction.
#pragma once

#include <Eigen/Core>

#include "depict/annotate/types.h"

namespace depict::annotate {

struct CrossSection {
  Points2 points;  // normalised as above; see normalize_cross_section
};

// Normalises a drawn closed curve (#P by 2, any units, any orientation, the
// closing point may or may not repeat the first): translates its area
// centroid to the origin, orients it counter-clockwise, scales its
// farthest point to radius 1. Throws AnnotateError:
//   kInvalidArgument  fewer than 3 distinct points, a non-finite entry, or
//                     zero area;
//   kNotStarShaped    the polar angle about the centroid does not increase
//                     strictly around the curve (a ray from the centroid
//                     would cross it more than once).
CrossSection normalize_cross_section(const Points2& drawn);

// The palette of common cross-sections, all normalised.
enum class CrossSectionShape {
  kCircle,    // the default (§3.4.1)
  kEllipse,   // 2:1, long axis along the director (x)
  kSquare,    // axis-aligned, corners at radius 1
  kTriangle,  // equilateral, one corner on +y
  kHalfDisk,  // flat side facing -y
};

// Polygon of `points` vertices (>= 3, throws kInvalidArgument otherwise)
// approximating the shape; polygonal shapes get their corners exactly and
// the remaining vertices spread along their sides.
CrossSection palette_cross_section(CrossSectionShape shape, int points = 64);

// Throws AnnotateError unless `section` is normalised as described above
// (kInvalidArgument for size, finiteness, orientation, centroid or radius
// off by more than 1e-6, kNotStarShaped).
void validate_cross_section(const CrossSection& section);

// Radius of the section along the directions at angles 2 pi j / segments,
// j = 0 .. segments - 1, measured counter-clockwise from +x (the director):
// the distance from the origin to where that ray leaves the polygon.
// `segments` >= 3 (throws kInvalidArgument otherwise). The section is
// assumed valid (see validate_cross_section).
Eigen::VectorXd cross_section_radii(const CrossSection& section, int segments);

}  // namespace depict::annotate
