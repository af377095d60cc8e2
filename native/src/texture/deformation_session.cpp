#include "depict/texture/deformation_session.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <utility>

#include "depict/geometry/laplacian.h"
#include "depict/texture/errors.h"
#include "depict/texture/fold_repair.h"

namespace depict::texture {

using Kind = TextureError::Kind;

namespace {

constexpr double kWeightEpsilon = 1e-12;  // barycentric weights below this do not tie a corner
constexpr double kSamePointTolerance = 1e-9;

std::string id_text(ConstraintId id) { return "constraint " + std::to_string(id); }

// The constraint's surface point as sorted (vertex, weight) pairs, corners
// of weight ~0 dropped, so points on shared edges or vertices compare equal
// whichever face they were picked on.
std::vector<std::pair<int, double>> combination(const Faces& F, int face, const Eigen::Vector3d& w) {
  std::vector<std::pair<int, double>> c;
  for (int k = 0; k < 3; ++k)
    if (w(k) > kWeightEpsilon) c.emplace_back(F(face, k), w(k));
  std::sort(c.begin(), c.end());
  return c;
}

bool same_point(const std::vector<std::pair<int, double>>& a, const std::vector<std::pair<int, double>>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i].first != b[i].first || std::abs(a[i].second - b[i].second) > kSamePointTolerance) return false;
  return true;
}

}  // namespace

DeformationSession::DeformationSession(Patch patch, const Eigen::Ref<const TextureCoords>& rest_uv,
                                       const SessionOptions& options)
    : patch_(std::move(patch)), options_(options), metric_(options.metric), solver_(options.backend) {
  const int n = patch_.num_vertices();
  if (n == 0 || patch_.num_faces() == 0 || patch_.V.rows() != n || patch_.F.rows() != patch_.num_faces())
    throw TextureError(Kind::kInvalidArgument, "DeformationSession: the patch is empty or inconsistent (" +
                                                   std::to_string(n) + " vertices, V has " +
                                                   std::to_string(patch_.V.rows()) + " rows)");
  if (patch_.F.minCoeff() < 0 || patch_.F.maxCoeff() >= n)
    throw TextureError(Kind::kInvalidArgument, "DeformationSession: patch face index outside [0, " +
                                                   std::to_string(n) + ")");
  if (patch_.boundary.empty())
    throw TextureError(Kind::kInvalidArgument,
                       "DeformationSession: the patch has no boundary to fix (a closed surface is not a disk)");
  if (rest_uv.rows() != n || !rest_uv.allFinite())
    throw TextureError(Kind::kInvalidArgument, "DeformationSession: rest texture coordinates must be " +
                                                   std::to_string(n) + " by 2 and finite, got " +
                                                   std::to_string(rest_uv.rows()) + " by 2");
  if (!(options_.residual_tolerance > 0.0))
    throw TextureError(Kind::kInvalidArgument, "DeformationSession: residual_tolerance must be positive");
  rest_ = rest_uv;
  uv_ = rest_;
  boundary_ = patch_.boundary_mask();
  glue_count_.assign(static_cast<std::size_t>(n), 0);
  fixed_delta_ = TextureCoords::Zero(n, 2);
  const Eigen::Vector2d extent = rest_.colwise().maxCoeff() - rest_.colwise().minCoeff();
  scale_ = std::max(extent.norm(), 1e-300);

  if (metric_ == RestMetric::kTexture) {
    const int flipped = count_flipped_triangles(patch_.F, rest_);
    if (flipped > 0)
      throw TextureError(Kind::kFoldedTexture, "DeformationSession: " + std::to_string(flipped) +
                                                   " rest texture triangles are flipped or degenerate");
  }
  frozen_ = TextureCoords::Zero(n, 2);
  set_metric();
  solver_.set_two_thread_entries(options_.two_thread_entries);
  refactor_with(glue_count_, fixed_delta_, frozen_, {});
}

