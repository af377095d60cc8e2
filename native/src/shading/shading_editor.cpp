#include "depict/shading/shading_editor.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>

#include "depict/geometry/bvh.h"
#include "depict/geometry/mesh_topology.h"
#include "depict/geometry/triangle_mesh.h"
#include "depict/shading/stroke_error.h"

namespace depict::shading {
namespace {

using geometry::Faces;
using geometry::Vertices;

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

std::string fmt(double x) {
  std::ostringstream s;
  s.precision(1);
  s << std::fixed << x;
  return s.str();
}

// Connectivity (geometry::MeshTopology, shared by every step of a stroke)
// and ray queries for one mesh.
//
// Ray queries: a BVH over the faces of some earlier mesh of the session
// (`base`, shared) and a small BVH over the current faces that are not faces
// of it (`patch`): refinement keeps the old vertices where they are and
// rewrites only the faces under the stroke, and a mesh handed back through
// set_mesh is mostly the same faces in another order, so rebuilding a tree
// over the whole mesh every time would repeat work. A base face that is no
// current face is skipped. When the patch grows beyond a quarter of the
// faces the topology starts a fresh base.
struct Topology {
  // How the faces of a later mesh are matched to the base tree's faces.
  enum class Match {
    kSameRow,   // refinement: a face is kept where its row is unchanged
    kAnyOrder,  // set_mesh: a face is kept wherever its row is
  };

  geometry::MeshTopology connectivity;
  std::shared_ptr<geometry::TriangleBvh> base;
  std::shared_ptr<const Faces> base_faces;
  // base_faces' rows sorted (for kAnyOrder), built on first use and shared.
  std::shared_ptr<std::vector<std::pair<std::array<int, 3>, int>>> base_sorted;
  Eigen::Index base_vertices = 0;
  std::vector<int> current_of_base;  // per base face: its current row, or -1; empty: the same rows
  geometry::TriangleBvh patch;
  std::vector<int> patch_face;  // face row of each patch face

  // validate: run validate_mesh first. Refined meshes are
  // valid by construction and skip it.
  //
  // The BVH is built on a second thread while this one validates and
  // builds the connectivity (the two are independent; the BVH is the larger
  // part). validate_mesh's error wins over the BVH's: it is a MeshError
  // naming the vertex or face.
  Topology(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F, bool validate = true) {
    std::exception_ptr bvh_error;
    std::thread bvh_thread([&] {
      try {
        base = std::make_shared<geometry::TriangleBvh>(V, F);
      } catch (...) {
        bvh_error = std::current_exception();
      }
    });
    try {
      build(V, F, validate);
    } catch (...) {
      bvh_thread.join();
      throw;
    }
    bvh_thread.join();
    if (bvh_error) std::rethrow_exception(bvh_error);
    base_faces = std::make_shared<const Faces>(F);
    base_vertices = V.rows();
  }

  // The topology of a later mesh of the session, sharing `before`'s base
  // tree for the faces it still has. kSameRow: a refinement of `before`'s
  // mesh (same first vertices, unmoved; faces rewritten under the stroke;
  // valid by construction). kAnyOrder: any mesh (validated first).
  Topology(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F, const Topology& before,
           Match match)
      : base(before.base), base_faces(before.base_faces), base_sorted(before.base_sorted),
        base_vertices(before.base_vertices) {
    build(V, F, /*validate=*/match == Match::kAnyOrder);
    if (V.rows() < base_vertices) {
      fresh_base(V, F);
      return;
    }
    const Faces& B = *base_faces;
    if (match == Match::kAnyOrder && !base_sorted) {
      base_sorted = std::make_shared<std::vector<std::pair<std::array<int, 3>, int>>>();
      base_sorted->reserve(static_cast<std::size_t>(B.rows()));
      for (Eigen::Index f = 0; f < B.rows(); ++f) base_sorted->emplace_back(face_key(B, f), static_cast<int>(f));
      std::sort(base_sorted->begin(), base_sorted->end());
    }
    current_of_base.assign(static_cast<std::size_t>(B.rows()), -1);
    Faces changed(F.rows(), 3);
    Eigen::Index count = 0;
    for (Eigen::Index f = 0; f < F.rows(); ++f) {
      const int b = base_row(B, F, f, match);
      if (b >= 0) {
        current_of_base[static_cast<std::size_t>(b)] = static_cast<int>(f);
        continue;
      }
      changed.row(count++) = F.row(f);
      patch_face.push_back(static_cast<int>(f));
    }
    if (4 * count > F.rows()) {
      fresh_base(V, F);
      return;
    }
    patch = geometry::TriangleBvh(V, changed.topRows(count));
  }

