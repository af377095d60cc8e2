#include "depict/shading/stroke_solver.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <exception>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "curve_distance.h"
#include "depict/geometry/laplacian.h"
#include "depict/shading/stroke_error.h"
#include "depict/solver/system_factorizations.h"
#include "depict/solver/sparse_factorization.h"
#include "depict/solver/thread_limits.h"

namespace depict::shading {
namespace {

using geometry::Faces;
using geometry::SparseMatrix;
using geometry::Vertices;
using Triplet = Eigen::Triplet<double>;

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

Eigen::Vector3d row3(const Eigen::Ref<const Vertices>& V, int i) { return V.row(i).transpose(); }

int find_root(std::vector<int>& parent, int x) {
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];
    x = parent[x];
  }
  return x;
}

}  // namespace

Eigen::VectorXd image_distances(const Eigen::Ref<const Vertices>& V, const Camera& camera,
                                const Eigen::Ref<const Curve2>& curve, double cutoff) {
  Eigen::VectorXd dist = Eigen::VectorXd::Constant(V.rows(), std::numeric_limits<double>::infinity());
  const detail::CurveDistance distance(curve, std::isfinite(cutoff) ? std::max(4.0, cutoff / 4.0) : 16.0);
  for (Eigen::Index v = 0; v < V.rows(); ++v) {
    const Eigen::Vector3d x = V.row(v).transpose();
    if (camera.projection == Projection::kPerspective && !(camera.depth(x) > 0.0)) continue;
    dist[v] = distance(camera.project(x), cutoff);
  }
  return dist;
}

Eigen::VectorXd stroke_weights(const Eigen::Ref<const Eigen::VectorXd>& distances,
                               const geometry::MeshTopology& topology, const WeightProfile& profile) {
  topology.require_size(distances.size(), topology.num_faces(), "stroke_weights");
  const double half = profile.width / 2.0;
  Eigen::VectorXd g(distances.size());
  for (Eigen::Index i = 0; i < distances.size(); ++i) {
    const double ri = distances[i];
    double lo = ri, hi = ri;
    double best = std::isfinite(ri) ? profile(ri) : 1.0;
    for (int j : topology.neighbours(static_cast<int>(i))) {
      const double rm = 0.5 * (ri + distances[j]);
      if (!std::isfinite(rm)) continue;
      lo = std::min(lo, rm);
      hi = std::max(hi, rm);
      best = std::min(best, profile(rm));
    }
    if (lo <= half && half <= hi) best = std::min(best, profile(half));
    g[i] = best;
  }
  return g;
}

