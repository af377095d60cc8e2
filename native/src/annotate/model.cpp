#include "depict/annotate/model.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <numeric>
#include <set>

#include "common.h"
#include "depict/annotate/polyline.h"

namespace depict::annotate {

using detail::fail;
using detail::invalid;
using Eigen::Vector2d;
using Eigen::Vector3d;
using Kind = AnnotateError::Kind;

namespace {

std::string id_str(int id) { return std::to_string(id); }

// Primitive id -> index in model order.
std::map<int, int> index_of(const Model& model) {
  std::map<int, int> out;
  for (std::size_t i = 0; i < model.primitives.size(); ++i) {
    const int id = model.primitives[i].id;
    if (!out.emplace(id, static_cast<int>(i)).second) {
      fail(Kind::kDuplicatePrimitiveId, "two primitives share the id " + id_str(id));
    }
  }
  return out;
}

int lookup(const std::map<int, int>& index, int id, const std::string& where) {
  const auto it = index.find(id);
  if (it == index.end()) {
    fail(Kind::kMissingPrimitive, where + " refers to primitive " + id_str(id) +
                                      ", which does not exist (was it deleted?); remove or edit the annotation");
  }
  return it->second;
}

int find_root(std::vector<int>& parent, int a) {
  while (parent[static_cast<std::size_t>(a)] != a) {
    parent[static_cast<std::size_t>(a)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(a)])];
    a = parent[static_cast<std::size_t>(a)];
  }
  return a;
}

// The solved state of one primitive while the annotations are applied:
// its geometry in place (translated), its mesh before translation.
struct Solved {
  PrimitiveKind kind = PrimitiveKind::kGeneralizedCylinder;
  GeneralizedCylinder gc;  // translated
  EllipsoidSpec el_spec;
  Ellipsoid el;             // translated
  PrimitiveMesh mesh;       // untranslated: add `translation`
  Vector3d translation = Vector3d::Zero();
  // Same-length scalings applied (pivot before translation, factor); the
  // mesh is regenerated after step 4 if there is any.
  std::vector<std::pair<Vector3d, double>> scalings;
};

PrimitiveMesh surface_of(PrimitiveKind kind, const GeneralizedCylinder& gc, const Ellipsoid& el,
                         const SurfaceOptions& options, CancelToken* cancel) {
  check_cancelled(cancel);
  return kind == PrimitiveKind::kGeneralizedCylinder ? cylinder_surface(gc, options, cancel)
                                                     : ellipsoid_surface(el, options);
}

void translate(Solved& s, const Vector3d& delta) {
  if (s.kind == PrimitiveKind::kGeneralizedCylinder) {
    s.gc.spine.rowwise() += delta.transpose();
  } else {
    s.el.center += delta;
  }
  s.translation += delta;
}

PrimitiveMesh placed_mesh(const Solved& s) {
  PrimitiveMesh m = s.mesh;
  m.V.rowwise() += s.translation.transpose();
  return m;
}

bool same_cylinder(const CylinderSpec& a, const CylinderSpec& b) {
  auto same_points = [](const Points2& p, const Points2& q) { return p.rows() == q.rows() && p == q; };
  if (!same_points(a.spine, b.spine) || a.cap_start != b.cap_start || a.cap_end != b.cap_end || a.depth != b.depth ||
      a.scale_handles.size() != b.scale_handles.size() || a.tilt_handles.size() != b.tilt_handles.size() ||
      a.director_handles.size() != b.director_handles.size() || a.sections.size() != b.sections.size()) {
    return false;
  }
  for (std::size_t k = 0; k < a.scale_handles.size(); ++k) {
    if (a.scale_handles[k].t != b.scale_handles[k].t || a.scale_handles[k].scale != b.scale_handles[k].scale) return false;
  }
  for (std::size_t k = 0; k < a.tilt_handles.size(); ++k) {
    if (a.tilt_handles[k].t != b.tilt_handles[k].t || a.tilt_handles[k].angle != b.tilt_handles[k].angle) return false;
  }
  for (std::size_t k = 0; k < a.director_handles.size(); ++k) {
    if (a.director_handles[k].t != b.director_handles[k].t || a.director_handles[k].angle != b.director_handles[k].angle) {
      return false;
    }
  }
  for (std::size_t k = 0; k < a.sections.size(); ++k) {
    if (a.sections[k].t != b.sections[k].t || !same_points(a.sections[k].shape.points, b.sections[k].shape.points)) {
      return false;
    }
  }
  return true;
}

bool same_ellipsoid(const EllipsoidSpec& a, const EllipsoidSpec& b) {
  return a.ellipse.center == b.ellipse.center && a.ellipse.major == b.ellipse.major &&
         a.ellipse.minor == b.ellipse.minor && a.ellipse.angle == b.ellipse.angle && a.tilt == b.tilt &&
         a.depth == b.depth && a.sheet == b.sheet;
}