void DeformationSession::set_metric() {
  const Vertices metric_V = metric_ == RestMetric::kSurface ? patch_.V : lift_to_plane(rest_);
  SparseMatrix L = geometry::cotan_laplacian(metric_V, patch_.F);
  Eigen::VectorXd areas = geometry::mixed_voronoi_areas(metric_V, patch_.F);
  if (!(areas.minCoeff() > 0.0) || !areas.allFinite())
    throw TextureError(Kind::kInvalidArgument,
                       "DeformationSession: a patch vertex has zero mixed area (degenerate triangles)");
  L_ = std::move(L);
  areas_ = std::move(areas);
}

SparseMatrix DeformationSession::energy_matrix() const {
  const Vertices metric_V = metric_ == RestMetric::kSurface ? patch_.V : lift_to_plane(rest_);
  return deformation_energy_matrix(options_.energy, metric_V, patch_.F, patch_.boundary);
}

void DeformationSession::refactor_with(const std::vector<int>& glue_count, const TextureCoords& fixed_delta,
                                       const TextureCoords& frozen, const std::vector<Constraint>& constraints) {
  const int n = patch_.num_vertices();
  repair_Q_valid_ = false;
  auto is_fixed = [&](Eigen::Index v) { return boundary_[v] || glue_count[v] > 0; };
  std::vector<ConstraintRow> rows;
  Eigen::MatrixXd values(static_cast<Eigen::Index>(constraints.size()), 2);
  for (std::size_t i = 0; i < constraints.size(); ++i) {
    const Row r = make_row(constraints[i], glue_count, fixed_delta);
    rows.push_back(r.row);
    values.row(static_cast<Eigen::Index>(i)) = r.value;
  }
  // -L with fixed rows and columns replaced by identity ones, keeping the
  // pattern (and so the symbolic analysis) for every glue state.
  SparseMatrix F = -L_;
  for (Eigen::Index j = 0; j < F.outerSize(); ++j)
    for (SparseMatrix::InnerIterator it(F, j); it; ++it)
      if (is_fixed(it.row()) || is_fixed(j)) it.valueRef() = it.row() == j ? 1.0 : 0.0;
  // L delta over the fixed columns only (fixed_delta is zero on free rows).
  const Eigen::MatrixXd fixed_part = L_ * Eigen::MatrixXd(fixed_delta);
  Eigen::MatrixXd B(n, 2);
  if (options_.energy == DeformationEnergy::kBending) {
    // Q_ff delta_f = F W r - g with r = fixed_part (free rows), W = diag(1/A)
    // and g = L_fG W_G b_G from the frozen bending values b.
    Eigen::MatrixXd weighted = Eigen::MatrixXd::Zero(n, 2);
    for (int v = 0; v < n; ++v) {
      if (!is_fixed(v))
        weighted.row(v) = fixed_part.row(v) / areas_(v);
      else if (glue_count[v] > 0)
        weighted.row(v) = frozen.row(v) / areas_(v);
    }
    const Eigen::MatrixXd pushed = L_ * weighted;
    Eigen::VectorXd d = areas_;
    for (int v = 0; v < n; ++v) {
      if (is_fixed(v)) {
        B.row(v) = fixed_delta.row(v);
        d(v) = 1.0;
      } else {
        B.row(v) = -pushed.row(v);
      }
    }
    solver_.refactorize_product(F, d, B, rows, values);
  } else {
    // -L_ff delta_f = L_fG delta_G.
    for (int v = 0; v < n; ++v) {
      if (is_fixed(v))
        B.row(v) = fixed_delta.row(v);
      else
        B.row(v) = fixed_part.row(v);
    }
    solver_.refactorize(F, B, rows, values);
  }
}

