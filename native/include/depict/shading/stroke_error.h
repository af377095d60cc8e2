// The error every shading-stroke function throws when a stroke cannot be
// applied. The mesh is never modified when it is thrown; what() is a
// sentence meant for the user (the add-on shows it as is).
#pragma once

#include <stdexcept>
#include <string>

namespace depict::shading {

class StrokeError : public std::runtime_error {
 public:
  enum class Kind {
    kZeroLength,         // the base curve has (almost) no length
    kMissesMesh,         // no point of the stroke lies on the visible mesh
    kStartsOnHighlight,  // a darkening stroke lies on a highlight: nothing of it is left
    kNotOnHighlight,     // a highlight-motion stroke does not start on a highlight
    kMeshTooCoarse,      // the mesh cannot resolve the stroke (and may not be refined)
    kEmptyRegion,        // nothing may move: every constrained vertex is frozen or fixed
    kSolverFailure,      // the linear system could not be factored
  };

  StrokeError(Kind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
  Kind kind() const noexcept { return kind_; }

 private:
  Kind kind_;
};

// "zero_length", "misses_mesh", ... (stable names for the Python side).
const char* to_string(StrokeError::Kind kind);

}  // namespace depict::shading
