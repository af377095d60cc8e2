// Free-boundary, distortion-minimizing parameterization of a disk-like
// patch (thesis ch.1 §1.3-1.4: the initial mapping "with free boundaries").
//
// Least-squares conformal maps (Lévy et al. 2002). Their minimizer is the
// same as Desbrun et al.'s (2002) discrete conformal parameterization with
// natural boundary conditions: the conformal energy
//
//   E_C(u, v) = E_D(u) + E_D(v) - Area(u, v),
//   E_D(x) = 1/2 integral |grad x|^2 = -1/2 x^T L x   (L = geometry::cotan_laplacian),
//   Area   = 1/2 sum over boundary edges (i -> j) of (u_i v_j - u_j v_i),
//
// is minimized with two boundary vertices pinned. Area depends on boundary
// vertices only, so the result is harmonic (L u = L v = 0) at every interior
// vertex: exactly what the bending energy of bending_energy.h treats as
// undeformed, so deformation mode starts from this map without moving it.
//
// Arrays: V #V by 3, F #F by 3 (counter-clockwise seen from outside),
// boundary = the patch's boundary loop in order (Patch::boundary). The
// result is #V by 2 with counter-clockwise (non-flipped) triangles.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "depict/texture/types.h"

namespace depict::texture {

// LSCM with vertex pin_a at (0, 0) and pin_b at (|V_b - V_a|, 0). Both must
// be distinct vertices of the boundary loop. Checks its input first, in
// O(#V + #F log #F): geometry::MeshError unless validate_mesh(V, F, 0)
// passes; TextureError kNotADisk unless (V, F) is one disk with every
// vertex on a face; kInvalidArgument unless `boundary` is its whole
// boundary loop in the faces' direction (any start), and for bad pins.
// Throws solver::FactorizationError if the system is singular (a
// degenerate patch).
TextureCoords lscm(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F,
                   const std::vector<int>& boundary, int pin_a, int pin_b);

// LSCM with two far-apart boundary pins (the farthest boundary vertex from
// boundary[0], then the farthest from that one), translated to the origin
// at the area centroid and scaled so that the total parameter area equals
// the surface area: coordinates are in mesh units. LSCM folds on real
// meshes (slivers, strong curvature): with repair_folds the result is then
// the fold-free map nearest to it (fold_repair.h: the conformal energy plus
// an inversion barrier, both pins kept, from a fold-free start), identical
// to LSCM where LSCM has no flipped triangle. Throws like lscm(), except
// that a patch too flat to parameterize (a singular system, or non-finite
// coordinates) is TextureError kInvalidArgument.
TextureCoords free_boundary_parameterization(const Eigen::Ref<const Vertices>& V,
                                             const Eigen::Ref<const Faces>& F,
                                             const std::vector<int>& boundary, bool repair_folds = true);

}  // namespace depict::texture