  // Closest hit over the current faces.
  std::optional<geometry::RayHit> intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                                            double t_min) const {
    std::optional<geometry::RayHit> best;
    double t = t_min;
    while (auto hit = base->intersect(origin, direction, t)) {
      const int row = current_of_base.empty() ? hit->face : current_of_base[static_cast<std::size_t>(hit->face)];
      if (row >= 0) {
        hit->face = row;
        best = hit;
        break;
      }
      t = std::nextafter(hit->t, std::numeric_limits<double>::infinity());
    }
    if (!patch_face.empty()) {
      if (auto hit = patch.intersect(origin, direction, t_min)) {
        hit->face = patch_face[static_cast<std::size_t>(hit->face)];
        if (!best || hit->t < best->t) best = hit;
      }
    }
    return best;
  }
  RayQuery rays() const {
    return [this](const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double t_min) {
      return intersect(origin, direction, t_min);
    };
  }
  // After the vertices moved (same faces).
  void refit(const Eigen::Ref<const Vertices>& V) {
    base->refit(V.topRows(base_vertices));
    if (!patch_face.empty()) patch.refit(V);
  }

 private:
  static std::array<int, 3> face_key(const Eigen::Ref<const Faces>& F, Eigen::Index f) {
    return {F(f, 0), F(f, 1), F(f, 2)};
  }

  // The base face equal to F's row f (same corners in the same order), or -1.
  int base_row(const Faces& B, const Eigen::Ref<const Faces>& F, Eigen::Index f, Match match) const {
    if (f < B.rows() && F.row(f) == B.row(f)) return static_cast<int>(f);
    if (match == Match::kSameRow) return -1;
    const std::pair<std::array<int, 3>, int> probe{face_key(F, f), -1};
    const auto it = std::lower_bound(base_sorted->begin(), base_sorted->end(), probe);
    return it != base_sorted->end() && it->first == probe.first ? it->second : -1;
  }

  void fresh_base(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F) {
    base = std::make_shared<geometry::TriangleBvh>(V, F);
    base_faces = std::make_shared<const Faces>(F);
    base_sorted.reset();
    base_vertices = V.rows();
    current_of_base.clear();
    patch_face.clear();
    patch = geometry::TriangleBvh();
  }

  void build(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F, bool validate) {
    connectivity = validate ? geometry::validated_topology(V, F) : geometry::MeshTopology(V.rows(), F);
  }
};

struct MeshState {
  Vertices V;
  Faces F;
  std::vector<bool> frozen;
};

// The part of a curve between arc lengths s0 and s1.
Curve2 cut_curve(const Curve2& curve, double s0, double s1) {
  std::vector<Eigen::Vector2d> out;
  double arc = 0.0;
  for (Eigen::Index i = 1; i < curve.rows(); ++i) {
    const Eigen::Vector2d a = curve.row(i - 1).transpose(), b = curve.row(i).transpose();
    const double seg = (b - a).norm();
    const auto at = [&](double s) { return seg > 0.0 ? Eigen::Vector2d(a + (b - a) * ((s - arc) / seg)) : a; };
    if (out.empty() && arc + seg >= s0) out.push_back(at(std::max(s0, arc)));
    if (arc + seg >= s1) {
      out.push_back(at(s1));
      break;
    }
    if (!out.empty()) out.push_back(b);
    arc += seg;
  }
  if (out.size() < 2) out = {curve.row(0).transpose(), curve.row(curve.rows() - 1).transpose()};
  Curve2 c(static_cast<Eigen::Index>(out.size()), 2);
  for (std::size_t i = 0; i < out.size(); ++i) c.row(static_cast<Eigen::Index>(i)) = out[i].transpose();
  return c;
}

// The highlights of a mesh seen by one camera under one light. They do not
// change while a stroke is drawn, so its live previews search once.
struct HighlightCache {
  bool valid = false;
  Vertices V;
  Faces F;
  Camera camera;
  ShadingModel shading;
  HighlightOptions options;
  std::vector<Highlight> highlights;