bool same_primitive(const Primitive& a, const Primitive& b) {
  if (a.kind != b.kind) return false;
  return a.kind == PrimitiveKind::kGeneralizedCylinder ? same_cylinder(a.cylinder, b.cylinder)
                                                       : same_ellipsoid(a.ellipsoid, b.ellipsoid);
}

Vector3d centre_of(const Solved& s) {
  return s.kind == PrimitiveKind::kGeneralizedCylinder ? cylinder_spine_point(s.gc, 0.5) : s.el.center;
}

// §3.5.2: centre, or a 3D spine end of a cylinder, whichever is closest in
// 2D to the connection curve.
Vector3d attachment_origin(const Solved& s, const Points2* curve) {
  const Vector3d centre = centre_of(s);
  if (curve == nullptr || s.kind != PrimitiveKind::kGeneralizedCylinder) return centre;
  Vector3d best = centre;
  double best_d = distance_to_polyline(*curve, centre.head<2>());
  for (Eigen::Index row : {Eigen::Index{0}, s.gc.spine.rows() - 1}) {
    const Vector3d p = s.gc.spine.row(row).transpose();
    const double d = distance_to_polyline(*curve, p.head<2>());
    if (d < best_d) {
      best_d = d;
      best = p;
    }
  }
  return best;
}

Plane sheet_plane_near(const Solved& owner, const Vector3d& p) {
  if (owner.kind == PrimitiveKind::kEllipsoid) {
    const Plane plane = ellipsoid_symmetry_plane(owner.el);
    return Plane{p - (p - plane.point).dot(plane.normal) * plane.normal, plane.normal};
  }
  return closest_point_on_sheet(owner.gc, p).tangent_plane;
}

Eigen::Vector2d centroid(const Points2& curve) { return curve.colwise().mean().transpose(); }

// The undirected connection graph.
struct Graph {
  // For each primitive: (neighbour, connection index), in annotation order.
  std::vector<std::vector<std::pair<int, int>>> adjacent;
  const Connection* between(const std::vector<Connection>& connections, int a, int b) const {
    for (const auto& [v, c] : adjacent[static_cast<std::size_t>(a)]) {
      if (v == b) return &connections[static_cast<std::size_t>(c)];
    }
    return nullptr;
  }
  // n and everything reachable from it without passing through m, BFS order,
  // with each node's BFS parent (-1 for n).
  std::vector<std::pair<int, int>> attached(int n, int m) const {
    std::vector<std::pair<int, int>> out{{n, -1}};
    std::set<int> seen{n, m};
    for (std::size_t k = 0; k < out.size(); ++k) {
      for (const auto& [v, c] : adjacent[static_cast<std::size_t>(out[k].first)]) {
        if (seen.insert(v).second) out.emplace_back(v, out[k].first);
      }
    }
    return out;
  }
};

}  // namespace