DeformationSession::Constraint DeformationSession::make_constraint(ConstraintId id, const SurfacePoint& point,
                                                                   const Eigen::Vector2d& texture_point,
                                                                   ConstraintKind kind) const {
  if (point.face < 0) throw TextureError(Kind::kInvalidArgument, "constraint: the pick missed the mesh (face -1)");
  const int f = patch_.local_face(point.face);
  if (f < 0)
    throw TextureError(Kind::kPickOutsidePatch, "constraint: face " + std::to_string(point.face) +
                                                    " is outside the texture's patch");
  if (!texture_point.allFinite())
    throw TextureError(Kind::kInvalidArgument, "constraint: texture point must be finite");
  Constraint c;
  c.info.id = id;
  c.info.kind = kind;
  c.info.point.face = point.face;
  c.info.point.barycentric = checked_barycentric({f, point.barycentric}, patch_.num_faces(), "constraint");
  c.info.texture_point = texture_point;
  c.info.held_point = texture_point;
  c.local_face = f;
  return c;
}

DeformationSession::Row DeformationSession::make_row(const Constraint& c, const std::vector<int>& glue_count,
                                                     const TextureCoords& fixed_delta) const {
  Row r;
  Eigen::RowVector2d known = Eigen::RowVector2d::Zero();
  bool glued_corner = false;
  for (int k = 0; k < 3; ++k) {
    const int v = patch_.F(c.local_face, k);
    const double w = c.info.point.barycentric(k);
    known += w * rest_.row(v);
    if (boundary_[v] || glue_count[v] > 0) {
      known += w * fixed_delta.row(v);
      glued_corner = glued_corner || (glue_count[v] > 0 && w > kWeightEpsilon);
    } else if (w > kWeightEpsilon) {
      r.row.index.push_back(v);
      r.row.weight.push_back(w);
    }  // else w ~ 0: the point is on the opposite edge, the corner is not tied
  }
  if (r.row.index.empty()) {
    if (glued_corner)
      throw TextureError(Kind::kConstraintInsideGlue, id_text(c.info.id) + " on face " +
                                                          std::to_string(c.info.point.face) +
                                                          " lies inside glue: every corner is glued or fixed");
    throw TextureError(Kind::kConstraintOnBoundary, id_text(c.info.id) + " on face " +
                                                        std::to_string(c.info.point.face) +
                                                        " lies on the patch boundary, which is fixed");
  }
  r.value = c.info.texture_point.transpose() - known;
  return r;
}

void DeformationSession::check_not_coincident(const Constraint& c, const std::vector<int>& skip_slots) const {
  const auto mine = combination(patch_.F, c.local_face, c.info.point.barycentric);
  for (std::size_t s = 0; s < constraints_.size(); ++s) {
    if (std::find(skip_slots.begin(), skip_slots.end(), static_cast<int>(s)) != skip_slots.end()) continue;
    const Constraint& o = constraints_[s];
    if (!same_point(mine, combination(patch_.F, o.local_face, o.info.point.barycentric))) continue;
    const double gap = (o.info.texture_point - c.info.texture_point).norm();
    if (gap <= options_.residual_tolerance * scale_)
      throw TextureError(Kind::kDuplicateConstraint, "duplicate constraint: " + id_text(o.info.id) +
                                                         " already holds this texture point at this surface point");
    std::ostringstream msg;
    msg << "contradictory constraint: " << id_text(o.info.id) << " holds this surface point at texture point ("
        << o.info.texture_point.x() << ", " << o.info.texture_point.y() << "), not (" << c.info.texture_point.x()
        << ", " << c.info.texture_point.y() << ")";
    throw TextureError(Kind::kContradictoryConstraint, msg.str());
  }
}