std::vector<int> region_of_interest(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F,
                                    const geometry::MeshTopology& topology, const Camera& camera,
                                    const Eigen::Ref<const Curve2>& curve, const std::vector<int>& seeds,
                                    const std::vector<bool>& frozen, const RegionOptions& options) {
  const int n = static_cast<int>(V.rows());
  topology.require_size(n, F.rows(), "region_of_interest");
  if (!frozen.empty() && static_cast<int>(frozen.size()) != n) {
    throw std::invalid_argument("region_of_interest: frozen must have #V = " + std::to_string(n) +
                                " entries or none, got " + std::to_string(frozen.size()));
  }
  const auto is_frozen = [&](int v) { return !frozen.empty() && frozen[v]; };
  std::vector<char> in(n, 0);
  const bool limited = options.radius < 1e299;
  const Eigen::VectorXd dist = limited ? image_distances(V, camera, curve, options.radius) : Eigen::VectorXd();
  for (int v = 0; v < n; ++v) {
    const Eigen::Vector3d x = row3(V, v);
    if (camera.projection == Projection::kPerspective && !(camera.depth(x) > 0.0)) continue;
    if (limited && !(dist[v] <= options.radius)) continue;
    if (is_frozen(v)) continue;
    in[v] = 1;
  }
  // Back-facing faces touching the candidate region, grouped into
  // components through shared vertices.
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<int> back_faces;
  double front_area = 0.0;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const int a = F(f, 0), b = F(f, 1), c = F(f, 2);
    if (!in[a] && !in[b] && !in[c]) continue;
    const Eigen::Vector3d pa = row3(V, a), pb = row3(V, b), pc = row3(V, c);
    const double area = 0.5 * (pb - pa).cross(pc - pa).norm();
    const Eigen::Vector2d qa = camera.project(pa), qb = camera.project(pb), qc = camera.project(pc);
    const Eigen::Vector2d e1 = qb - qa, e2 = qc - qa;
    const bool front = e1.x() * e2.y() - e1.y() * e2.x() > 0.0;
    if (front) {
      front_area += area;
    } else {
      back_faces.push_back(static_cast<int>(f));
      parent[find_root(parent, b)] = find_root(parent, a);
      parent[find_root(parent, c)] = find_root(parent, a);
    }
  }
  std::vector<double> component_area(n, 0.0);
  for (int f : back_faces) {
    const Eigen::Vector3d pa = row3(V, F(f, 0)), pb = row3(V, F(f, 1)), pc = row3(V, F(f, 2));
    component_area[find_root(parent, F(f, 0))] += 0.5 * (pb - pa).cross(pc - pa).norm();
  }
  for (int f : back_faces) {
    if (component_area[find_root(parent, F(f, 0))] < options.back_facing_area_fraction * front_area) continue;
    for (int k = 0; k < 3; ++k) in[F(f, k)] = 0;
  }
  for (int s : seeds) {
    if (s < 0 || s >= n) throw std::invalid_argument("region_of_interest: seed out of range");
    if (!is_frozen(s)) in[s] = 1;
  }
  // Keep what is connected to a seed.
  std::vector<char> reached(n, 0);
  std::vector<int> queue;
  for (int s : seeds) {
    if (in[s] && !reached[s]) {
      reached[s] = 1;
      queue.push_back(s);
    }
  }
  for (std::size_t i = 0; i < queue.size(); ++i) {
    for (const int u : topology.neighbours(queue[i])) {
      if (in[u] && !reached[u]) {
        reached[u] = 1;
        queue.push_back(u);
      }
    }
  }
  std::sort(queue.begin(), queue.end());
  return queue;
}

struct StrokeSolver::Data {
  Data(SolveMode solve_mode, solver::FactorizationScheme scheme) : mode(solve_mode), factors(2, scheme) {}
  SolveMode mode;
  Vertices V0;
  Eigen::Matrix3d to_camera = Eigen::Matrix3d::Identity();  // rows right, up, forward
  bool perspective = false;
  std::vector<int> roi;
  Eigen::VectorXi roi_index;  // #V -> position in roi or -1
  // Full constraint rows (tangent and point), N columns.
  SparseMatrix C_full;
  // The target of each full row: its kind and its index in the structure.
  enum class Source { kEdge, kPoint, kEndEdge };
  std::vector<std::pair<Source, int>> row_source;
  std::vector<Eigen::Vector3d> row_offset;    // camera-frame constant of each row
  std::size_t num_edges = 0, num_points = 0, num_end_edges = 0;
  double weight = 0.0;  // w_lsq / l^2
  // Orthographic: system kRightUp and kForward; perspective: one
  // interleaved system (kRightUp's slot).
  solver::SystemFactorizations factors;
  bool reused = false;
  bool ready = false;
  SolverTimings timings;
};