void validate_model(const Model& model) {
  const std::map<int, int> index = index_of(model);
  for (const Primitive& p : model.primitives) {
    try {
      if (p.kind == PrimitiveKind::kGeneralizedCylinder) {
        validate_cylinder(p.cylinder);
      } else {
        validate_ellipsoid(p.ellipsoid);
      }
    } catch (const AnnotateError& e) {
      throw AnnotateError(e.kind(), "primitive " + id_str(p.id) + ": " + e.what());
    }
  }
  const Annotations& a = model.annotations;
  auto check_refs = [&](const std::vector<CrossSectionRef>& refs, const std::string& where) {
    if (refs.size() < 2) invalid(where + " needs at least 2 cross-sections, got " + std::to_string(refs.size()));
    for (const CrossSectionRef& r : refs) {
      lookup(index, r.primitive, where);
      if (!std::isfinite(r.t) || r.t < 0.0 || r.t > 1.0) invalid(where + ": t must be in [0, 1]");
    }
  };
  for (std::size_t k = 0; k < a.same_scale.size(); ++k) {
    check_refs(a.same_scale[k].sections, "same-scale annotation " + std::to_string(k));
  }
  for (std::size_t k = 0; k < a.same_tilt.size(); ++k) {
    check_refs(a.same_tilt[k].sections, "same-tilt annotation " + std::to_string(k));
  }
  std::vector<int> uf(model.primitives.size());
  std::iota(uf.begin(), uf.end(), 0);
  for (std::size_t k = 0; k < a.connections.size(); ++k) {
    const Connection& c = a.connections[k];
    const std::string where = "connection " + std::to_string(k);
    const int i = lookup(index, c.first, where), j = lookup(index, c.second, where);
    if (c.curve.rows() < 1 || !c.curve.allFinite()) invalid(where + ": the curve needs >= 1 finite point");
    detail::require_moderate(c.curve, "a connection curve's points");
    if (i == j) fail(Kind::kCyclicConnections, where + " connects primitive " + id_str(c.first) + " to itself");
    const int ri = find_root(uf, i), rj = find_root(uf, j);
    if (ri == rj) {
      fail(Kind::kCyclicConnections,
           where + " between primitives " + id_str(c.first) + " and " + id_str(c.second) +
               " closes a cycle in the connection graph; connections must form a tree (remove one connection)");
    }
    uf[static_cast<std::size_t>(ri)] = rj;
  }
  for (std::size_t k = 0; k < a.same_length.size(); ++k) {
    const std::string where = "same-length annotation " + std::to_string(k);
    const std::vector<int>& ids = a.same_length[k].primitives;
    if (ids.size() < 2) invalid(where + " needs at least 2 primitives");
    for (int id : ids) lookup(index, id, where);
    if (std::set<int>(ids.begin(), ids.end()).size() != ids.size()) invalid(where + " lists a primitive twice");
  }
  for (std::size_t k = 0; k < a.alignments.size(); ++k) {
    const std::string where = "alignment annotation " + std::to_string(k);
    const Alignment& al = a.alignments[k];
    lookup(index, al.sheet_owner, where);
    if (al.primitives.empty() || al.primitives.size() > 2) invalid(where + " aligns 1 or 2 primitives");
    for (int id : al.primitives) {
      lookup(index, id, where);
      if (id == al.sheet_owner) invalid(where + " aligns the sheet owner with itself");
    }
    if (al.primitives.size() == 2 && al.primitives[0] == al.primitives[1]) invalid(where + " lists a primitive twice");
  }
  for (std::size_t k = 0; k < a.mirrors.size(); ++k) {
    const std::string where = "mirror annotation " + std::to_string(k);
    lookup(index, a.mirrors[k].sheet_owner, where);
    lookup(index, a.mirrors[k].primitive, where);
    if (a.mirrors[k].primitive == a.mirrors[k].sheet_owner) invalid(where + " mirrors a primitive across itself");
  }
}

SurfaceDepth::SurfaceDepth(const PrimitiveMesh& mesh)
    : SurfaceDepth(mesh, Eigen::Vector2d::Constant(-std::numeric_limits<double>::infinity()),
                   Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity())) {}

SurfaceDepth::SurfaceDepth(const PrimitiveMesh& mesh, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi)
    : V_(mesh.V) {
  if (V_.rows() == 0 || mesh.F.rows() == 0) invalid("SurfaceDepth: empty mesh");
  if (mesh.F.minCoeff() < 0 || mesh.F.maxCoeff() >= V_.rows()) invalid("SurfaceDepth: face index out of range");
  std::vector<Eigen::Index> keep;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    Eigen::Vector2d flo = V_.row(mesh.F(f, 0)).head<2>().transpose(), fhi = flo;
    for (int k = 1; k < 3; ++k) {
      flo = flo.cwiseMin(V_.row(mesh.F(f, k)).head<2>().transpose());
      fhi = fhi.cwiseMax(V_.row(mesh.F(f, k)).head<2>().transpose());
    }
    if ((fhi.array() >= lo.array()).all() && (flo.array() <= hi.array()).all()) keep.push_back(f);
  }
  F_.resize(static_cast<Eigen::Index>(keep.size()), 3);
  for (std::size_t k = 0; k < keep.size(); ++k) F_.row(static_cast<Eigen::Index>(k)) = mesh.F.row(keep[k]);
  if (F_.rows() > 0) bvh_ = geometry::TriangleBvh(V_, F_);
  z_min_ = V_.col(2).minCoeff();
  z_max_ = V_.col(2).maxCoeff();
}

std::optional<double> SurfaceDepth::at(const Vector2d& xy, FaceSide side) const {
  // Rays along -z from in front of the mesh (front) or along +z from behind (back).
  const double margin = 1.0 + (z_max_ - z_min_);
  const bool front = side == FaceSide::kFront;
  const Vector3d origin(xy.x(), xy.y(), front ? z_max_ + margin : z_min_ - margin);
  const std::optional<geometry::RayHit> hit = bvh_.intersect(origin, Vector3d(0.0, 0.0, front ? -1.0 : 1.0));
  if (F_.rows() == 0 || !hit) return std::nullopt;
  double z = 0.0;
  for (int k = 0; k < 3; ++k) z += hit->barycentric(k) * V_(F_(hit->face, k), 2);
  return z;
}