  bool holds(const Vertices& V1, const Faces& F1, const Camera& c, const ShadingModel& s,
             const HighlightOptions& o) const {
    return valid && V.rows() == V1.rows() && F.rows() == F1.rows() && V == V1 && F == F1 &&
           c.projection == camera.projection && c.eye == camera.eye && c.right == camera.right && c.up == camera.up &&
           c.forward == camera.forward && c.scale == camera.scale && c.principal_point == camera.principal_point &&
           s.light == shading.light && s.glossiness == shading.glossiness && s.exponent == shading.exponent &&
           o.min_fraction == options.min_fraction && o.tolerance == options.tolerance &&
           o.point_extent_ratio == options.point_extent_ratio;
  }

  const std::vector<Highlight>& find(const Vertices& V1, const Faces& F1, const Topology& topo, const Camera& c,
                                     const ShadingModel& s, const HighlightOptions& o) {
    if (!holds(V1, F1, c, s, o)) {
      valid = false;
      highlights = find_highlights(V1, F1, topo.connectivity, vertex_intensities(V1, F1, c, s), topo.rays(), c, s, o);
      V = V1;
      F = F1;
      camera = c;
      shading = s;
      options = o;
      valid = true;
    }
    return highlights;
  }
};

}  // namespace

struct ShadingEditor::Impl {
  MeshState current;
  std::shared_ptr<Topology> topology;  // of current
  std::vector<MeshState> history;      // state before each applied stroke

  // Everything needed to re-solve the last applied stroke.
  struct Last {
    bool valid = false;
    Curve2 points;
    StrokeAttributes attributes;
    Camera camera;
    ShadingModel shading;
    StrokeOptions options;
    MeshState work;  // the mesh the stroke was solved on (after refinement)
    std::shared_ptr<Topology> work_topology;
    StrokeTrace trace;
    std::vector<Highlight> highlights;
    StrokeResult result;
  } last;
  StrokeSolver apply_solver;
  StrokeSolver preview_solver{SolveMode::kPreview};
  HighlightCache highlight_cache;

  // One full stroke computation on `current`; fills last if ctx.
  StrokeResult run(const Eigen::Ref<const Curve2>& points, const StrokeAttributes& attributes, const Camera& camera,
                   const ShadingModel& shading, const StrokeOptions& options, StrokeSolver& solver,
                   Last* ctx);
};