namespace {

constexpr int kRightUp = 0, kForward = 1;  // the ortho systems in Data::factors

// BLAS threads around every factorization and solve. The decoupled ortho
// systems are factored side by side on two threads; a multi-threaded BLAS
// under each would oversubscribe the cores (docs/performance.md: a 46k
// stroke 1.4 s with OpenBLAS's default threads, 0.75 s with one). Alone
// (preview, perspective) a factorization is no faster with two BLAS
// threads on these supernodes, and after a threaded call OpenBLAS's idle
// workers spin on sched_yield for a while: twice the CPU time for the same
// wall time.
constexpr int kStrokeBlasThreads = 1;

// Rows a_r over the N ROI unknowns with weights w_r: the energy
// sum_r w_r (a_r . x - b_r)^2, whose matrix is sum_r w_r a_r a_r^T.
class WeightedRows {
 public:
  void add(int column, double value) {
    column_.push_back(column);
    value_.push_back(value);
  }
  // Closes the row of the entries added since the last end_row().
  // right_up_only: a midpoint row, left out of the forward system.
  void end_row(double weight, bool right_up_only) {
    start_.push_back(static_cast<int>(column_.size()));
    weight_.push_back(weight);
    right_up_only_.push_back(right_up_only ? 1 : 0);
  }
  int rows() const { return static_cast<int>(weight_.size()); }
  int entries() const { return static_cast<int>(column_.size()); }
  double weight(int r) const { return weight_[static_cast<std::size_t>(r)]; }
  bool right_up_only(int r) const { return right_up_only_[static_cast<std::size_t>(r)] != 0; }
  // fn(column, value) for each entry of row r.
  template <class Fn>
  void for_each(int r, Fn&& fn) const {
    for (int k = start_[static_cast<std::size_t>(r)]; k < start_[static_cast<std::size_t>(r) + 1]; ++k) {
      fn(column_[static_cast<std::size_t>(k)], value_[static_cast<std::size_t>(k)]);
    }
  }
  // fn(column a, value a, column b, value b) for each ordered pair of row r's entries.
  template <class Fn>
  void for_each_pair(int r, Fn&& fn) const {
    for_each(r, [&](int a, double va) { for_each(r, [&](int b, double vb) { fn(a, va, b, vb); }); });
  }

 private:
  std::vector<int> start_{0};
  std::vector<int> column_;
  std::vector<double> value_;
  std::vector<double> weight_;
  std::vector<char> right_up_only_;
};

// The lower triangles (diagonal included) of the two orthographic systems
// of §2.6.2, in one pattern:
//   right_up = sum_r w_r a_r a_r^T + reg I
//   forward  = the same without the right_up_only rows, whose entries it
//              stores as explicit zeros
// reg = 1e-9 x the mean diagonal of forward without it (header: Tikhonov).
struct NormalMatrices {
  SparseMatrix right_up, forward;
};

NormalMatrices normal_matrices(const WeightedRows& rows, int N) {
  // Column view: the (row, value) pairs touching each unknown, rows ascending.
  std::vector<int> col_start(static_cast<std::size_t>(N) + 1, 0);
  for (int r = 0; r < rows.rows(); ++r) rows.for_each(r, [&](int c, double) { ++col_start[static_cast<std::size_t>(c) + 1]; });
  std::partial_sum(col_start.begin(), col_start.end(), col_start.begin());
  std::vector<int> col_row(static_cast<std::size_t>(rows.entries()));
  std::vector<double> col_value(col_row.size());
  {
    std::vector<int> fill(col_start.begin(), col_start.end() - 1);
    for (int r = 0; r < rows.rows(); ++r) {
      rows.for_each(r, [&](int c, double v) {
        const std::size_t k = static_cast<std::size_t>(fill[static_cast<std::size_t>(c)]++);
        col_row[k] = r;
        col_value[k] = v;
      });
    }
  }
  double diagonal_sum = 0.0;
  for (std::size_t k = 0; k < col_row.size(); ++k) {
    if (!rows.right_up_only(col_row[k])) diagonal_sum += rows.weight(col_row[k]) * col_value[k] * col_value[k];
  }
  const double reg = 1e-9 * diagonal_sum / N;

  // Column j of the lower triangle: sum over the rows r touching j of
  // w_r a_rj a_ri, for i >= j (Gustavson's product, one column at a time).
  std::vector<int> outer(static_cast<std::size_t>(N) + 1, 0), inner, seen(static_cast<std::size_t>(N), -1), column;
  std::vector<double> right_up, forward, sum_right_up(static_cast<std::size_t>(N)), sum_forward(static_cast<std::size_t>(N));
  for (int j = 0; j < N; ++j) {
    column.clear();
    const auto touch = [&](int i) {
      if (seen[static_cast<std::size_t>(i)] == j) return;
      seen[static_cast<std::size_t>(i)] = j;
      column.push_back(i);
      sum_right_up[static_cast<std::size_t>(i)] = 0.0;
      sum_forward[static_cast<std::size_t>(i)] = 0.0;
    };
    touch(j);
    for (int k = col_start[static_cast<std::size_t>(j)]; k < col_start[static_cast<std::size_t>(j) + 1]; ++k) {
      const int r = col_row[static_cast<std::size_t>(k)];
      const double wa = rows.weight(r) * col_value[static_cast<std::size_t>(k)];
      const bool in_forward = !rows.right_up_only(r);
      rows.for_each(r, [&](int i, double v) {
        if (i < j) return;
        touch(i);
        sum_right_up[static_cast<std::size_t>(i)] += wa * v;
        if (in_forward) sum_forward[static_cast<std::size_t>(i)] += wa * v;
      });
    }
    std::sort(column.begin(), column.end());
    for (int i : column) {
      const double diagonal = i == j ? reg : 0.0;
      inner.push_back(i);
      right_up.push_back(sum_right_up[static_cast<std::size_t>(i)] + diagonal);
      forward.push_back(sum_forward[static_cast<std::size_t>(i)] + diagonal);
    }
    outer[static_cast<std::size_t>(j) + 1] = static_cast<int>(inner.size());
  }
  const auto matrix = [&](const std::vector<double>& values) {
    SparseMatrix A(N, N);
    A.resizeNonZeros(static_cast<Eigen::Index>(inner.size()));
    std::copy(outer.begin(), outer.end(), A.outerIndexPtr());
    std::copy(inner.begin(), inner.end(), A.innerIndexPtr());
    std::copy(values.begin(), values.end(), A.valuePtr());
    return A;
  };
  return {matrix(right_up), matrix(forward)};
}

// Factors `first` as system kRightUp of `factors` and, if given, `second`
// as kForward (side by side on two threads), with one BLAS thread,
// after a symbolic analysis unless `first`'s pattern is the one analysed.
// Adds the wall-clock times to `timings`; returns whether the analysis was
// reused. Throws StrokeError kSolverFailure.
bool factor_systems(solver::SystemFactorizations& factors, const SparseMatrix& first, const SparseMatrix* second,
                    SolverTimings& timings) {
  const solver::ScopedBlasThreads single_blas(kStrokeBlasThreads);
  try {
    const bool reuse = factors.analyzed_for(first);
    if (!reuse) {
      const auto ta = std::chrono::steady_clock::now();
      factors.analyze(first);
      timings.analyze += seconds_since(ta);
    }
    const auto tf = std::chrono::steady_clock::now();
    if (!second) {
      factors.factorize(kRightUp, first);
    } else {
      std::exception_ptr second_error;
      std::thread second_thread([&] {
        try {
          factors.factorize(kForward, *second);
        } catch (...) {
          second_error = std::current_exception();
        }
      });
      try {
        factors.factorize(kRightUp, first);
      } catch (...) {
        second_thread.join();
        throw;
      }
      second_thread.join();
      if (second_error) std::rethrow_exception(second_error);
    }
    timings.factor += seconds_since(tf);
    return reuse;
  } catch (const solver::FactorizationError& e) {
    throw StrokeError(StrokeError::Kind::kSolverFailure,
                      std::string("The stroke's system could not be solved: ") + e.what());
  }
}

}  // namespace