std::optional<double> connection_depth_offset(const SurfaceDepth& moving, const SurfaceDepth& fixed,
                                              const Points2& curve, FaceSide moving_side, FaceSide fixed_side,
                                              int samples) {
  if (curve.rows() < 1 || !curve.allFinite()) invalid("connection: the curve needs >= 1 finite point");
  if (samples < 1) invalid("connection: samples must be >= 1");
  Points2 pts = curve;
  if (curve.rows() > 1 && polyline_length(curve) > 0.0) pts = resample_polyline(curve, std::max(samples, 2));
  double sum = 0.0;
  int count = 0;
  for (Eigen::Index i = 0; i < pts.rows(); ++i) {
    const Vector2d xy = pts.row(i).transpose();
    const std::optional<double> p = moving.at(xy, moving_side);
    const std::optional<double> q = fixed.at(xy, fixed_side);
    if (p && q) {
      sum += *q - *p;  // minimiser of sum (P_z - Q_z + c)^2
      ++count;
    }
  }
  if (count == 0) return std::nullopt;
  return sum / count;
}

// What the builder keeps per primitive id from its last build.
struct ModelBuilder::Entry {
  Primitive spec;  // after same-scale and same-tilt
  GeneralizedCylinder gc;
  Ellipsoid el;
  PrimitiveMesh mesh;  // before any translation or scaling
  std::vector<std::pair<Vector3d, double>> scalings;
  bool has_scaled = false;
  PrimitiveMesh scaled_mesh;  // after `scalings`, before translation
};

namespace {

// Set (or insert) a handle at t.
void set_scale_handle(CylinderSpec& spec, double t, double value) {
  for (ScaleHandle& h : spec.scale_handles) {
    if (std::abs(h.t - t) < 1e-3) {
      h.scale = value;
      return;
    }
  }
  spec.scale_handles.push_back({t, value});
}

void set_tilt_handle(CylinderSpec& spec, double t, double value) {
  for (TiltHandle& h : spec.tilt_handles) {
    if (std::abs(h.t - t) < 1e-3) {
      h.angle = value;
      return;
    }
  }
  spec.tilt_handles.push_back({t, value});
}

// All parts one after the other in result.V / F, and each vertex's part.
void concatenate_parts(ModelResult& result) {
  Eigen::Index nv = 0, nf = 0;
  for (const Part& p : result.parts) {
    nv += p.V.rows();
    nf += p.F.rows();
  }
  result.V.resize(nv, 3);
  result.F.resize(nf, 3);
  result.vertex_part.resize(nv);
  Eigen::Index ov = 0, of = 0;
  for (std::size_t k = 0; k < result.parts.size(); ++k) {
    const Part& p = result.parts[k];
    result.V.middleRows(ov, p.V.rows()) = p.V;
    result.F.middleRows(of, p.F.rows()) = p.F.array() + static_cast<int>(ov);
    result.vertex_part.segment(ov, p.V.rows()).setConstant(static_cast<int>(k));
    ov += p.V.rows();
    of += p.F.rows();
  }
}

}  // namespace

// One build(): the primitives as the annotations change them, stage by
// stage in the thesis's order (§3.5), and the cache the next build starts
// from. Stages index primitives by their position in the model.
class ModelBuilder::Pass {
 public:
  Pass(const Model& model, const SurfaceOptions& options, const std::map<int, std::shared_ptr<Entry>>& cache,
       CancelToken* cancel)
      : model_(model),
        options_(options),
        cache_(cache),
        cancel_(cancel),
        index_(index_of(model)),
        ann_(model.annotations),
        n_(static_cast<int>(model.primitives.size())),
        prims_(model.primitives),
        solved_(static_cast<std::size_t>(n_)),
        parent_(static_cast<std::size_t>(n_), -1),
        parent_connection_(static_cast<std::size_t>(n_), -1) {}

  // 1. Same scale (§3.5.2): every cross-section of a set gets the set's mean scale.
  void apply_same_scale() {
    for (const SameScale& a : ann_.same_scale) {
      double mean = 0.0;
      for (const CrossSectionRef& r : a.sections) {
        const Primitive& p = prim(r.primitive);
        mean += p.kind == PrimitiveKind::kGeneralizedCylinder ? cylinder_scale_at(p.cylinder, r.t)
                                                              : p.ellipsoid.ellipse.minor;
      }
      mean /= static_cast<double>(a.sections.size());
      for (const CrossSectionRef& r : a.sections) {
        Primitive& p = prim(r.primitive);
        if (p.kind == PrimitiveKind::kGeneralizedCylinder) {
          set_scale_handle(p.cylinder, r.t, mean);
        } else {
          p.ellipsoid.ellipse.minor = mean;
          p.ellipsoid.ellipse.major = std::max(p.ellipsoid.ellipse.major, mean);
        }
      }
    }
  }