bool DeformationSession::update(int repair_iterations, int descent_steps, bool keep_uv) {
  Eigen::MatrixXd X = solver_.solve();
  TextureCoords uv = rest_;
  uv += X;
  for (int v = 0; v < patch_.num_vertices(); ++v)
    if (fixed(v)) uv.row(v) = rest_.row(v) + fixed_delta_.row(v);
  double worst = 0.0;
  for (const Constraint& c : constraints_) {
    Eigen::Vector2d p = Eigen::Vector2d::Zero();
    for (int k = 0; k < 3; ++k) p += c.info.point.barycentric(k) * uv.row(patch_.F(c.local_face, k)).transpose();
    worst = std::max(worst, (p - c.info.texture_point).norm());
  }
  if (!(worst <= options_.residual_tolerance * scale_)) return false;
  if (keep_uv) return true;
  fold_report_ = {};
  fold_report_.linear_flips = static_cast<int>(flipped_triangles(patch_.F, uv).size());
  if (fold_report_.linear_flips > 0 && repair_iterations > 0) uv = repair(uv, repair_iterations, descent_steps);
  uv_ = std::move(uv);
  for (Constraint& c : constraints_) {
    c.info.held_point.setZero();
    for (int k = 0; k < 3; ++k)
      c.info.held_point += c.info.point.barycentric(k) * uv_.row(patch_.F(c.local_face, k)).transpose();
    c.info.clamped = (c.info.held_point - c.info.texture_point).norm() > options_.residual_tolerance * scale_;
    if (!c.info.clamped) c.info.held_point = c.info.texture_point;
  }
  return true;
}

const SparseMatrix& DeformationSession::repair_matrix() const {
  if (repair_Q_valid_) return repair_Q_;
  const int n = patch_.num_vertices();
  // The energy of the free displacements (boundary terms dropped):
  // bending F diag(1/A) F = M^T M with M = diag(1/sqrt(A)) L_ff, harmonic
  // F = -L_ff; zero rows and columns for fixed vertices.
  std::vector<Eigen::Triplet<double>> t;
  for (Eigen::Index j = 0; j < L_.outerSize(); ++j)
    for (SparseMatrix::InnerIterator it(L_, j); it; ++it) {
      const int i = static_cast<int>(it.row());
      if (fixed(i) || fixed(static_cast<int>(j))) continue;
      const double value = options_.energy == DeformationEnergy::kBending ? it.value() / std::sqrt(areas_(i))
                                                                          : -it.value();
      t.emplace_back(i, static_cast<int>(j), value);
    }
  SparseMatrix M(n, n);
  M.setFromTriplets(t.begin(), t.end());
  const SparseMatrix Qn =
      options_.energy == DeformationEnergy::kBending ? SparseMatrix(SparseMatrix(M.transpose()) * M) : M;
  t.clear();
  t.reserve(static_cast<std::size_t>(2 * Qn.nonZeros()));
  for (Eigen::Index j = 0; j < Qn.outerSize(); ++j)
    for (SparseMatrix::InnerIterator it(Qn, j); it; ++it)
      for (int c = 0; c < 2; ++c)
        t.emplace_back(static_cast<int>(it.row()) + c * n, static_cast<int>(j) + c * n, it.value());
  repair_Q_.resize(2 * n, 2 * n);
  repair_Q_.setFromTriplets(t.begin(), t.end());
  repair_Q_valid_ = true;
  return repair_Q_;
}

TextureCoords DeformationSession::repair(const TextureCoords& linear, int iterations, int descent_steps) {
  const int n = patch_.num_vertices();
  TextureCoords start = uv_;
  for (int v = 0; v < n; ++v)
    if (fixed(v)) start.row(v) = linear.row(v);
  if (!flipped_triangles(patch_.F, start).empty()) return linear;  // no fold-free start
  FoldRepairProblem p;
  p.F = patch_.F;
  p.target = linear;
  // The barrier acts on a triangle squeezed to a tenth of its rest area,
  // however small that is.
  const Eigen::VectorXd rest_area = signed_double_areas(patch_.F, rest_).cwiseAbs();
  p.reference_area = rest_area.cwiseMax(1e-12 * rest_area.mean());
  p.fixed.resize(static_cast<std::size_t>(n));
  for (int v = 0; v < n; ++v) p.fixed[v] = fixed(v) ? 1 : 0;
  p.values.resize(static_cast<Eigen::Index>(constraints_.size()), 2);
  for (std::size_t j = 0; j < constraints_.size(); ++j) {
    const Constraint& c = constraints_[j];
    ConstraintRow row;
    for (int k = 0; k < 3; ++k) {
      row.index.push_back(patch_.F(c.local_face, k));
      row.weight.push_back(c.info.point.barycentric(k));
    }
    p.rows.push_back(std::move(row));
    p.values.row(static_cast<Eigen::Index>(j)) = c.info.texture_point.transpose();
  }
  FoldRepairOptions o;
  o.max_iterations = iterations;
  o.max_descent_steps = descent_steps;
  FoldRepairResult r = repair_folds(p, repair_matrix(), start, o);
  fold_report_.repaired = true;
  fold_report_.converged = r.converged;
  fold_report_.iterations = r.iterations;
  fold_report_.region_vertices = r.region_vertices;
  return std::move(r.uv);
}

