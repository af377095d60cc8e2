// Texture deformation mode (thesis ch.1 §1.3 "texture deformation mode",
// "gluing mode and radius widget", §1.4 "constraints", "incremental matrix
// updates", "plastic deformation").
//
// A DeformationSession owns one texture's patch, its rest state, its
// constraints and glue, and ONE factorization of the deformation energy
// with the patch boundary fixed. Each texture of an object gets its own
// session; sessions share nothing.
//
// The unknowns are the displacements delta = t - t_rest of the patch
// vertices from the rest texture coordinates t_rest, and every update
// minimizes
//
//   E(delta) = 1/2 trace(delta^T Q delta)      (Q: bending_energy.h)
//
// with delta = 0 on the patch boundary, delta fixed on glued vertices, and
// every constraint alpha_1 t_1 + alpha_2 t_2 + alpha_3 t_3 = t_fixed met
// exactly (Lagrange multipliers through SmwConstraintSolver). Q is built
// from the 3D surface (RestMetric::kSurface, the first session of a
// texture) or from the rest texture coordinates themselves
// (RestMetric::kTexture, after make_plastic()). With the boundary terms
// dropped from the bending energy, t_rest itself has zero energy whenever
// it is harmonic in the interior, which holds for an LSCM placement and for
// any flat rest state; measuring the displacement from t_rest makes this
// exact, so "no constraints" always means "exactly the rest state".
//
// Constraints. A constraint pins texture point t_fixed (uv) to a surface
// point (mesh face + barycentric weights). Live constraints follow the
// mouse; release() turns one into a pushpin; both are the same equation, the
// kind is bookkeeping for the UI. Adding, moving (new surface point) or
// removing any constraint never refactors: a new or moved constraint's
// column of W = A^-1 C^T (shared by u and v) is built from the unit columns
// A^-1 e_v of its triangle's free corners (smw_solver.h), which costs one
// solve per corner not cached yet (a batch move solves all of them in one
// call): none for a move inside the triangle or into one visited before,
// one for a step into a neighbouring triangle; a new or jumping constraint
// whose triangle has two or more corners not cached has its column solved
// directly instead, one solve. A new texture point or a removal costs no
// solve at all. Removing every pushpin springs the texture back to exactly its
// unconstrained state.
//
// Solving. The bending energy's rows are the free vertices, so its matrix
// is Q_ff = F diag(1/A) F with F = -L_ff the Dirichlet Laplacian of the free
// vertices (L = geometry::cotan_laplacian, A = mixed areas): the session
// factors the Laplacian F, never the bilaplacian, and applies
// Q_ff^-1 = F^-1 diag(A) F^-1 (SmwConstraintSolver::precompute_product).
// The factor is ~3x sparser, a solve pair costs less than one bilaplacian
// solve, and a refactorization is 3-7x cheaper (docs/performance.md).
//
// Glue (hidden pushpins on the vertices of the faces a brush crossed) is a
// Dirichlet condition, not a constraint column: glued vertices are fixed at
// their texture coordinates of the moment they were glued, their rows and
// columns of F become identity rows (same sparsity pattern), and the factor
// is refactored numerically ONCE per glue()/unglue() call (no new symbolic
// analysis). A glued vertex's own bending term is frozen at the bending
// value b_i = (L delta)_i it had when glued: it keeps pushing on its free
// neighbours with the same force (its linearization), so gluing never moves
// the texture, and the matrix stays the square product above. Why Dirichlet
// rows and not SMW columns, like the constraints:
//   - a brush stroke or a radius ring glues hundreds to thousands of
//     vertices at once; as SMW columns each costs a full solve and n doubles
//     of W (1,000 glued vertices on a 100k patch: 1,000 solves and 800 MB),
//     and S becomes a dense 1,000 x 1,000 system solved on every drag
//     update, while one numeric refactorization of F costs about as much as
//     ten to twenty solves;
//   - glue changes the domain, not the drag: it happens once per stroke,
//     so its cost is not on the per-update path, where only live
//     constraints are (they stay SMW columns: drags never refactor);
//   - as Dirichlet rows a glued band is an exact wall. Every energy term
//     belongs to a free vertex and couples only its one-ring. If the glued
//     vertices include every vertex of the faces that a closed curve crosses,
//     no edge joins a free vertex inside the curve to one outside (such an
//     edge crosses the curve), so no term couples the two sides: edits
//     inside change nothing outside and vice versa (to the last bit: the
//     factor's cross terms are exact zeros).
// A pushpin whose face becomes entirely glued is absorbed (the glue holds
// it where it is); a live constraint that would be covered is an error.
// With DeformationEnergy::kHarmonic the glue is the same Dirichlet
// condition without frozen terms (the harmonic energy has no vertex terms).
//
// Radius widget: glue the ring of faces under a screen circle
// (radius_widget.h, faces_under_circle) before adding the constraint at its
// centre, and unglue it when the constraint is removed.
//
// Plastic conversion (make_plastic): the current texture coordinates become
// the rest state, Q is rebuilt from their cotangent weights and areas and
// refactored once, and the pushpins are dropped. The texture does not move
// (bit-exactly: the new displacement is zero); later deformations are
// measured from, and compose on top of, the converted state (Figs. 1.4,
// 1.5). Glue stays, at its (unchanged) positions.
//
// Fold repair (fold_repair.h). The linear solve is the fast path: after
// every update (add, move, set_texture_point, remove, glue, unglue) the
// session counts the solve's flipped triangles, O(#PF), and keeps the solve
// when there is none. When it folds, repair_folds starts from the previous
// (fold-free) texture and takes up to SessionOptions::repair_iterations
// Newton steps on the same quadratic energy plus a barrier on inverted
// triangles, restricted to the folds and a few rings around them, with the
// constraints as hard equalities: the result is fold-free and, when the
// repair reaches them, meets the constraints to the residual tolerance.
// When it does not (no fold-free map within reach, or the budget ran out),
// each constraint stops where the last fold-free iterate put it:
// ConstraintInfo::held_point is then where the texture point actually is,
// `clamped` says so, and clamped() is true. A clamped constraint keeps its
// texture_point, so later updates keep pulling it toward it. release()
// settles the texture with up to release_repair_iterations steps and, if
// the live constraint is still clamped, turns it into a pushpin at its
// held point. flipped_faces() lists the flipped triangles of uv() (empty
// unless the rest state itself folds, so that no fold-free start exists).
//
// Every method gives the strong guarantee: when it throws TextureError the
// session is as before the call.
#pragma once