  // 2. Same tilt (§3.5.2): the mean magnitude, each cross-section keeps its sign.
  void apply_same_tilt() {
    for (const SameTilt& a : ann_.same_tilt) {
      std::vector<double> tilt;
      for (const CrossSectionRef& r : a.sections) {
        const Primitive& p = prim(r.primitive);
        tilt.push_back(p.kind == PrimitiveKind::kGeneralizedCylinder
                           ? cylinder_tilt_at(solve_cylinder(p.cylinder), r.t)
                           : p.ellipsoid.tilt);
      }
      double mean = 0.0;
      for (double v : tilt) mean += std::abs(v);
      mean /= static_cast<double>(tilt.size());
      for (std::size_t k = 0; k < a.sections.size(); ++k) {
        const CrossSectionRef& r = a.sections[k];
        Primitive& p = prim(r.primitive);
        const double value = tilt[k] < 0.0 ? -mean : mean;
        if (p.kind == PrimitiveKind::kGeneralizedCylinder) {
          set_tilt_handle(p.cylinder, r.t, value);
        } else {
          p.ellipsoid.tilt = value;
        }
      }
    }
  }

  // The primitives solved (§3.5.1) and meshed, or both taken from the cache
  // when the spec is unchanged. Returns the number of surfaces meshed.
  int solve_primitives() {
    int generated = 0;
    for (int i = 0; i < n_; ++i) {
      const Primitive& p = prims_[static_cast<std::size_t>(i)];
      Solved& s = solved_[static_cast<std::size_t>(i)];
      s.kind = p.kind;
      s.el_spec = p.ellipsoid;
      const auto found = cache_.find(p.id);
      std::shared_ptr<Entry> entry = found != cache_.end() ? found->second : nullptr;
      if (!entry || !same_primitive(entry->spec, p)) {
        entry = std::make_shared<Entry>();
        entry->spec = p;
        try {
          if (p.kind == PrimitiveKind::kGeneralizedCylinder) {
            entry->gc = solve_cylinder(p.cylinder);
          } else {
            entry->el = solve_ellipsoid(p.ellipsoid);
          }
        } catch (const AnnotateError& e) {
          throw AnnotateError(e.kind(), "primitive " + id_str(p.id) + " (after same-scale / same-tilt): " + e.what());
        }
        entry->mesh = surface_of(p.kind, entry->gc, entry->el, options_, cancel_);
        ++generated;
      }
      report_progress(cancel_, i + 1, n_);
      s.gc = entry->gc;
      s.el = entry->el;
      s.mesh = entry->mesh;
      next_cache[p.id] = entry;
    }
    return generated;
  }

  // 3. Connection curves (§3.5.2): a depth-first walk from the first
  // primitive of each component translates each primitive in z once.
  void place_by_connections() {
    graph_.adjacent.resize(static_cast<std::size_t>(n_));
    for (std::size_t c = 0; c < ann_.connections.size(); ++c) {
      const int i = index_.at(ann_.connections[c].first), j = index_.at(ann_.connections[c].second);
      graph_.adjacent[static_cast<std::size_t>(i)].emplace_back(j, static_cast<int>(c));
      graph_.adjacent[static_cast<std::size_t>(j)].emplace_back(i, static_cast<int>(c));
    }
    std::vector<char> visited(static_cast<std::size_t>(n_), 0);
    for (int root = 0; root < n_; ++root) {
      if (visited[static_cast<std::size_t>(root)]) continue;
      visited[static_cast<std::size_t>(root)] = 1;
      std::vector<int> stack{root};
      while (!stack.empty()) {
        const int u = stack.back();
        stack.pop_back();
        // Push in reverse so neighbours are walked in annotation order.
        const auto& adj = graph_.adjacent[static_cast<std::size_t>(u)];
        for (auto it = adj.rbegin(); it != adj.rend(); ++it) {
          const int v = it->first;
          if (visited[static_cast<std::size_t>(v)]) continue;
          visited[static_cast<std::size_t>(v)] = 1;
          place_on(v, u, it->second);
          stack.push_back(v);
        }
      }
    }
  }

  // 4. Same length (§3.5.2): each primitive of a set scaled to the set's mean
  // length; the primitives attached below it follow so they stay connected.
  void apply_same_length() {
    for (const SameLength& a : ann_.same_length) {
      std::vector<double> length;
      for (int id : a.primitives) {
        const Solved& s = solved_[static_cast<std::size_t>(index_.at(id))];
        length.push_back(s.kind == PrimitiveKind::kGeneralizedCylinder ? cylinder_spine_length(s.gc)
                                                                       : ellipsoid_length(s.el));
      }
      const double mean = std::accumulate(length.begin(), length.end(), 0.0) / static_cast<double>(length.size());
      for (std::size_t k = 0; k < a.primitives.size(); ++k) {
        const double factor = mean / length[k];
        if (factor != 1.0) scale_length(index_.at(a.primitives[k]), factor);
      }
    }
  }