double DeformationSession::residual() const {
  double worst = 0.0;
  for (const Constraint& c : constraints_) {
    Eigen::Vector2d p = Eigen::Vector2d::Zero();
    for (int k = 0; k < 3; ++k) p += c.info.point.barycentric(k) * uv_.row(patch_.F(c.local_face, k)).transpose();
    worst = std::max(worst, (p - c.info.held_point).norm());
  }
  return worst / scale_;
}

std::vector<int> DeformationSession::flipped_faces() const { return flipped_triangles(patch_.F, uv_); }

bool DeformationSession::clamped() const {
  return std::any_of(constraints_.begin(), constraints_.end(), [](const Constraint& c) { return c.info.clamped; });
}

int DeformationSession::slot_of(ConstraintId id) const {
  for (std::size_t s = 0; s < constraints_.size(); ++s)
    if (constraints_[s].info.id == id) return static_cast<int>(s);
  throw TextureError(Kind::kUnknownId, "no " + id_text(id) + " in this session");
}

Eigen::Vector2d DeformationSession::uv_at(const SurfacePoint& point) const {
  if (point.face < 0) throw TextureError(Kind::kInvalidArgument, "uv_at: the pick missed the mesh (face -1)");
  const int f = patch_.local_face(point.face);
  if (f < 0)
    throw TextureError(Kind::kPickOutsidePatch,
                       "uv_at: face " + std::to_string(point.face) + " is outside the texture's patch");
  const Eigen::Vector3d w = checked_barycentric({f, point.barycentric}, patch_.num_faces(), "uv_at");
  Eigen::Vector2d p = Eigen::Vector2d::Zero();
  for (int k = 0; k < 3; ++k) p += w(k) * uv_.row(patch_.F(f, k)).transpose();
  return p;
}

ConstraintId DeformationSession::add_constraint(const SurfacePoint& point, ConstraintKind kind) {
  return add_constraint(point, uv_at(point), kind);
}

ConstraintId DeformationSession::add_constraint(const SurfacePoint& point, const Eigen::Vector2d& texture_point,
                                                ConstraintKind kind) {
  const Constraint c = make_constraint(next_constraint_, point, texture_point, kind);
  const Row r = make_row(c, glue_count_, fixed_delta_);
  check_not_coincident(c, {});
  solver_.add(r.row, r.value);
  constraints_.push_back(c);
  if (!update()) {
    solver_.remove(solver_.num_constraints() - 1);
    constraints_.pop_back();
    throw TextureError(Kind::kTooManyConstraints,
                       id_text(c.info.id) + " cannot be met to the residual tolerance: it is too close to "
                                            "other constraints (nearly dependent)");
  }
  return next_constraint_++;
}

void DeformationSession::move_constraint(ConstraintId id, const SurfacePoint& point) {
  move_constraints({id}, {point});
}

