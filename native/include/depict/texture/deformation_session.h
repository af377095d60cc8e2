// Texture deformation mode (thesis ch.1 §1.3 "texture deformation mode",
// "gluing mode and radius widget", §1.4 "constraints", "incremental matrix
// updates", "plastic deformation").
//
// A DeformationSession owns one texture's patch, its rest state, its
// constraints and glue, and ONE factorization of the deformation energy
// with the patch boundary fixed. Each texture of an object gets its own
// session; sessions share nothing.
//
// How it solves and why: docs/architecture.md, "The texture deformation session".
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
