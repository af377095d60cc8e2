// Smooth blends where the parts of an annotated model meet, on the one
// closed surface made from their union (Blender's voxel remesh makes the
// union; docs/annotate.md, "One surface").
//
// A vertex of the union lies on the surface of the part nearest to it; it is
// at a junction when a second part's surface is near too. Its blend weight is
//
//   w = smoothstep(1 - d2 / radius),  d2 the distance to the second-nearest part,
//
// 1 on the intersection curve, 0 from `radius` on. The blend is weighted
// umbrella (uniform Laplacian) smoothing: each of `iterations` steps moves a
// vertex by 0.5 w (mean of its neighbours - itself), so the crease rounds
// into a fillet about `radius` wide while everything farther than `radius`
// from a junction keeps its position exactly.
#pragma once

#include <vector>

#include "depict/annotate/types.h"
#include "depict/common/cancellation.h"

namespace depict::annotate {

struct PartSurface {
  Vertices V;
  Faces F;
};

// Per vertex of V: the blend weight above (0 with fewer than two parts).
// Throws AnnotateError(kInvalidArgument) for a V or part vertex not finite
// or past kMaxMagnitude, a radius not finite, > 0 and at most kMaxMagnitude,
// or a part mesh that is empty or invalid, and Cancelled
// once `cancel` is cancelled (checked every 1024 vertices).
Eigen::VectorXd junction_weights(const Vertices& V, const std::vector<PartSurface>& parts, double radius,
                                 CancelToken* cancel = nullptr);

// V after `iterations` weighted umbrella steps over the triangles F (indices
// into V). Throws AnnotateError(kInvalidArgument) for what junction_weights
// refuses, an out-of-range or repeated face index, or iterations outside
// [0, 10000], and Cancelled once `cancel` is cancelled (checked every 1024
// weighted vertices and every iteration). Its progress: the weights are the
// first half, the iterations the second.
Vertices blend_junctions(const Vertices& V, const Faces& F, const std::vector<PartSurface>& parts, double radius,
                         int iterations, CancelToken* cancel = nullptr);

}  // namespace depict::annotate
