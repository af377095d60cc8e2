// Fold repair: the fold-free map nearest to a quadratic energy's minimizer
// (placement and deformation of a texture on real meshes, thesis ch.1
// §1.3-1.4; Fig. 1.8 shows the linear energies folding under large
// displacements).
//
// Given a target map X* (the minimizer of a quadratic energy, which may
// fold) and a fold-free start X0, repair_folds minimizes
//
//   E(X) = 1/2 (x - x*)^T Q (x - x*) + sum_t mu_t phi(a_t(X) / r_t)
//
// over the movable vertices, with x = [u; v] stacked, a_t the signed area
// of texture triangle t, r_t its reference area, and phi the clamped log
// barrier phi(s) = -(s - s0)^2 log(s / s0) for s < s0, 0 beyond (C2, +inf
// at s = 0). For any map that meets the same linear constraints as x*,
// the first term is the quadratic energy minus its minimum, so where x* is
// comfortably fold-free (every s_t >= s0) the repair returns x* itself.
//
// Projected Newton in two phases, every iterate fold-free. Reaching: while
// the constraint rows (or the vertices outside the region, below) are not
// where x* puts them, each step meets them at full length with the least
// change in the local model of the energy and the barrier (the barrier's
// push included, no pull toward x*, which folds); a step is cut to 0.9 of the largest length that keeps
// every triangle positive, so a constraint left unreached after the budget
// stops where the last fold-free iterate put it (a fraction of the way, the
// same for every row). Descent: Newton steps on E with the rows held, with
// the same cut and an Armijo backtracking. Only a region moves freely: the
// free vertices within a few rings of x*'s flipped triangles; every other
// vertex walks straight from X0 to x* (where x* is fold-free), and the
// region grows when a step would fold a triangle with a corner outside it
// (a ring around such triangles joins). A step
// factors the region's Hessian (Q restricted plus the projected barrier
// Hessians of its triangles) numerically; its symbolic analysis is redone
// only when the region grows. The barrier weight of a face is its reference
// area times the mean diagonal of Q at its movable corners, so it holds as
// firmly where the map is squeezed as elsewhere.
#pragma once

#include <limits>
#include <vector>

#include <Eigen/Core>

#include "depict/texture/smw_solver.h"
#include "depict/texture/types.h"

namespace depict::texture {

struct FoldRepairProblem {
  Faces F;                       // #F by 3 (counter-clockwise = positive)
  TextureCoords target;          // n by 2: x*
  Eigen::VectorXd reference_area;  // #F: r_t > 0, twice the area of a triangle of unit stretch
  std::vector<char> fixed;       // per vertex: 1 = never moves (X0 and x* must agree there)
  // Linear constraints sum_k w_k X(index_k) = value (rows' indices may be
  // fixed vertices); x* meets them.
  std::vector<ConstraintRow> rows;
  Eigen::MatrixXd values;  // rows by 2
};

struct FoldRepairOptions {
  int max_iterations = 30;  // reaching and descent steps
  int max_descent_steps = std::numeric_limits<int>::max();  // descent steps once the rows are reached
  int initial_rings = 2;  // region: free vertices within this many rings of x*'s flips
  double barrier_start = 0.1;  // s0
  double tolerance = 1e-9;     // on the step, relative to the map's extent
};

struct FoldRepairResult {
  TextureCoords uv;            // fold-free whenever the start was
  double reached = 1.0;        // fraction of the way from X0's constraint values to the rows' values
  bool converged = false;      // reached == 1 and a descent step fell below the tolerance
  int iterations = 0;
  int region_vertices = 0;     // movable vertices of the final region
};

// Indices of the texture triangles with signed area <= 0 or NaN (the ones
// count_flipped_triangles counts); TextureError for a face index outside uv.
std::vector<int> flipped_triangles(const Eigen::Ref<const Faces>& F, const Eigen::Ref<const TextureCoords>& uv);

// Q: 2n by 2n over x = [u; v], symmetric PSD, PD on the movable vertices.
// Throws TextureError (kInvalidArgument) for inconsistent sizes and
// kFoldedTexture if start has a flipped triangle.
FoldRepairResult repair_folds(const FoldRepairProblem& problem, const SparseMatrix& Q,
                              const Eigen::Ref<const TextureCoords>& start,
                              const FoldRepairOptions& options = {});

// Tutte's barycentric embedding: the boundary loop on a circle (spaced by
// its 3D edge lengths, counter-clockwise), every interior vertex at the
// mean of its neighbours. Provably fold-free on a disk (Floater 2003).
TextureCoords tutte_embedding(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F,
                              const std::vector<int>& boundary);

// Re-places the movable vertices at the mean of their neighbours (uniform
// Tutte weights), every other vertex kept where uv has it.
TextureCoords uniform_fill(const Eigen::Ref<const Faces>& F, const Eigen::Ref<const TextureCoords>& uv,
                           const std::vector<char>& movable);

struct FoldFreeStart {
  TextureCoords uv;
  int rings = 0;  // the interior vertices within this many rings of the flips moved; -1: a whole Tutte map
};

// A fold-free map to start repair_folds from, for a free-boundary map uv
// of the disk (V, F, boundary): uv itself if it has no flip; else
// uniform_fill of the interior vertices within 2, 4, 8 or 16 rings of the
// flips (the first that is fold-free); else tutte_embedding moved by the
// similarity that keeps vertices anchor_a and anchor_b where uv has them.
FoldFreeStart fold_free_start(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F,
                              const std::vector<int>& boundary, const Eigen::Ref<const TextureCoords>& uv,
                              int anchor_a, int anchor_b);

}  // namespace depict::texture