#include <cstdint>
#include <map>
#include <vector>

#include <Eigen/Core>

#include "depict/solver/sparse_factorization.h"
#include "depict/texture/bending_energy.h"
#include "depict/texture/patch.h"
#include "depict/texture/smw_solver.h"
#include "depict/texture/types.h"

namespace depict::texture {

using ConstraintId = int;  // > 0, never reused within a session
using GlueId = int;        // > 0, never reused within a session

enum class ConstraintKind { kLive, kPushpin };

// Where the energy's cotangents and areas come from. kTexture (the default,
// and what make_plastic() switches to) bends the texture as a sheet in its
// own plane: a displacement is smooth in the texture. kSurface measures it
// on the 3D patch instead, so where the placement squeezes the surface
// (a conformal map shrinks what sticks out of the patch, on real scans by
// up to 1e7 in area) the surface energy is cheap and a small drag folds
// the squeezed triangles: it is kept for comparison.
enum class RestMetric {
  kSurface,  // cotangents and areas of the 3D patch
  kTexture,  // cotangents and areas of the rest texture coordinates (a newly placed texture; after make_plastic)
};

struct SessionOptions {
  DeformationEnergy energy = DeformationEnergy::kBending;
  RestMetric metric = RestMetric::kTexture;
  // Eigen's simplicial LDL^T: its multi-column solve streams the factor once
  // for all columns, which makes it the fastest for the per-update solves of
  // a session (docs/performance.md, texture section).
  solver::FactorizationBackend backend = solver::FactorizationBackend::kEigenSimplicialLdlt;
  // Its solves run on two threads for factors of at least this many entries
  // (about 100k patch vertices; solver::SparseFactorization).
  Eigen::Index two_thread_entries = solver::SparseFactorization::kDefaultTwoThreadEntries;
  // Largest accepted relative residual, max_j |alpha . t - t_fixed_j| over
  // the diameter of the rest texture coordinates; an update that misses it
  // (constraints too close to each other) is rejected.
  double residual_tolerance = 1e-9;
  // Fold repair (above): Newton steps per update while the linear solve
  // folds, and on release; 0 turns repair off (pure linear maps).
  // Per update the repair first reaches the constraints, then takes at most
  // repair_descent_steps Newton steps toward the energy's minimum (the rest
  // waits for release, which runs to convergence within its budget).
  int repair_iterations = 12;
  int repair_descent_steps = 2;
  int release_repair_iterations = 100;
};

struct ConstraintInfo {
  ConstraintId id = 0;
  ConstraintKind kind = ConstraintKind::kLive;
  SurfacePoint point;                                       // mesh face, normalized weights
  Eigen::Vector2d texture_point = Eigen::Vector2d::Zero();  // t_fixed (uv)
  // Where the texture point is: texture_point unless fold repair clamped
  // the constraint at the last fold-free position.
  Eigen::Vector2d held_point = Eigen::Vector2d::Zero();
  bool clamped = false;
};

// What the last update did about folds.
struct FoldReport {
  int linear_flips = 0;        // flipped triangles of the linear solve
  bool repaired = false;       // fold repair ran
  bool converged = true;       // ... and settled (reached every constraint, step below tolerance)
  int iterations = 0;          // Newton steps
  int region_vertices = 0;     // vertices the repair moved freely
};

class DeformationSession {
 public:
  // Factors the energy of `patch` with its boundary fixed, at rest state
  // rest_uv (#PV by 2; for RestMetric::kTexture also the metric, which must
  // have no flipped triangle). Throws TextureError (kInvalidArgument for
  // sizes, non-finite values or a patch without boundary; kFoldedTexture)
  // and solver::FactorizationError if the energy is singular.
  DeformationSession(Patch patch, const Eigen::Ref<const TextureCoords>& rest_uv, const SessionOptions& options = {});