void DeformationSession::move_constraints(const std::vector<ConstraintId>& ids,
                                          const std::vector<SurfacePoint>& points) {
  if (ids.size() != points.size())
    throw TextureError(Kind::kInvalidArgument, "move_constraints: " + std::to_string(ids.size()) + " ids but " +
                                                   std::to_string(points.size()) + " points");
  std::vector<int> slots;
  std::vector<Constraint> moved;
  std::vector<ConstraintRow> rows;
  Eigen::MatrixXd values(static_cast<Eigen::Index>(ids.size()), 2);
  for (std::size_t i = 0; i < ids.size(); ++i) {
    const int s = slot_of(ids[i]);
    if (std::find(slots.begin(), slots.end(), s) != slots.end())
      throw TextureError(Kind::kInvalidArgument, "move_constraints: " + id_text(ids[i]) + " given twice");
    slots.push_back(s);
    const Constraint& old = constraints_[s];
    moved.push_back(make_constraint(old.info.id, points[i], old.info.texture_point, old.info.kind));
    const Row r = make_row(moved.back(), glue_count_, fixed_delta_);
    rows.push_back(r.row);
    values.row(static_cast<Eigen::Index>(i)) = r.value;
  }
  for (std::size_t i = 0; i < moved.size(); ++i) {
    check_not_coincident(moved[i], slots);
    const auto mine = combination(patch_.F, moved[i].local_face, moved[i].info.point.barycentric);
    for (std::size_t j = 0; j < i; ++j)
      if (same_point(mine, combination(patch_.F, moved[j].local_face, moved[j].info.point.barycentric)))
        throw TextureError(Kind::kContradictoryConstraint, "move_constraints: " + id_text(moved[i].info.id) +
                                                               " and " + id_text(moved[j].info.id) +
                                                               " would share one surface point");
  }
  std::vector<ConstraintRow> old_rows;
  Eigen::MatrixXd old_values(values.rows(), 2);
  std::vector<Constraint> old_constraints;
  for (std::size_t i = 0; i < slots.size(); ++i) {
    const Row r = make_row(constraints_[slots[i]], glue_count_, fixed_delta_);
    old_rows.push_back(r.row);
    old_values.row(static_cast<Eigen::Index>(i)) = r.value;
    old_constraints.push_back(constraints_[slots[i]]);
  }
  solver_.replace(slots, rows, values);
  for (std::size_t i = 0; i < slots.size(); ++i) constraints_[slots[i]] = moved[i];
  if (!update()) {
    solver_.replace(slots, old_rows, old_values);
    for (std::size_t i = 0; i < slots.size(); ++i) constraints_[slots[i]] = old_constraints[i];
    throw TextureError(Kind::kTooManyConstraints,
                       "move_constraints: the moved constraints cannot be met to the residual tolerance: they "
                       "are too close to other constraints");
  }
}

void DeformationSession::set_texture_point(ConstraintId id, const Eigen::Vector2d& texture_point) {
  const int s = slot_of(id);
  Constraint c = constraints_[s];
  if (!texture_point.allFinite())
    throw TextureError(Kind::kInvalidArgument, "set_texture_point: texture point must be finite");
  const Constraint old = c;
  c.info.texture_point = texture_point;
  const Row r = make_row(c, glue_count_, fixed_delta_);
  const Row old_r = make_row(old, glue_count_, fixed_delta_);
  solver_.set_value(s, r.value);
  constraints_[s] = c;
  if (!update()) {
    solver_.set_value(s, old_r.value);
    constraints_[s] = old;
    throw TextureError(Kind::kTooManyConstraints, "set_texture_point: cannot meet the residual tolerance");
  }
}

void DeformationSession::release(ConstraintId id) {
  const int s = slot_of(id);
  const Constraint old = constraints_[s];
  constraints_[s].info.kind = ConstraintKind::kPushpin;
  if (!fold_report_.repaired && !old.info.clamped) return;
  // Settle the repair; a clamped constraint becomes a pushpin where it is held.
  Constraint& c = constraints_[s];
  c.info.texture_point = c.info.held_point;
  c.info.clamped = false;
  solver_.set_value(s, make_row(c, glue_count_, fixed_delta_).value);
  if (!update(options_.release_repair_iterations, options_.release_repair_iterations)) {
    solver_.set_value(s, make_row(old, glue_count_, fixed_delta_).value);
    constraints_[s] = old;
    constraints_[s].info.kind = ConstraintKind::kPushpin;
  }
}