StrokeSolver::StrokeSolver(SolveMode mode, solver::FactorizationScheme scheme)
    : data_(std::make_unique<Data>(mode, scheme)) {}
StrokeSolver::~StrokeSolver() = default;
StrokeSolver::StrokeSolver(StrokeSolver&&) noexcept = default;
StrokeSolver& StrokeSolver::operator=(StrokeSolver&&) noexcept = default;

bool StrokeSolver::ready() const { return data_->ready; }
const std::vector<int>& StrokeSolver::roi() const { return data_->roi; }
bool StrokeSolver::reused_analysis() const { return data_->reused; }
const SolverTimings& StrokeSolver::timings() const { return data_->timings; }

void StrokeSolver::precompute(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F,
                              const geometry::MeshTopology& topology, const Camera& camera,
                              const std::vector<int>& roi,
                              const Eigen::Ref<const Eigen::VectorXd>& weights,
                              const ConstraintStructure& structure) {
  const auto t0 = std::chrono::steady_clock::now();
  Data& d = *data_;
  d.ready = false;
  d.timings = {};
  const int n = static_cast<int>(V.rows());
  topology.require_size(n, F.rows(), "StrokeSolver::precompute");
  if (weights.size() != n) {
    throw std::invalid_argument("StrokeSolver::precompute: weights must have #V = " + std::to_string(n) +
                                " entries, got " + std::to_string(weights.size()));
  }
  if (structure.view_directions.size() != structure.edges.size()) {
    throw std::invalid_argument("StrokeSolver::precompute: one view direction per constrained edge");
  }
  if (roi.empty()) {
    throw StrokeError(StrokeError::Kind::kEmptyRegion,
                      "Nothing under the stroke may move: the region of interest is empty (is it frozen?).");
  }
  d.V0 = V;
  d.perspective = camera.projection == Projection::kPerspective;
  d.to_camera.row(0) = camera.right.transpose();
  d.to_camera.row(1) = camera.up.transpose();
  d.to_camera.row(2) = camera.forward.transpose();
  d.roi = roi;
  d.roi_index = Eigen::VectorXi::Constant(n, -1);
  for (std::size_t i = 0; i < roi.size(); ++i) {
    if (roi[i] < 0 || roi[i] >= n || (i > 0 && roi[i] <= roi[i - 1])) {
      throw std::invalid_argument("StrokeSolver::precompute: roi must hold ascending vertex indices");
    }
    d.roi_index[roi[i]] = static_cast<int>(i);
  }
  const int N = static_cast<int>(roi.size());

  // Laplacian rows: ROI and the fixed ring next to it. The submesh of all
  // faces touching those rows gives them their complete one-rings.
  std::vector<char> is_row(n, 0);
  for (int v : roi) {
    is_row[v] = 1;
    for (const int u : topology.neighbours(v)) is_row[u] = 1;
  }
  std::vector<int> sub_of(n, -1), vertex_of_sub;
  std::vector<Eigen::Index> sub_faces;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    if (is_row[F(f, 0)] || is_row[F(f, 1)] || is_row[F(f, 2)]) sub_faces.push_back(f);
  }
  Faces Fs(static_cast<Eigen::Index>(sub_faces.size()), 3);
  for (std::size_t i = 0; i < sub_faces.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      const int v = F(sub_faces[i], k);
      if (sub_of[v] < 0) {
        sub_of[v] = static_cast<int>(vertex_of_sub.size());
        vertex_of_sub.push_back(v);
      }
      Fs(static_cast<Eigen::Index>(i), k) = sub_of[v];
    }
  }
  Vertices Vs(static_cast<Eigen::Index>(vertex_of_sub.size()), 3);
  for (std::size_t i = 0; i < vertex_of_sub.size(); ++i) Vs.row(static_cast<Eigen::Index>(i)) = V.row(vertex_of_sub[i]);
  const SparseMatrix L = geometry::cotan_laplacian(Vs, Fs);
  const Eigen::VectorXd area = geometry::mixed_voronoi_areas(Vs, Fs);
  double edge_sum = 0.0;
  for (Eigen::Index f = 0; f < Fs.rows(); ++f) {
    for (int k = 0; k < 3; ++k) edge_sum += (Vs.row(Fs(f, k)) - Vs.row(Fs(f, (k + 1) % 3))).norm();
  }
  const double mean_edge = edge_sum / (3.0 * static_cast<double>(Fs.rows()));
  const double mean_area = area.mean();

  // Laplacian rows (ROI and ring), restricted to ROI columns, weight g / A.
  WeightedRows rows;
  for (std::size_t s = 0; s < vertex_of_sub.size(); ++s) {
    const int v = vertex_of_sub[s];
    if (!is_row[v]) continue;
    const double g = d.roi_index[v] >= 0 ? weights[v] : 1.0;
    // L is symmetric: column s holds row s.
    for (SparseMatrix::InnerIterator it(L, static_cast<Eigen::Index>(s)); it; ++it) {
      const int col = d.roi_index[vertex_of_sub[static_cast<std::size_t>(it.row())]];
      if (col >= 0) rows.add(col, it.value());
    }
    rows.end_row(g / std::max(area[static_cast<Eigen::Index>(s)], 1e-12 * mean_area), false);
  }

  // Constraint rows.
  d.weight = kConstraintWeight / (mean_edge * mean_edge);
  d.num_edges = structure.edges.size();
  d.num_points = structure.points.size();
  d.num_end_edges = structure.end_edges.size();
  d.row_source.clear();
  d.row_offset.clear();
  std::vector<Triplet> full_t;
  std::vector<Eigen::Vector3d> mid_view;  // camera frame, one per midpoint row
  std::vector<int> mid_rows;              // their rows in `rows`
  int full_rows = 0;
  using Source = Data::Source;
  const auto add_full = [&](const int* vs, const double* bs, int count, Source source, int index) {
    bool any = false;
    Eigen::Vector3d offset = Eigen::Vector3d::Zero();
    for (int k = 0; k < count; ++k) {
      offset -= bs[k] * (d.to_camera * row3(V, vs[k]));
      const int col = d.roi_index[vs[k]];
      if (col >= 0 && bs[k] != 0.0) {
        full_t.emplace_back(full_rows, col, bs[k]);
        rows.add(col, bs[k]);
        any = true;
      }
    }
    if (!any) return false;
    rows.end_row(d.weight, false);
    d.row_source.emplace_back(source, index);
    d.row_offset.push_back(offset);
    ++full_rows;
    return true;
  };
  for (std::size_t e = 0; e < structure.edges.size(); ++e) {
    const EdgeCrossing& c = structure.edges[e];
    const int vs[2] = {c.v0, c.v1};
    const double tangent[2] = {1.0, -1.0};
    if (!add_full(vs, tangent, 2, Source::kEdge, static_cast<int>(e))) continue;
    const double mid[2] = {c.a, 1.0 - c.a};
    for (int k = 0; k < 2; ++k) {
      const int col = d.roi_index[vs[k]];
      if (col >= 0) rows.add(col, mid[k]);
    }
    // Orthographic: P = I - f f^T in the camera frame, so the midpoint
    // rows act on right and up only.
    mid_rows.push_back(rows.rows());
    rows.end_row(d.weight, true);
    mid_view.push_back(d.to_camera * structure.view_directions[e]);
  }
  for (std::size_t p = 0; p < structure.points.size(); ++p) {
    const SurfacePoint& s = structure.points[p];
    const int vs[3] = {F(s.face, 0), F(s.face, 1), F(s.face, 2)};
    const double bs[3] = {s.barycentric[0], s.barycentric[1], s.barycentric[2]};
    add_full(vs, bs, 3, Source::kPoint, static_cast<int>(p));
  }
  for (std::size_t e = 0; e < structure.end_edges.size(); ++e) {
    const int vs[2] = {structure.end_edges[e][0], structure.end_edges[e][1]};
    const double tangent[2] = {1.0, -1.0};
    add_full(vs, tangent, 2, Source::kEndEdge, static_cast<int>(e));
  }
  if (full_rows == 0) {
    throw StrokeError(StrokeError::Kind::kEmptyRegion,
                      "Nothing under the stroke may move: every constrained vertex is frozen or outside the region.");
  }
  d.C_full.resize(full_rows, N);
  d.C_full.setFromTriplets(full_t.begin(), full_t.end());
  NormalMatrices A = normal_matrices(rows, N);
  d.timings.build = seconds_since(t0);

  if (!d.perspective) {
    // Preview: the forward coordinate is solved with the right/up system (header).
    const bool preview = d.mode == SolveMode::kPreview;
    d.reused = factor_systems(d.factors, A.right_up, preview ? nullptr : &A.forward, d.timings);
  } else {
    // Interleaved unknowns 3 i + c, c in camera frame: the forward matrix
    // (Laplacian, tangent and point rows, Tikhonov) on each coordinate, and
    // the midpoint blocks (sum_k m_k d_k)^T P (sum_k m_k d_k), P = I - v v^T.
    // Lower triangle only, as A.forward.
    const auto tb = std::chrono::steady_clock::now();
    std::vector<Triplet> t;
    t.reserve(static_cast<std::size_t>(A.forward.nonZeros()) * 3 + mid_rows.size() * 21);
    for (int j = 0; j < N; ++j) {
      for (SparseMatrix::InnerIterator it(A.forward, j); it; ++it) {
        for (int c = 0; c < 3; ++c) t.emplace_back(3 * it.row() + c, 3 * j + c, it.value());
      }
    }
    for (std::size_t m = 0; m < mid_rows.size(); ++m) {
      const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - mid_view[m] * mid_view[m].transpose();
      rows.for_each_pair(mid_rows[m], [&](int a, double ma, int b, double mb) {
        const double s = d.weight * ma * mb;
        for (int i = 0; i < 3; ++i) {
          for (int j = 0; j < 3; ++j) {
            if (3 * a + i >= 3 * b + j) t.emplace_back(3 * a + i, 3 * b + j, s * P(i, j));
          }
        }
      });
    }
    SparseMatrix A3(3 * N, 3 * N);
    A3.setFromTriplets(t.begin(), t.end());
    A3.makeCompressed();
    d.timings.build += seconds_since(tb);
    d.reused = factor_systems(d.factors, A3, nullptr, d.timings);
  }
  d.ready = true;
}