  // --- constraints (never refactor) ---

  // Grabs the texture where it currently lies under `point`: t_fixed is
  // uv_at(point), so adding moves nothing until the constraint is moved.
  ConstraintId add_constraint(const SurfacePoint& point, ConstraintKind kind = ConstraintKind::kLive);
  // Constraint t(point) = texture_point. Throws TextureError:
  // kPickOutsidePatch, kInvalidArgument (bad face / weights, non-finite
  // texture_point), kConstraintInsideGlue / kConstraintOnBoundary (every
  // corner with nonzero weight is glued or on the boundary),
  // kDuplicateConstraint / kContradictoryConstraint (an existing constraint
  // has the same surface point, with the same / another texture point),
  // kTooManyConstraints (dependent on the others, or too ill-conditioned to
  // meet residual_tolerance).
  ConstraintId add_constraint(const SurfacePoint& point, const Eigen::Vector2d& texture_point,
                              ConstraintKind kind = ConstraintKind::kLive);
  // Drags constraint `id` (its texture point) to a new surface point; one
  // solve. Errors as add_constraint, plus kUnknownId.
  void move_constraint(ConstraintId id, const SurfacePoint& point);
  // Several at once (multi-touch, or two live constraints per frame): one
  // solve with ids.size() columns. Ids must be distinct.
  void move_constraints(const std::vector<ConstraintId>& ids, const std::vector<SurfacePoint>& points);
  // New texture point for constraint `id`; no solve.
  void set_texture_point(ConstraintId id, const Eigen::Vector2d& texture_point);
  // Live constraint -> pushpin (no-op for a pushpin).
  void release(ConstraintId id);
  // Removes a live constraint or pushpin; no solve.
  void remove_constraint(ConstraintId id);

  std::vector<ConstraintInfo> constraints() const;  // in no particular order
  ConstraintInfo constraint(ConstraintId id) const;  // throws kUnknownId
  int num_constraints() const { return static_cast<int>(constraints_.size()); }

  // --- glue (one numeric refactorization per call) ---

  // Glues every vertex of the given mesh faces (faces outside the patch are
  // ignored; boundary vertices are fixed anyway) at its current texture
  // coordinates, or at at_uv (#PV by 2) when restoring a saved session.
  // The newly glued vertices' bending values are frozen at (L delta)_i of
  // that state, or taken from frozen_bending (#PV by 2, as frozen_bending()
  // of the saved session returned it) when restoring: a vertex's frozen
  // value depends on the texture at the moment IT was glued, so a session
  // whose glue went on at several times is only restored exactly with them.
  // Pushpins left with no free corner are removed and their ids appended to
  // *absorbed. Throws TextureError: kConstraintInsideGlue if a LIVE
  // constraint would be left without a free corner, kTooManyConstraints if
  // the remaining constraints become dependent, kInvalidArgument.
  GlueId glue(const std::vector<int>& mesh_faces, std::vector<ConstraintId>* absorbed = nullptr,
              const TextureCoords* at_uv = nullptr, const TextureCoords* frozen_bending = nullptr);
  // Frees the vertices that no other glue holds. Throws kUnknownId,
  // kTooManyConstraints.
  void unglue(GlueId id);
  // Per patch vertex: 1 if glued.
  std::vector<char> glued_mask() const;
  std::vector<GlueId> glue_ids() const;

  // --- plastic (one analysis-reusing refactorization) ---

  // Throws TextureError: kLiveConstraints while a live constraint is held,
  // kFoldedTexture if a texture triangle is flipped or degenerate.
  void make_plastic();