StrokeResult ShadingEditor::Impl::run(const Eigen::Ref<const Curve2>& points, const StrokeAttributes& attributes,
                                      const Camera& camera, const ShadingModel& shading,
                                      const StrokeOptions& options, StrokeSolver& solver,
                                      Last* ctx) {
  const auto t0 = std::chrono::steady_clock::now();
  attributes.validate();
  camera.validate();
  shading.validate();
  StrokeResult result;
  result.base_curve = smooth_base_curve(points, options.curve_spacing, options.curve_step);
  if (result.base_curve.rows() < 2 || curve_length(result.base_curve) < 1.0) {
    throw StrokeError(StrokeError::Kind::kZeroLength, "The stroke has zero length: draw a longer stroke.");
  }

  // Refinement under the stroke (§2.6.1).
  const auto tr = std::chrono::steady_clock::now();
  MeshState work;
  std::shared_ptr<Topology> work_topology;
  const MeshState* mesh = &current;
  const int n0 = static_cast<int>(current.V.rows());
  std::vector<bool> allowed(static_cast<std::size_t>(n0), true);
  {
    const bool limited = options.region.radius < 1e299;
    const Eigen::VectorXd dist =
        limited ? image_distances(current.V, camera, result.base_curve, options.region.radius) : Eigen::VectorXd();
    for (int v = 0; v < n0; ++v) {
      allowed[v] = !(current.frozen.size() == allowed.size() && current.frozen[v]) &&
                   (!limited || dist[v] <= options.region.radius);
    }
  }
  double typical_px = 0.0;
  if (!options.face_labels.empty() && static_cast<Eigen::Index>(options.face_labels.size()) != current.F.rows()) {
    throw std::invalid_argument("StrokeOptions.face_labels: expected " + std::to_string(current.F.rows()) +
                                " entries (one per face) or none, got " + std::to_string(options.face_labels.size()));
  }
  if (options.locked_edges.size() > 0 &&
      (options.locked_edges.minCoeff() < 0 || options.locked_edges.maxCoeff() >= n0)) {
    throw std::invalid_argument("StrokeOptions.locked_edges: vertex index out of range [0, " + std::to_string(n0) +
                                ")");
  }
  if (!topology) topology = std::make_shared<Topology>(current.V, current.F);
  if (options.refine) {
    result.refinement =
        refine_under_stroke(current.V, current.F, topology->connectivity, camera, result.base_curve, attributes.width,
                            options.refinement, allowed, options.face_labels, options.locked_edges);
    typical_px = result.refinement.median_edge_pixels_after;
    if (result.refinement.changed()) {
      work.V = result.refinement.V;
      work.F = result.refinement.F;
      if (!current.frozen.empty()) {
        const auto& P = result.refinement.prolongation;
        work.frozen.assign(static_cast<std::size_t>(work.V.rows()), false);
        std::vector<int> free_parents(static_cast<std::size_t>(work.V.rows()), 0);
        for (int k = 0; k < P.outerSize(); ++k) {
          for (geometry::SparseMatrix::InnerIterator it(P, k); it; ++it) {
            if (!current.frozen[it.col()]) ++free_parents[it.row()];
          }
        }
        for (Eigen::Index v = 0; v < work.V.rows(); ++v) work.frozen[v] = free_parents[v] == 0;
      }
      work_topology = std::make_shared<Topology>(work.V, work.F, *topology, Topology::Match::kSameRow);
      mesh = &work;
    } else {
      result.refinement.V.resize(0, 3);
      result.refinement.F.resize(0, 3);
      result.refinement.prolongation.resize(0, 0);
    }
  } else {
    const BoundaryEdges edges = boundary_edge_pixels(current.V, current.F, topology->connectivity, camera,
                                                     result.base_curve, attributes.width, allowed);
    typical_px = edges.median;
    result.refinement.max_edge_pixels_before = result.refinement.max_edge_pixels_after = edges.max;
    result.refinement.median_edge_pixels_after = edges.median;
  }
  result.refine_seconds = seconds_since(tr);
  if (typical_px > attributes.width) {
    throw StrokeError(StrokeError::Kind::kMeshTooCoarse,
                      "The mesh is too coarse for this stroke: edges under its boundary are " + fmt(typical_px) +
                          " pixels long for a " + fmt(attributes.width) +
                          " pixel wide stroke. Enable refinement, zoom in, or widen the stroke.");
  }
  const Topology& topo = work_topology ? *work_topology : *topology;
  const Vertices& V = mesh->V;
  const Faces& F = mesh->F;

  // Constraints (§2.5.2, §2.6.1).
  const auto tt = std::chrono::steady_clock::now();
  StrokeTrace trace = trace_stroke(V, F, topo.connectivity.face_adjacency(), topo.rays(), camera, result.base_curve);
  if (trace.crossings.empty()) {
    throw StrokeError(StrokeError::Kind::kMeshTooCoarse,
                      "The mesh is too coarse for this stroke: it crosses no edge. Enable refinement or zoom in.");
  }
  std::vector<Highlight> highlights;
  if (attributes.kind != StrokeKind::kSilhouette) {
    highlights = highlight_cache.find(V, F, topo, camera, shading, options.targets.highlights);
  }
  result.targets = stroke_targets(V, F, trace, camera, shading, attributes, highlights, options.targets);
  if (result.targets.started_past_highlight || result.targets.terminated_at_highlight) {
    result.base_curve =
        cut_curve(result.base_curve, result.targets.started_past_highlight ? result.targets.started_at : 0.0,
                  result.targets.terminated_at_highlight ? result.targets.terminated_at
                                                         : std::numeric_limits<double>::infinity());
  }
  ConstraintStructure structure;
  structure.edges = result.targets.crossings;
  for (const EdgeCrossing& c : structure.edges) structure.view_directions.push_back(camera.view_direction(c.point));
  ConstraintTargets targets;
  for (const EdgeTarget& e : result.targets.edges) targets.edges.push_back(e.target_edge);
  std::vector<int> seeds;
  for (const EdgeCrossing& c : structure.edges) {
    seeds.push_back(c.v0);
    seeds.push_back(c.v1);
  }
  for (const PointTarget& p : result.targets.points) {
    structure.points.push_back(p.where);
    targets.points.push_back(p.target);
    for (int k = 0; k < 3; ++k) seeds.push_back(F(p.where.face, k));
  }
  for (const EndEdgeTarget& e : result.targets.end_edges) {
    structure.end_edges.emplace_back(e.v0, e.v1);
    targets.end_edges.push_back(e.target);
  }
  result.roi =
      region_of_interest(V, F, topo.connectivity, camera, result.base_curve, seeds, mesh->frozen, options.region);
  if (result.roi.empty()) {
    throw StrokeError(StrokeError::Kind::kEmptyRegion,
                      "Nothing under the stroke may move: the surface there is frozen.");
  }
  const double d = options.dip_width > 0.0 ? options.dip_width
                                           : std::clamp(typical_px, 1.0, attributes.width / 2.0);
  result.profile = WeightProfile::from_softness(attributes.width, attributes.softness, d, options.min_weight);
  const Eigen::VectorXd dist =
      image_distances(V, camera, result.base_curve, attributes.width + 2.0 * result.profile.d + 4.0 * typical_px);
  const Eigen::VectorXd g = stroke_weights(dist, topo.connectivity, result.profile);
  result.trace_seconds = seconds_since(tt);

  // Surface update (§2.6.2).
  solver.precompute(V, F, topo.connectivity, camera, result.roi, g, structure);
  result.V = solve_stroke(solver, V, F, camera, shading, attributes.kind, result.targets, targets,
                          attributes.kind == StrokeKind::kSilhouette && result.refinement.changed()
                              ? parent_normals(current.V, current.F, result.refinement.face_parent)
                              : std::vector<Eigen::Vector3d>{});
  result.F = F;
  result.timings = solver.timings();
  result.total_seconds = seconds_since(t0);

  if (ctx) {
    ctx->valid = true;
    ctx->points = points;
    ctx->attributes = attributes;
    ctx->camera = camera;
    ctx->shading = shading;
    ctx->options = options;
    ctx->work = work_topology ? std::move(work) : MeshState{current.V, current.F, current.frozen};
    ctx->work_topology = work_topology;
    ctx->trace = std::move(trace);
    ctx->highlights = std::move(highlights);
    ctx->result = result;
  }
  return result;
}