void DeformationSession::remove_constraint(ConstraintId id) {
  const int s = slot_of(id);
  solver_.remove(s);
  constraints_[s] = constraints_.back();
  constraints_.pop_back();
  // Fewer constraints can only be easier to meet; update() cannot fail on
  // a subset of satisfiable, independent rows beyond rounding.
  update();
}

std::vector<ConstraintInfo> DeformationSession::constraints() const {
  std::vector<ConstraintInfo> out;
  out.reserve(constraints_.size());
  for (const Constraint& c : constraints_) out.push_back(c.info);
  return out;
}

ConstraintInfo DeformationSession::constraint(ConstraintId id) const { return constraints_[slot_of(id)].info; }

GlueId DeformationSession::glue(const std::vector<int>& mesh_faces, std::vector<ConstraintId>* absorbed,
                                const TextureCoords* at_uv, const TextureCoords* frozen_bending) {
  const int n = patch_.num_vertices();
  if (at_uv != nullptr && (at_uv->rows() != n || !at_uv->allFinite()))
    throw TextureError(Kind::kInvalidArgument, "glue: texture coordinates must be " + std::to_string(n) +
                                                   " by 2 and finite, got " + std::to_string(at_uv->rows()) +
                                                   " by 2");
  if (frozen_bending != nullptr && (frozen_bending->rows() != n || !frozen_bending->allFinite()))
    throw TextureError(Kind::kInvalidArgument, "glue: frozen bending values must be " + std::to_string(n) +
                                                   " by 2 and finite, got " +
                                                   std::to_string(frozen_bending->rows()) + " by 2");
  std::vector<int> verts;
  for (int mf : mesh_faces) {
    const int f = patch_.local_face(mf);
    if (f < 0) continue;
    for (int k = 0; k < 3; ++k) verts.push_back(patch_.F(f, k));
  }
  std::sort(verts.begin(), verts.end());
  verts.erase(std::unique(verts.begin(), verts.end()), verts.end());

  std::vector<int> glue_count = glue_count_;
  TextureCoords fixed_delta = fixed_delta_;
  TextureCoords frozen = frozen_;
  const TextureCoords delta = (at_uv != nullptr ? *at_uv : uv_) - rest_;
  const Eigen::MatrixXd bending =
      frozen_bending != nullptr ? Eigen::MatrixXd(*frozen_bending) : Eigen::MatrixXd(L_ * Eigen::MatrixXd(delta));
  for (int v : verts) {
    if (!boundary_[v] && glue_count[v] == 0) {
      fixed_delta.row(v) = delta.row(v);
      if (options_.energy == DeformationEnergy::kBending) frozen.row(v) = bending.row(v);
    }
    ++glue_count[v];
  }
  std::vector<Constraint> kept;
  std::vector<ConstraintId> gone;
  for (const Constraint& c : constraints_) {
    try {
      make_row(c, glue_count, fixed_delta);
      kept.push_back(c);
    } catch (const TextureError& e) {
      if (c.info.kind == ConstraintKind::kLive)
        throw TextureError(Kind::kConstraintInsideGlue, std::string("glue would cover live ") + e.what() +
                                                            "; release it first");
      gone.push_back(c.info.id);
    }
  }
  try {
    refactor_with(glue_count, fixed_delta, frozen, kept);
  } catch (...) {
    refactor_with(glue_count_, fixed_delta_, frozen_, constraints_);
    throw;
  }
  std::swap(glue_count_, glue_count);
  std::swap(fixed_delta_, fixed_delta);
  std::swap(frozen_, frozen);
  std::swap(constraints_, kept);
  // Gluing where the texture is moves nothing: the glued vertices are fixed
  // where they are, and uv_ (a linear solve, which the frozen bending values
  // keep, or a fold repair) stays; only the new system is checked. Glue at
  // saved coordinates (at_uv) solves for the texture they hold.
  const bool in_place = at_uv == nullptr;
  if (!(in_place ? update(0, 0, true) : update())) {
    std::swap(glue_count_, glue_count);
    std::swap(fixed_delta_, fixed_delta);
    std::swap(frozen_, frozen);
    std::swap(constraints_, kept);
    refactor_with(glue_count_, fixed_delta_, frozen_, constraints_);
    if (!in_place) update();
    throw TextureError(Kind::kTooManyConstraints, "glue: the constraints cannot be met to the residual "
                                                  "tolerance with these vertices glued");
  }
  const GlueId id = next_glue_++;
  glue_[id] = std::move(verts);
  if (absorbed != nullptr) absorbed->insert(absorbed->end(), gone.begin(), gone.end());
  return id;
}

