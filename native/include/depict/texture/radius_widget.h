// Radius widget (thesis ch.1 §1.3): a constraint's influence is limited to
// a screen-space circle by gluing the ring of triangles under the circle.
//
// The add-on projects the mesh vertices to region pixels (texture/types.h:
// ScreenPoints, #V by 2, NaN for vertices that are not visible) and passes
// the faces returned here to DeformationSession::glue().
#pragma once

#include <vector>

#include <Eigen/Core>

#include "depict/texture/types.h"

namespace depict::texture {

// Faces crossed by the circle |x - center| = radius: at least one corner
// strictly inside (distance < radius) and at least one not inside
// (distance >= radius, or a non-finite screen position). These are exactly
// the faces with an edge that crosses the circle, so gluing their vertices
// separates the free vertices inside from the free vertices outside (an
// exact wall, see deformation_session.h). Faces are returned ascending.
// A circle smaller than one triangle has no vertex inside and gives none.
// Throws TextureError (kInvalidArgument) for a radius that is not positive
// and finite, a non-finite center, or a face index outside [0, #V).
std::vector<int> faces_under_circle(const Eigen::Ref<const ScreenPoints>& screen,
                                    const Eigen::Ref<const Faces>& F, const Eigen::Vector2d& center,
                                    double radius);

}  // namespace depict::texture