  // Meshes of the scaled primitives: regenerated before translation, or
  // taken from the cache when the same scalings were applied last time.
  // Returns the number of surfaces meshed.
  int mesh_scaled_primitives() {
    int generated = 0;
    for (int i = 0; i < n_; ++i) {
      Solved& s = solved_[static_cast<std::size_t>(i)];
      if (s.scalings.empty()) continue;
      Entry& entry = *next_cache.at(model_.primitives[static_cast<std::size_t>(i)].id);
      if (!entry.has_scaled || entry.scalings != s.scalings) {
        GeneralizedCylinder gc = s.gc;
        Ellipsoid el = s.el;
        gc.spine.rowwise() -= s.translation.transpose();
        el.center -= s.translation;
        entry.scaled_mesh = surface_of(s.kind, gc, el, options_, cancel_);
        entry.scalings = s.scalings;
        entry.has_scaled = true;
        ++generated;
      }
      s.mesh = entry.scaled_mesh;
    }
    return generated;
  }

  // 5. Alignment (§3.5.2): the smallest least-squares translations onto the
  // sheet owner's symmetry sheet; attached primitives follow.
  void apply_alignments() {
    for (std::size_t k = 0; k < ann_.alignments.size(); ++k) align(k);
  }

  // The originals as parts, in model order, and the joints to their parents.
  ModelResult original_parts() const {
    ModelResult result;
    for (int i = 0; i < n_; ++i) result.parts.push_back(part_of(i));
    for (int i = 0; i < n_; ++i) {
      const int up = parent_[static_cast<std::size_t>(i)];
      if (up >= 0) {
        result.joints.push_back({up, i, attachment_origin(solved_[static_cast<std::size_t>(i)], connection_curve(i))});
      }
    }
    return result;
  }

  // 6. Mirror (§3.5.2): the primitive (and its attached primitives) copied and
  // reflected across the tangent plane of the sheet owner's symmetry sheet.
  void apply_mirrors(ModelResult& result) const {
    for (std::size_t k = 0; k < ann_.mirrors.size(); ++k) mirror(k, result);
  }

  std::map<int, std::shared_ptr<Entry>> next_cache;

 private:
  Primitive& prim(int id) { return prims_[static_cast<std::size_t>(index_.at(id))]; }

  // The curve of the connection to the parent in the walk; nullptr for a root.
  const Points2* connection_curve(int child) const {
    const int c = parent_connection_[static_cast<std::size_t>(child)];
    return c < 0 ? nullptr : &ann_.connections[static_cast<std::size_t>(c)].curve;
  }

  // Depth queries (on the current, already placed meshes) only over the
  // connection curve's box: small BVHs.
  SurfaceDepth depth_near(int i, const Points2& curve) const {
    const Eigen::Vector2d lo = curve.colwise().minCoeff().transpose(), hi = curve.colwise().maxCoeff().transpose();
    return SurfaceDepth(placed_mesh(solved_[static_cast<std::size_t>(i)]), lo, hi);
  }

  // Primitive v translated in z by connection c's offset to the placed u.
  void place_on(int v, int u, int connection) {
    const Connection& c = ann_.connections[static_cast<std::size_t>(connection)];
    const bool v_first = index_.at(c.first) == v;
    const std::optional<double> offset =
        connection_depth_offset(depth_near(v, c.curve), depth_near(u, c.curve), c.curve,
                                v_first ? c.first_side : c.second_side, v_first ? c.second_side : c.first_side);
    if (!offset) {
      fail(Kind::kConnectionOutsideOverlap,
           "connection " + std::to_string(connection) + " between primitives " + id_str(c.first) + " and " +
               id_str(c.second) + ": the curve never lies over both primitives; draw it in their overlap");
    }
    translate(solved_[static_cast<std::size_t>(v)], Vector3d(0.0, 0.0, *offset));
    parent_[static_cast<std::size_t>(v)] = u;
    parent_connection_[static_cast<std::size_t>(v)] = connection;
  }

  void translate_subtree(int root, const Vector3d& delta) {
    std::vector<int> stack{root};
    while (!stack.empty()) {
      const int u = stack.back();
      stack.pop_back();
      translate(solved_[static_cast<std::size_t>(u)], delta);
      for (int v = 0; v < n_; ++v) {
        if (parent_[static_cast<std::size_t>(v)] == u) stack.push_back(v);
      }
    }
  }