Vertices StrokeSolver::solve(const ConstraintTargets& targets) {
  Data& d = *data_;
  if (!d.ready) throw std::logic_error("StrokeSolver::solve before a successful precompute");
  if (targets.edges.size() != d.num_edges || targets.points.size() != d.num_points ||
      targets.end_edges.size() != d.num_end_edges) {
    throw std::invalid_argument("StrokeSolver::solve: expected " + std::to_string(d.num_edges) + " edge, " +
                                std::to_string(d.num_points) + " point and " + std::to_string(d.num_end_edges) +
                                " end edge targets, got " + std::to_string(targets.edges.size()) + ", " +
                                std::to_string(targets.points.size()) + " and " +
                                std::to_string(targets.end_edges.size()));
  }
  const auto t0 = std::chrono::steady_clock::now();
  const solver::ScopedBlasThreads single_blas(kStrokeBlasThreads);
  const Eigen::Index K = d.C_full.rows();
  const int N = static_cast<int>(d.roi.size());
  Eigen::MatrixXd tau(K, 3);  // camera-frame targets of the full rows
  for (Eigen::Index r = 0; r < K; ++r) {
    const std::size_t ri = static_cast<std::size_t>(r);
    const auto [source, index] = d.row_source[ri];
    const std::vector<Eigen::Vector3d>& list = source == Data::Source::kEdge    ? targets.edges
                                               : source == Data::Source::kPoint ? targets.points
                                                                                : targets.end_edges;
    const Eigen::Vector3d target = list[static_cast<std::size_t>(index)];
    tau.row(r) = (d.to_camera * target + d.row_offset[ri]).transpose();
  }
  const Eigen::MatrixXd B = d.weight * (d.C_full.transpose() * tau);  // N x 3
  Eigen::MatrixXd D(N, 3);
  if (!d.perspective) {
    if (d.mode == SolveMode::kPreview) {
      D = d.factors.solve(kRightUp, B);
    } else {
      D.leftCols(2) = d.factors.solve(kRightUp, B.leftCols(2));
      D.col(2) = d.factors.solve(kForward, B.col(2));
    }
  } else {
    Eigen::VectorXd b(3 * N);
    for (int i = 0; i < N; ++i) b.segment<3>(3 * i) = B.row(i).transpose();
    const Eigen::VectorXd x = d.factors.solve(kRightUp, b);
    for (int i = 0; i < N; ++i) D.row(i) = x.segment<3>(3 * i).transpose();
  }
  Vertices V = d.V0;
  for (int i = 0; i < N; ++i) {
    const int v = d.roi[static_cast<std::size_t>(i)];
    V.row(v) = d.V0.row(v) + (d.to_camera.transpose() * D.row(i).transpose()).transpose();
  }
  d.timings.solve = seconds_since(t0);
  return V;
}

