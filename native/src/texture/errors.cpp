#include "depict/texture/errors.h"

namespace depict::texture {

const char* to_string(TextureError::Kind kind) {
  using K = TextureError::Kind;
  switch (kind) {
    case K::kInvalidArgument: return "invalid_argument";
    case K::kPickOutsidePatch: return "pick_outside_patch";
    case K::kNotADisk: return "not_a_disk";
    case K::kConstraintInsideGlue: return "constraint_inside_glue";
    case K::kConstraintOnBoundary: return "constraint_on_boundary";
    case K::kDuplicateConstraint: return "duplicate_constraint";
    case K::kContradictoryConstraint: return "contradictory_constraint";
    case K::kTooManyConstraints: return "too_many_constraints";
    case K::kUnknownId: return "unknown_id";
    case K::kLiveConstraints: return "live_constraints";
    case K::kFoldedTexture: return "folded_texture";
  }
  return "unknown";
}

}  // namespace depict::texture