  // Primitive i's length times factor: a cylinder's spine about its pivot,
  // an ellipsoid's long axis about its centre; its children follow their anchors.
  void scale_length(int i, double factor) {
    Solved& s = solved_[static_cast<std::size_t>(i)];
    // Anchors of the attached children, before scaling.
    std::vector<std::pair<int, Vector3d>> anchors;
    for (int v = 0; v < n_; ++v) {
      if (parent_[static_cast<std::size_t>(v)] != i) continue;
      const Vector2d c = centroid(*connection_curve(v));
      Vector3d anchor;
      if (s.kind == PrimitiveKind::kGeneralizedCylinder) {
        const Points2 spine2 = s.gc.spine.leftCols<2>();
        anchor = cylinder_spine_point(s.gc, closest_point_on_polyline(spine2, c).t);
      } else {
        anchor = Vector3d(c.x(), c.y(), s.el.center.z());
      }
      anchors.emplace_back(v, anchor);
    }
    std::function<Vector3d(const Vector3d&)> map;
    if (s.kind == PrimitiveKind::kGeneralizedCylinder) {
      const int up = parent_[static_cast<std::size_t>(i)];
      const Vector3d pivot = attachment_origin(s, up < 0 ? nullptr : connection_curve(i));
      s.gc.spine = ((s.gc.spine.rowwise() - pivot.transpose()) * factor).rowwise() + pivot.transpose();
      s.scalings.emplace_back(pivot - s.translation, factor);
      map = [pivot, factor](const Vector3d& x) { return Vector3d(pivot + factor * (x - pivot)); };
    } else {
      const Vector3d centre = s.el.center, axis = s.el.axes.col(0);
      s.el.radii(0) *= factor;
      s.el_spec.ellipse.major = major_for_long_radius(s.el_spec, s.el.radii(0));
      s.scalings.emplace_back(centre - s.translation, factor);
      map = [centre, axis, factor](const Vector3d& x) {
        const double along = (x - centre).dot(axis);
        return Vector3d(x + (factor - 1.0) * along * axis);
      };
    }
    for (const auto& [v, anchor] : anchors) translate_subtree(v, map(anchor) - anchor);
  }

  void align(std::size_t k) {
    const Alignment& a = ann_.alignments[k];
    const int m = index_.at(a.sheet_owner);
    std::vector<int> members;
    std::vector<Vector3d> origin;
    std::vector<Plane> plane;
    for (int id : a.primitives) {
      const int i = index_.at(id);
      members.push_back(i);
      const Connection* c = graph_.between(ann_.connections, i, m);
      origin.push_back(attachment_origin(solved_[static_cast<std::size_t>(i)], c ? &c->curve : nullptr));
      plane.push_back(sheet_plane_near(solved_[static_cast<std::size_t>(m)], origin.back()));
    }
    std::vector<Vector3d> delta;
    if (members.size() == 1) {
      const Plane& p = plane[0];
      delta.push_back(-(origin[0] - p.point).dot(p.normal) * p.normal);
    } else {
      Vector3d n1 = plane[0].normal, n2 = plane[1].normal;
      if (n1.dot(n2) < 0.0) n2 = -n2;
      Plane avg{0.5 * (plane[0].point + plane[1].point), (n1 + n2).normalized()};
      // Smallest |d1|^2 + |d2|^2 with o2 + d2 = R(o1 + d1): o1' = (o1 + R o2) / 2.
      const Vector3d o1 = 0.5 * (origin[0] + reflect_across(origin[1], avg));
      delta.push_back(o1 - origin[0]);
      delta.push_back(reflect_across(o1, avg) - origin[1]);
    }
    std::vector<std::vector<std::pair<int, int>>> sets;
    for (int i : members) sets.push_back(graph_.attached(i, m));
    if (sets.size() == 2) {
      for (const auto& [v, from] : sets[0]) {
        for (const auto& [w, from2] : sets[1]) {
          if (v == w) {
            invalid("alignment annotation " + std::to_string(k) + ": primitives " + id_str(a.primitives[0]) +
                    " and " + id_str(a.primitives[1]) + " are attached to each other, not only through " +
                    id_str(a.sheet_owner));
          }
        }
      }
    }
    for (std::size_t j = 0; j < sets.size(); ++j) {
      for (const auto& [v, from] : sets[j]) translate(solved_[static_cast<std::size_t>(v)], delta[j]);
    }
  }