void DeformationSession::unglue(GlueId id) {
  const auto it = glue_.find(id);
  if (it == glue_.end()) throw TextureError(Kind::kUnknownId, "no glue " + std::to_string(id) + " in this session");
  std::vector<int> glue_count = glue_count_;
  TextureCoords fixed_delta = fixed_delta_;
  TextureCoords frozen = frozen_;
  for (int v : it->second)
    if (--glue_count[v] == 0 && !boundary_[v]) {
      fixed_delta.row(v).setZero();
      frozen.row(v).setZero();
    }
  try {
    refactor_with(glue_count, fixed_delta, frozen, constraints_);
  } catch (...) {
    refactor_with(glue_count_, fixed_delta_, frozen_, constraints_);
    throw;
  }
  std::swap(glue_count_, glue_count);
  std::swap(fixed_delta_, fixed_delta);
  std::swap(frozen_, frozen);
  if (!update()) {
    std::swap(glue_count_, glue_count);
    std::swap(fixed_delta_, fixed_delta);
    std::swap(frozen_, frozen);
    refactor_with(glue_count_, fixed_delta_, frozen_, constraints_);
    update();
    throw TextureError(Kind::kTooManyConstraints, "unglue: the constraints cannot be met to the residual tolerance");
  }
  glue_.erase(it);
}

std::vector<char> DeformationSession::glued_mask() const {
  std::vector<char> mask(glue_count_.size());
  for (std::size_t v = 0; v < mask.size(); ++v) mask[v] = glue_count_[v] > 0 ? 1 : 0;
  return mask;
}

std::vector<GlueId> DeformationSession::glue_ids() const {
  std::vector<GlueId> ids;
  for (const auto& [id, verts] : glue_) ids.push_back(id);
  return ids;
}

void DeformationSession::make_plastic() {
  for (const Constraint& c : constraints_)
    if (c.info.kind == ConstraintKind::kLive)
      throw TextureError(Kind::kLiveConstraints, "make_plastic: release live " + id_text(c.info.id) + " first");
  const int flipped = count_flipped_triangles(patch_.F, uv_);
  if (flipped > 0)
    throw TextureError(Kind::kFoldedTexture, "make_plastic: " + std::to_string(flipped) +
                                                 " texture triangles are flipped or degenerate; remove the pins "
                                                 "that fold the texture first");
  const TextureCoords zero = TextureCoords::Zero(patch_.num_vertices(), 2);
  TextureCoords old_rest = uv_;
  std::swap(old_rest, rest_);
  const RestMetric old_metric = metric_;
  SparseMatrix old_L = L_;
  Eigen::VectorXd old_areas = areas_;
  metric_ = RestMetric::kTexture;
  try {
    set_metric();
    refactor_with(glue_count_, zero, zero, {});
  } catch (...) {
    std::swap(old_rest, rest_);
    metric_ = old_metric;
    L_ = std::move(old_L);
    areas_ = std::move(old_areas);
    refactor_with(glue_count_, fixed_delta_, frozen_, constraints_);
    throw;
  }
  fixed_delta_ = zero;
  frozen_ = zero;
  constraints_.clear();
  fold_report_ = {};
  ++plastic_conversions_;
  // The new rest state is the current one: the displacement is zero.
  uv_ = rest_;
}

}  // namespace depict::texture
