// Array types and the error type of the structured-annotation core (thesis
// ch.3).
//
// Coordinates. The image plane is the world xy plane, x right, y up; z is
// depth and points TOWARD the viewer, so of two surface points above the
// same image point the front one has the larger z. The view is
// orthographic along -z (view.h converts pixels to world units).
//
// Every function of depict::annotate either succeeds or throws
// AnnotateError and leaves its inputs untouched (they are taken by const
// reference and results are returned by value). AnnotateError is a
// std::invalid_argument, so the bindings raise it as a Python ValueError;
// kind() tells the add-on which message to show.
#pragma once

#include <stdexcept>
#include <string>

#include <Eigen/Core>

#include "depict/geometry/types.h"

namespace depict::annotate {

using geometry::Faces;
using geometry::Vertices;

// 2D points, one per row (n by 2, float64, row-major like Vertices).
using Points2 = Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>;

class AnnotateError : public std::invalid_argument {
 public:
  enum class Kind {
    kInvalidArgument,         // shape, range or non-finite input
    kStrokeTooShort,          // fewer than 2 distinct points, or shorter than the minimum length
    kSelfIntersectingSpine,   // the 2D spine crosses itself
    kDegenerateEllipse,       // no well-defined ellipse fits the stroke
    kNotStarShaped,           // a cross-section curve is not star-shaped about its centroid
    kLastHandle,              // removing the only handle of its type
    kDuplicatePrimitiveId,    // two primitives share an id
    kMissingPrimitive,        // an annotation refers to an id that no primitive has
    kCyclicConnections,       // the connection graph has a cycle (or a self-connection)
    kConnectionOutsideOverlap,  // a connection curve never covers both primitives' surfaces
  };

  AnnotateError(Kind kind, const std::string& message)
      : std::invalid_argument(message), kind_(kind) {}

  Kind kind() const noexcept { return kind_; }

 private:
  Kind kind_;
};

// Coordinates, lengths and scales (pixels or world units) are refused
// (kInvalidArgument) past this magnitude, far beyond any drawing, so that
// no square or product of a few of them overflows: huge input never comes
// back as inf or NaN. The bindings bound their arrays the same way.
inline constexpr double kMaxMagnitude = 1e12;

// "invalid_argument", "stroke_too_short", ... (stable names for the Python side).
const char* to_string(AnnotateError::Kind kind);

// A plane through `point` with unit `normal`: tangent planes of symmetry
// sheets, mirror and alignment planes.
struct Plane {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
};

// Throws AnnotateError(kInvalidArgument) unless point and normal are finite
// and |normal| = 1 within 1e-6.
void validate_plane(const Plane& plane);

// Mirror image of each row of X (#X by 3) across the plane:
// x - 2 ((x - point) . normal) normal. Throws what validate_plane throws,
// and AnnotateError(kInvalidArgument) for a non-finite row of X.
Vertices reflect_across(const Vertices& X, const Plane& plane);
Eigen::Vector3d reflect_across(const Eigen::Vector3d& x, const Plane& plane);

}  // namespace depict::annotate