  Part part_of(int i) const {
    const Solved& s = solved_[static_cast<std::size_t>(i)];
    Part part;
    part.primitive = model_.primitives[static_cast<std::size_t>(i)].id;
    part.kind = s.kind;
    part.V = s.mesh.V.rowwise() + s.translation.transpose();
    part.F = s.mesh.F;
    if (s.kind == PrimitiveKind::kGeneralizedCylinder) {
      part.spine = s.gc.spine;
      part.length = cylinder_spine_length(s.gc);
      part.symmetry = closest_point_on_sheet(s.gc, cylinder_spine_point(s.gc, 0.5)).tangent_plane;
      part.scale = s.gc.scale;
      part.tilt = s.gc.tilt;
    } else {
      part.spine.resize(2, 3);
      part.spine.row(0) = (s.el.center - s.el.radii(0) * s.el.axes.col(0)).transpose();
      part.spine.row(1) = (s.el.center + s.el.radii(0) * s.el.axes.col(0)).transpose();
      part.length = ellipsoid_length(s.el);
      part.symmetry = ellipsoid_symmetry_plane(s.el);
      part.scale = Eigen::VectorXd::Constant(1, s.el.radii(1));
      part.tilt = Eigen::VectorXd::Constant(1, s.el_spec.tilt);
    }
    part.parent = parent_[static_cast<std::size_t>(i)];
    part.translation = s.translation;
    return part;
  }

  void mirror(std::size_t k, ModelResult& result) const {
    const Mirror& a = ann_.mirrors[k];
    const int m = index_.at(a.sheet_owner), i = index_.at(a.primitive);
    const Connection* c = graph_.between(ann_.connections, i, m);
    const Vector3d origin = attachment_origin(solved_[static_cast<std::size_t>(i)], c ? &c->curve : nullptr);
    const Plane plane = sheet_plane_near(solved_[static_cast<std::size_t>(m)], origin);
    result.mirror_planes.push_back(plane);
    std::map<int, int> copy_of;  // primitive index -> part index of its copy
    for (const auto& [v, from] : graph_.attached(i, m)) {
      if (!a.with_attached && v != i) continue;
      Part part = result.parts[static_cast<std::size_t>(v)];
      part.mirror = static_cast<int>(k);
      part.V = reflect_across(part.V, plane);
      const Faces F = part.F;
      part.F.col(1) = F.col(2);
      part.F.col(2) = F.col(1);
      part.spine = reflect_across(part.spine, plane);
      part.symmetry.point = reflect_across(part.symmetry.point, plane);
      part.symmetry.normal = part.symmetry.normal - 2.0 * part.symmetry.normal.dot(plane.normal) * plane.normal;
      part.parent = from < 0 ? m : copy_of.at(from);
      const int self = static_cast<int>(result.parts.size());
      copy_of[v] = self;
      // The joint to the parent, mirrored: the copy meets its parent where
      // the original meets its neighbour toward n (or m).
      const int neighbour = from < 0 ? m : from;
      const Connection* link = graph_.between(ann_.connections, v, neighbour);
      const Vector3d joint = attachment_origin(solved_[static_cast<std::size_t>(v)], link ? &link->curve : nullptr);
      result.joints.push_back({part.parent, self, reflect_across(joint, plane)});
      result.parts.push_back(std::move(part));
    }
  }

  const Model& model_;
  const SurfaceOptions& options_;
  const std::map<int, std::shared_ptr<Entry>>& cache_;
  CancelToken* cancel_;  // nullptr: not cancellable
  const std::map<int, int> index_;  // primitive id -> position in the model
  const Annotations& ann_;
  const int n_;
  std::vector<Primitive> prims_;  // after same-scale and same-tilt
  std::vector<Solved> solved_;
  Graph graph_;  // the connection graph
  // Each primitive's parent in the connection walk and the connection to it; -1 for a root.
  std::vector<int> parent_, parent_connection_;
};

ModelBuilder::ModelBuilder(const SurfaceOptions& options) : options_(options) {
  validate_surface_options(options_);
}

void ModelBuilder::clear() { cache_.clear(); }

ModelResult build_model(const Model& model, const SurfaceOptions& options, CancelToken* cancel) {
  ModelBuilder builder(options);
  return builder.build(model, cancel);
}

// The annotations in the thesis's order (§3.5); the cache is replaced only
// when every stage succeeded.
ModelResult ModelBuilder::build(const Model& model, CancelToken* cancel) {
  validate_model(model);
  generated_ = 0;
  Pass pass(model, options_, cache_, cancel);
  pass.apply_same_scale();
  pass.apply_same_tilt();
  generated_ += pass.solve_primitives();
  pass.place_by_connections();
  pass.apply_same_length();
  generated_ += pass.mesh_scaled_primitives();
  pass.apply_alignments();
  ModelResult result = pass.original_parts();
  pass.apply_mirrors(result);
  concatenate_parts(result);
  cache_ = std::move(pass.next_cache);
  return result;
}

}  // namespace depict::annotate
