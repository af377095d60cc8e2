#include "depict/annotate/types.h"

namespace depict::annotate {

const char* to_string(AnnotateError::Kind kind) {
  using K = AnnotateError::Kind;
  switch (kind) {
    case K::kInvalidArgument: return "invalid_argument";
    case K::kStrokeTooShort: return "stroke_too_short";
    case K::kSelfIntersectingSpine: return "self_intersecting_spine";
    case K::kDegenerateEllipse: return "degenerate_ellipse";
    case K::kNotStarShaped: return "not_star_shaped";
    case K::kLastHandle: return "last_handle";
    case K::kDuplicatePrimitiveId: return "duplicate_primitive_id";
    case K::kMissingPrimitive: return "missing_primitive";
    case K::kCyclicConnections: return "cyclic_connections";
    case K::kConnectionOutsideOverlap: return "connection_outside_overlap";
  }
  return "unknown";
}

}  // namespace depict::annotate
