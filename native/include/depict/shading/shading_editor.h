// A shading-editing session (thesis ch.2 §2.4): owns the mesh being edited,
// its frozen region and the solver state, and applies strokes one at a time:
//
//   smooth base curve -> refine under the stroke (optional) -> trace over
//   the mesh -> per-edge targets -> ROI and weights -> factor -> solve.
//
// Every failure throws before the mesh changes (StrokeError for strokes
// that cannot be applied, std::invalid_argument for bad arguments), so the
// session's mesh is always the last successfully applied result.
//
// The last stroke can be re-solved with new attributes (resolve_last): if
// only its value, opacity, mode or slope direction changed, this reuses the
// factorization and costs two triangular solves.
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "depict/geometry/types.h"
#include "depict/shading/camera.h"
#include "depict/shading/refinement.h"
#include "depict/shading/shading_model.h"
#include "depict/shading/stroke.h"
#include "depict/shading/stroke_constraints.h"
#include "depict/shading/stroke_solver.h"

namespace depict::shading {

struct StrokeOptions {
  RegionOptions region;
  bool refine = true;
  RefinementOptions refinement;
  TargetOptions targets;
  double curve_spacing = 6.0;  // smooth_base_curve subsampling, pixels
  double curve_step = 2.0;     // smooth_base_curve output spacing, pixels
  // Half-width d of the weighting dips, pixels. 0: automatic, the median
  // image length of the edges under the stroke boundary (so that a closed
  // chain of edges lies within d of it, §2.5.3), at least 1 pixel, at most
  // w / 2. A stroke whose median boundary edge is longer than its width is
  // rejected as kMeshTooCoarse.
  double dip_width = 0.0;
  // Floor of h (WeightProfile::from_softness's min_weight): the weight of
  // the stroke boundary for a hard stroke (softness 0).
  double min_weight = 1e-2;
  // Passed to refine_under_stroke: refinement never flips an edge between
  // faces of different labels (#F ints of the session's current faces, e.g.
  // material indices; empty: none) nor a locked edge (#locked by 2 vertex
  // pairs of the current mesh, e.g. UV seams, sharp edges). Refinement keeps
  // both: a split face's children take its label, and old edges stay edges,
  // so the same arrays mapped through face_parent stay valid afterwards.
  // apply_stroke throws std::invalid_argument if face_labels has the wrong
  // size or a locked edge names a vertex out of range.
  std::vector<int> face_labels;
  Eigen::Matrix<int, Eigen::Dynamic, 2, Eigen::RowMajor> locked_edges;
};

struct StrokeResult {
  geometry::Vertices V;  // the new mesh
  geometry::Faces F;
  // Refinement applied before solving. When the mesh was not refined,
  // refinement.changed() is false, its arrays are empty and F equals the
  // previous faces; max_edge_pixels_* are set either way.
  Refinement refinement;
  Curve2 base_curve;       // smoothed (and possibly cut at a highlight)
  StrokeTargets targets;   // constraints used
  std::vector<int> roi;    // vertices that could move (indices into V)
  WeightProfile profile;   // h(r) used
  SolverTimings timings;
  double refine_seconds = 0.0;
  double trace_seconds = 0.0;  // trace, highlights, targets, ROI, weights
  double total_seconds = 0.0;
};

class ShadingEditor {
 public:
  // Takes a copy of the mesh. Throws geometry::MeshError unless it passes
  // validate_mesh() (manifold, oriented, no degenerate faces).
  ShadingEditor(const Eigen::Ref<const geometry::Vertices>& V, const Eigen::Ref<const geometry::Faces>& F);
  ~ShadingEditor();
  ShadingEditor(ShadingEditor&&) noexcept;
  ShadingEditor& operator=(ShadingEditor&&) noexcept;

  const geometry::Vertices& vertices() const;
  const geometry::Faces& faces() const;

  // Frozen vertices never move (#V booleans, or empty for none). Refinement
  // keeps the mask: a new vertex is frozen if all its parents are.
  void set_frozen(const std::vector<bool>& frozen);
  const std::vector<bool>& frozen() const;

  // Applies one stroke drawn in `camera` (points in pixels, unsmoothed)
  // and makes the result the session's mesh.
  StrokeResult apply_stroke(const Eigen::Ref<const Curve2>& points, const StrokeAttributes& attributes,
                            const Camera& camera, const ShadingModel& shading, const StrokeOptions& options = {});

  // The same computation without changing the session's mesh (live
  // preview while drawing): the same refinement, trace and targets as
  // apply_stroke, so preview and apply accept, clip or refuse a stroke
  // alike; only the solve is StrokeSolver's preview mode (one
  // factorization; normals within a few thousandths of the exact solve's).
  StrokeResult preview_stroke(const Eigen::Ref<const Curve2>& points, const StrokeAttributes& attributes,
                              const Camera& camera, const ShadingModel& shading, const StrokeOptions& options = {});

  // Re-solves the last applied stroke with new attributes, from the mesh as
  // it was before that stroke (refined as then), and replaces its result.
  // Throws std::logic_error if there is no stroke to re-solve.
  StrokeResult resolve_last(const StrokeAttributes& attributes);

  // Makes (V, F) the session's mesh, with no frozen region and no stroke
  // history, as a new session on it would have it: strokes on it give the
  // same results bit for bit (up to which of two faces a ray exactly
  // through their shared edge hits). Cheaper than a new session when most faces
  // are faces of the session's mesh (in any row order): their ray-query
  // tree is kept, and the solvers keep their symbolic analyses. For a
  // caller that mirrors the mesh elsewhere and keeps one session across
  // strokes (e.g. positions rounded to float32, faces reordered). Throws
  // geometry::MeshError as the constructor does, the session unchanged.
  void set_mesh(const Eigen::Ref<const geometry::Vertices>& V, const Eigen::Ref<const geometry::Faces>& F);

  // set_mesh(V, faces()) for new positions of the session's own vertices
  // (#V rows): the same state, without validating, rebuilding or matching
  // the topology (a finiteness check and a tree refit only, O(#V + #F)). For
  // a caller that rounds the result of its last stroke as it stores it (e.g.
  // to float32). Unlike set_mesh it does not re-check face areas: a face
  // the rounding made degenerate is left to the solver. Throws
  // geometry::MeshError (the session unchanged) for a non-finite vertex,
  // std::invalid_argument for a wrong row count.
  void set_vertices(const Eigen::Ref<const geometry::Vertices>& V);

  // Restores the mesh (and frozen mask) from before the last applied
  // stroke. Returns false if there is none.
  bool undo();
  int stroke_count() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace depict::shading
