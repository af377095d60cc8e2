// Errors of the texture placement core (thesis ch.1).
//
// Every function and method of depict::texture either succeeds or throws
// TextureError and leaves its object exactly as it was (strong guarantee).
// TextureError is a std::invalid_argument, so the bindings raise it as a
// Python ValueError; kind() tells callers (the add-on) which message to show.
#pragma once

#include <stdexcept>
#include <string>

namespace depict::texture {

class TextureError : public std::invalid_argument {
 public:
  enum class Kind {
    kInvalidArgument,          // shape, range or non-finite input
    kPickOutsidePatch,         // a surface point on a face that is not in the texture's patch
    kNotADisk,                 // the patch has holes or handles (or is closed)
    kConstraintInsideGlue,     // all three corners of the constraint's face are glued
    kConstraintOnBoundary,     // all three corners are on the fixed patch boundary (or glued)
    kDuplicateConstraint,      // same surface point and same texture point as a constraint
    kContradictoryConstraint,  // same surface point, different texture point
    kTooManyConstraints,       // the constraints are linearly dependent: singular Schur complement
    kUnknownId,                // no constraint / glue with that id
    kLiveConstraints,          // make_plastic() while a live constraint is held
    kFoldedTexture,            // make_plastic() on flipped or degenerate texture triangles
  };

  TextureError(Kind kind, const std::string& message) : std::invalid_argument(message), kind_(kind) {}

  Kind kind() const noexcept { return kind_; }

 private:
  Kind kind_;
};

// "invalid_argument", "pick_outside_patch", ... (stable names for the Python side).
const char* to_string(TextureError::Kind kind);

}  // namespace depict::texture