ShadingEditor::ShadingEditor(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F)
    : impl_(std::make_unique<Impl>()) {
  impl_->topology = std::make_shared<Topology>(V, F);  // validates
  impl_->current.V = V;
  impl_->current.F = F;
}

ShadingEditor::~ShadingEditor() = default;
ShadingEditor::ShadingEditor(ShadingEditor&&) noexcept = default;
ShadingEditor& ShadingEditor::operator=(ShadingEditor&&) noexcept = default;

const Vertices& ShadingEditor::vertices() const { return impl_->current.V; }
const Faces& ShadingEditor::faces() const { return impl_->current.F; }
const std::vector<bool>& ShadingEditor::frozen() const { return impl_->current.frozen; }
int ShadingEditor::stroke_count() const { return static_cast<int>(impl_->history.size()); }

void ShadingEditor::set_frozen(const std::vector<bool>& frozen) {
  if (!frozen.empty() && static_cast<Eigen::Index>(frozen.size()) != impl_->current.V.rows()) {
    throw std::invalid_argument("set_frozen: expected " + std::to_string(impl_->current.V.rows()) +
                                " entries (one per vertex) or none, got " + std::to_string(frozen.size()));
  }
  impl_->current.frozen = frozen;
  impl_->last.valid = false;
}

StrokeResult ShadingEditor::apply_stroke(const Eigen::Ref<const Curve2>& points, const StrokeAttributes& attributes,
                                         const Camera& camera, const ShadingModel& shading,
                                         const StrokeOptions& options) {
  Impl::Last ctx;
  StrokeResult result = impl_->run(points, attributes, camera, shading, options, impl_->apply_solver, &ctx);
  // Commit.
  impl_->history.push_back(impl_->current);
  const bool topology_changed = result.refinement.changed();
  impl_->current.V = result.V;
  impl_->current.F = result.F;
  impl_->current.frozen = ctx.work.frozen;
  if (topology_changed) impl_->topology = ctx.work_topology;  // built for the refined faces
  impl_->topology->refit(impl_->current.V);
  impl_->last = std::move(ctx);
  return result;
}

StrokeResult ShadingEditor::preview_stroke(const Eigen::Ref<const Curve2>& points,
                                           const StrokeAttributes& attributes, const Camera& camera,
                                           const ShadingModel& shading, const StrokeOptions& options) {
  return impl_->run(points, attributes, camera, shading, options, impl_->preview_solver, nullptr);
}