std::vector<Eigen::Vector3d> parent_normals(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F,
                                            const Eigen::Ref<const Eigen::VectorXi>& face_parent) {
  std::vector<Eigen::Vector3d> normals(static_cast<std::size_t>(face_parent.size()));
  for (Eigen::Index f = 0; f < face_parent.size(); ++f) {
    const int p = face_parent[f];
    if (p < 0 || p >= F.rows()) throw std::invalid_argument("parent_normals: face_parent out of range");
    const Eigen::Vector3d a = row3(V, F(p, 0)), b = row3(V, F(p, 1)), c = row3(V, F(p, 2));
    normals[static_cast<std::size_t>(f)] = (b - a).cross(c - a).normalized();
  }
  return normals;
}

Vertices solve_stroke(StrokeSolver& solver, const Eigen::Ref<const Vertices>& V0, const Eigen::Ref<const Faces>& F,
                      const Camera& camera, const ShadingModel& shading, StrokeKind kind, StrokeTargets& targets,
                      ConstraintTargets& constraints, const std::vector<Eigen::Vector3d>& reference) {
  Vertices V = solver.solve(constraints);
  if (kind != StrokeKind::kSilhouette || targets.edges.empty()) return V;
  // Faces touching the ROI and their normals before the stroke.
  std::vector<char> in_roi(static_cast<std::size_t>(V0.rows()), 0);
  for (int v : solver.roi()) in_roi[static_cast<std::size_t>(v)] = 1;
  const auto normal = [&](const Eigen::Ref<const Vertices>& X, Eigen::Index f) {
    const Eigen::Vector3d a = row3(X, F(f, 0)), b = row3(X, F(f, 1)), c = row3(X, F(f, 2));
    return Eigen::Vector3d((b - a).cross(c - a).normalized());
  };
  // (A face that refinement already turned that far is left out: the solve
  // cannot undo it.)
  const double max_turn = kMaxFaceTurn * M_PI / 180.0, step = M_PI / 180.0;
  std::vector<Eigen::Index> faces;
  std::vector<Eigen::Vector3d> before;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    if (!in_roi[F(f, 0)] && !in_roi[F(f, 1)] && !in_roi[F(f, 2)]) continue;
    const Eigen::Vector3d n = reference.empty() ? normal(V0, f) : reference.at(static_cast<std::size_t>(f));
    if (!(normal(V0, f).dot(n) > std::cos(max_turn))) continue;
    faces.push_back(f);
    before.push_back(n);
  }
  std::vector<double> wanted;
  for (const EdgeTarget& e : targets.edges) wanted.push_back(e.angle);
  double cap = max_turn;  // the largest rotation left to the crossings
  bool capped = false;
  for (int repeat = 0; repeat <= kMaxSilhouetteRepeats; ++repeat) {
    if (repeat > 0 || capped) {
      for (std::size_t k = 0; k < targets.edges.size(); ++k) {
        EdgeTarget& e = targets.edges[k];
        const EdgeCrossing& c = targets.crossings[k];
        e.angle = std::clamp(wanted[k], -cap, cap);
        e.target_normal = Eigen::AngleAxisd(e.angle, e.tangent) * e.edge_normal;
        e.target_intensity = shading.intensity(e.target_normal, -camera.view_direction(c.point));
        e.target_edge = minimal_rotation(e.edge_normal, e.target_normal) * (row3(V0, c.v0) - row3(V0, c.v1));
        constraints.edges[k] = e.target_edge;
      }
      for (std::size_t j = 0; j < targets.end_edges.size(); ++j) {
        EndEdgeTarget& end = targets.end_edges[j];
        const EdgeTarget& e = targets.edges[end.crossing];
        end.target = minimal_rotation(e.edge_normal, e.target_normal) * (row3(V0, end.v0) - row3(V0, end.v1));
        constraints.end_edges[j] = end.target;
      }
      V = solver.solve(constraints);
    }
    // The largest turn of a face beyond max_turn.
    double excess = 0.0;
    for (std::size_t i = 0; i < faces.size(); ++i) {
      const Eigen::Vector3d n = normal(V, faces[i]);
      const double turn = n.allFinite() ? std::acos(std::clamp(n.dot(before[i]), -1.0, 1.0)) : M_PI;
      excess = std::max(excess, turn - max_turn);
    }
    if (excess <= 0.0 && capped) break;
    if (excess <= 0.0) {
      // No fold and nothing capped yet: the first solve stands if no
      // crossing wants more than max_turn.
      bool over = false;
      for (double a : wanted) over = over || std::abs(a) > cap;
      if (!over) break;
      capped = true;
      continue;
    }
    capped = true;
    double largest = 0.0;
    for (double a : wanted) largest = std::max(largest, std::abs(a));
    cap = std::max(0.0, std::min(cap, largest) - excess - step);
  }
  return V;
}

}  // namespace depict::shading