  // --- state ---

  const TextureCoords& uv() const { return uv_; }         // #PV by 2, current texture coordinates
  const TextureCoords& rest_uv() const { return rest_; }  // #PV by 2
  Eigen::Vector2d uv_at(const SurfacePoint& point) const;  // throws kPickOutsidePatch
  RestMetric metric() const { return metric_; }
  const SessionOptions& options() const { return options_; }
  const Patch& patch() const { return patch_; }
  int plastic_conversions() const { return plastic_conversions_; }
  // Relative residual of the current solution (see SessionOptions), at
  // the held points.
  double residual() const;
  // Fold repair (above): local ids of uv()'s flipped triangles (rows of
  // patch().F), whether a constraint is clamped, and the last update's
  // report.
  std::vector<int> flipped_faces() const;
  bool clamped() const;
  const FoldReport& fold_report() const { return fold_report_; }
  // The energy matrix Q of the current rest state (#PV by #PV, boundary
  // terms dropped; computed on each call): E(delta) = 1/2 tr(delta^T Q delta)
  // while nothing is glued.
  SparseMatrix energy_matrix() const;
  // The cotangent Laplacian and mixed areas of the current rest metric.
  const SparseMatrix& laplacian() const { return L_; }
  const Eigen::VectorXd& areas() const { return areas_; }
  // #PV by 2: the frozen bending value b_i of each glued vertex (bending
  // energy only), zero elsewhere.
  const TextureCoords& frozen_bending() const { return frozen_; }
  const SmwConstraintSolver& solver() const { return solver_; }
  // The solver's cache of unit columns A^-1 e_v (smw_solver.h): a memory
  // budget in bytes (default 64 MiB; a column is 8 bytes per patch vertex),
  // and emptying it. Neither changes any result, only the cost of later
  // moves.
  void set_column_cache_budget(std::size_t bytes) { solver_.set_column_cache_budget(bytes); }
  void clear_column_cache() { solver_.clear_column_cache(); }

 private:
  struct Constraint {
    ConstraintInfo info;
    int local_face = -1;
  };
  struct Row {
    ConstraintRow row;
    Eigen::RowVector2d value;
  };

  bool fixed(int v) const { return boundary_[v] || glue_count_[v] > 0; }
  Constraint make_constraint(ConstraintId id, const SurfacePoint& point, const Eigen::Vector2d& texture_point,
                             ConstraintKind kind) const;
  Row make_row(const Constraint& c, const std::vector<int>& glue_count, const TextureCoords& fixed_delta) const;
  void check_not_coincident(const Constraint& c, const std::vector<int>& skip_slots) const;
  // Factors the system for this glue state and these constraints.
  void refactor_with(const std::vector<int>& glue_count, const TextureCoords& fixed_delta,
                     const TextureCoords& frozen, const std::vector<Constraint>& constraints);
  void set_metric();
  // Solves, checks the residual; returns false (and leaves uv_ alone) if
  // it misses the tolerance.
  // With keep_uv (glue: nothing moves) only the check is made.
  bool update(int repair_iterations, int descent_steps, bool keep_uv = false);
  bool update() { return update(options_.repair_iterations, options_.repair_descent_steps); }
  // Fold repair of the linear solve `linear` from uv_ (fold_repair.h).
  TextureCoords repair(const TextureCoords& linear, int iterations, int descent_steps);
  const SparseMatrix& repair_matrix() const;
  int slot_of(ConstraintId id) const;

  Patch patch_;
  SessionOptions options_;
  RestMetric metric_;
  TextureCoords rest_;
  TextureCoords uv_;
  double scale_ = 1.0;
  std::vector<char> boundary_;
  std::vector<int> glue_count_;
  std::map<GlueId, std::vector<int>> glue_;  // local vertices per glue
  TextureCoords fixed_delta_;                  // delta of fixed vertices (0 elsewhere)
  TextureCoords frozen_;                       // frozen bending values of glued vertices
  SparseMatrix L_;                             // cotangent Laplacian of the rest metric
  Eigen::VectorXd areas_;                      // mixed areas of the rest metric
  SmwConstraintSolver solver_;
  std::vector<Constraint> constraints_;  // index = solver row
  ConstraintId next_constraint_ = 1;
  GlueId next_glue_ = 1;
  int plastic_conversions_ = 0;
  FoldReport fold_report_;
  mutable SparseMatrix repair_Q_;  // 2#PV by 2#PV energy over [u; v], built on the first repair after a refactor
  mutable bool repair_Q_valid_ = false;
};

}  // namespace depict::texture