StrokeResult ShadingEditor::resolve_last(const StrokeAttributes& attributes) {
  Impl& m = *impl_;
  if (!m.last.valid || m.history.empty()) throw std::logic_error("resolve_last: no stroke to re-solve");
  attributes.validate();
  Impl::Last& last = m.last;
  const bool same_geometry = attributes.kind == last.attributes.kind && attributes.width == last.attributes.width &&
                             attributes.softness == last.attributes.softness;
  if (same_geometry && m.apply_solver.ready()) {
    // Only the targets change: same crossings means same matrices.
    StrokeTargets targets = stroke_targets(last.work.V, last.work.F, last.trace, last.camera, last.shading,
                                           attributes, last.highlights, last.options.targets);
    const auto& old = last.result.targets.crossings;
    bool same = targets.crossings.size() == old.size() && targets.points.size() == last.result.targets.points.size() &&
                targets.end_edges.size() == last.result.targets.end_edges.size();
    for (std::size_t k = 0; same && k < old.size(); ++k) {
      same = targets.crossings[k].v0 == old[k].v0 && targets.crossings[k].v1 == old[k].v1 &&
             targets.crossings[k].a == old[k].a;
    }
    if (same) {
      const auto t0 = std::chrono::steady_clock::now();
      ConstraintTargets rhs;
      for (const EdgeTarget& e : targets.edges) rhs.edges.push_back(e.target_edge);
      for (const PointTarget& p : targets.points) rhs.points.push_back(p.target);
      for (const EndEdgeTarget& e : targets.end_edges) rhs.end_edges.push_back(e.target);
      StrokeResult result = last.result;
      const MeshState& before = m.history.back();
      result.V = solve_stroke(m.apply_solver, last.work.V, last.work.F, last.camera, last.shading, attributes.kind,
                              targets, rhs,
                              attributes.kind == StrokeKind::kSilhouette && last.result.refinement.changed()
                                  ? parent_normals(before.V, before.F, last.result.refinement.face_parent)
                                  : std::vector<Eigen::Vector3d>{});
      result.targets = std::move(targets);
      result.timings = SolverTimings{};
      result.timings.solve = m.apply_solver.timings().solve;
      result.refine_seconds = result.trace_seconds = 0.0;
      result.total_seconds = seconds_since(t0);
      m.current.V = result.V;
      m.topology->refit(m.current.V);
      last.attributes = attributes;
      last.result = result;
      return result;
    }
  }
  // Structure changed: redo the stroke from the mesh before it.
  MeshState before = m.history.back();
  MeshState after = m.current;
  Impl::Last saved = last;
  m.current = before;
  m.history.pop_back();
  m.topology = std::make_shared<Topology>(m.current.V, m.current.F);
  try {
    return apply_stroke(saved.points, attributes, saved.camera, saved.shading, saved.options);
  } catch (...) {
    m.history.push_back(std::move(before));
    m.current = std::move(after);
    m.topology = std::make_shared<Topology>(m.current.V, m.current.F);
    m.last = std::move(saved);
    throw;
  }
}

void ShadingEditor::set_mesh(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F) {
  Impl& m = *impl_;
  auto topology = std::make_shared<Topology>(V, F, *m.topology, Topology::Match::kAnyOrder);  // validates
  topology->refit(V);
  m.topology = std::move(topology);
  m.current = MeshState{V, F, {}};
  m.history.clear();
  m.last.valid = false;
}

void ShadingEditor::set_vertices(const Eigen::Ref<const Vertices>& V) {
  Impl& m = *impl_;
  if (V.rows() != m.current.V.rows()) {
    throw std::invalid_argument("set_vertices: expected " + std::to_string(m.current.V.rows()) +
                                " vertices (the session's), got " + std::to_string(V.rows()));
  }
  // The faces are the session's own (valid): only the new coordinates need checking.
  geometry::validate_finite_vertices(V);
  m.current = MeshState{V, m.current.F, {}};
  m.topology->refit(m.current.V);
  m.history.clear();
  m.last.valid = false;
}

bool ShadingEditor::undo() {
  Impl& m = *impl_;
  if (m.history.empty()) return false;
  const bool same_faces = m.history.back().F.rows() == m.current.F.rows() && m.history.back().F == m.current.F;
  m.current = std::move(m.history.back());
  m.history.pop_back();
  if (same_faces && m.topology) {
    m.topology->refit(m.current.V);
  } else {
    m.topology = std::make_shared<Topology>(m.current.V, m.current.F);
  }
  m.last.valid = false;
  return true;
}

}  // namespace depict::shading
