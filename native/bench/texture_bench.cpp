// Texture placement (thesis ch.1): per-update latency of dragging live
// constraints through the SMW deformation session, against refactorizing
// for every update, and the transparency airbrush on a 4096^2 mask.
//
//   BM_DragUpdate/<cells>/<m>      m live constraints, two of them moving
//                                  (one when m = 1): one move_constraints()
//                                  call, i.e. the work of one mouse event,
//                                  cycling through 64 nearby points (so,
//                                  with the unit-column cache, mostly warm)
//   BM_DragPath/<cells>/<m>/<b>/<e> the honest drag: each moving constraint
//                                  advances 1/e grid step (e = 1: about one
//                                  triangle edge) per event along a circle that is
//                                  never revisited (the column cache is
//                                  emptied at every lap). Time = mean
//                                  wall-clock time per event (the latency;
//                                  the solves of large factors use two
//                                  threads); counters give the median, p90,
//                                  max, cpu_ms (CPU time of all threads) and
//                                  the unit solves per event of the warm
//                                  events, cold_ms, the first
//                                  event of a lap with an empty cache (all 3
//                                  unknowns of each moving constraint solved:
//                                  the worst case), and repaired, the events
//                                  whose linear solve folded (the fold repair
//                                  ran). b = backend (0 Eigen,
//                                  1 CHOLMOD simplicial, 2 CHOLMOD supernodal,
//                                  3 Eigen on one thread)
//   BM_Refactorize/<cells>/<m>/<b> the same update done by refactorizing:
//                                  numeric factorization (analysis reused),
//                                  m constraint columns, solve; b = 1 with
//                                  the bilaplacian instead of the Laplacian
//   BM_SessionPrecompute/<cells>   building a session (energy, analysis,
//                                  factorization)
//   BM_PinAmongPins/<cells>/<m>    one more pushpin among m already there
//   BM_AirbrushDab/<radius px>     one dab on a 4096 x 4096 RGBA float mask
//   BM_FoldRepairDrag/<cells>      a drag of 0.4 of the patch size (grab at
//                                  the centre, 24 events) with 4 pushpins,
//                                  far enough that the linear solve folds:
//                                  time = mean per event of the events that
//                                  repaired folds; counters: max_ms of those,
//                                  cpu_ms (their mean process CPU time, for a
//                                  loaded machine), release_ms and
//                                  release_cpu_ms (release() settling the
//                                  repair), linear_flips (most flipped
//                                  triangles of a linear solve), repaired
//                                  events, steps (their mean Newton
//                                  steps), region (the most vertices a
//                                  repair moved), clamped events, flips
//                                  after release (must be 0)
// Patches are curved height-field grids of cells x cells quads:
// 45 -> 2,116 vertices (the thesis' 2,138), 99 -> 10,000, 315 -> 99,856.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include "depict/geometry/primitives.h"
#include "depict/geometry/triangle_mesh.h"
#include "depict/texture/airbrush.h"
#include "depict/texture/deformation_session.h"
#include "depict/texture/patch.h"

namespace {

using namespace depict;
using namespace depict::texture;

struct Grid {
  int cells = 0;
  geometry::MeshData mesh;
  Patch patch;
  TextureCoords uv;

  explicit Grid(int n) : cells(n), mesh(geometry::grid_mesh(n, n, 2.0, 2.0)) {
    for (Eigen::Index i = 0; i < mesh.V.rows(); ++i) {
      const double x = mesh.V(i, 0) - 1.0, y = mesh.V(i, 1) - 1.0;
      mesh.V.row(i) << x, y, 0.35 * (x * x + y * y) + 0.25 * std::exp(-4.0 * ((x - 0.3) * (x - 0.3) + y * y));
    }
    const geometry::TriangleMesh tm(mesh.V, mesh.F);
    std::vector<int> faces(static_cast<std::size_t>(mesh.F.rows()));
    for (std::size_t f = 0; f < faces.size(); ++f) faces[f] = static_cast<int>(f);
    patch = extract_patch(tm, faces);
    uv = patch.V.leftCols<2>();  // any rest state will do for timing
  }

  // Surface point above (x, y) in [-1, 1]^2 (grid_mesh face layout).
  SurfacePoint at(double x, double y) const {
    const double h = 2.0 / cells;
    const double fx = (x + 1.0) / h, fy = (y + 1.0) / h;
    const int i = std::min(cells - 1, static_cast<int>(fx)), j = std::min(cells - 1, static_cast<int>(fy));
    const double s = fx - i, t = fy - j;
    const int cell = i + j * cells;
    // Faces (v00, v10, v11) and (v00, v11, v01).
    if (s >= t) return {2 * cell, Eigen::Vector3d(1.0 - s, s - t, t)};
    return {2 * cell + 1, Eigen::Vector3d(1.0 - t, s, t - s)};
  }
};

const Grid& grid(int cells) {
  static std::map<int, std::unique_ptr<Grid>> cache;
  auto& g = cache[cells];
  if (!g) g = std::make_unique<Grid>(cells);
  return *g;
}

DeformationSession& session(int cells, solver::FactorizationBackend backend = SessionOptions().backend,
                            bool two_threads = true) {
  static std::map<std::tuple<int, solver::FactorizationBackend, bool>, std::unique_ptr<DeformationSession>> cache;
  auto& s = cache[{cells, backend, two_threads}];
  if (!s) {
    SessionOptions o;
    o.backend = backend;
    if (!two_threads) o.two_thread_entries = std::numeric_limits<Eigen::Index>::max();
    s = std::make_unique<DeformationSession>(grid(cells).patch, grid(cells).uv, o);
  }
  return *s;
}

double seconds(clockid_t clock) {
  timespec t{};
  clock_gettime(clock, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

Eigen::Vector2d anchor(int k, int m) {
  const double a = 2.0 * M_PI * k / m;
  return {0.5 * std::cos(a), 0.5 * std::sin(a)};
}

void BM_DragUpdate(benchmark::State& state) {
  const int cells = static_cast<int>(state.range(0)), m = static_cast<int>(state.range(1));
  const Grid& g = grid(cells);
  DeformationSession& s = session(cells);
  for (const auto& c : s.constraints()) s.remove_constraint(c.id);
  std::vector<ConstraintId> ids;
  for (int k = 0; k < m; ++k) ids.push_back(s.add_constraint(g.at(anchor(k, m).x(), anchor(k, m).y())));
  const int moving = std::min(m, 2);
  const std::vector<ConstraintId> moved(ids.begin(), ids.begin() + moving);
  // A small circular drag, precomputed: 64 frames.
  std::vector<std::vector<SurfacePoint>> frames;
  for (int f = 0; f < 64; ++f) {
    std::vector<SurfacePoint> pts;
    for (int k = 0; k < moving; ++k) {
      const Eigen::Vector2d p = anchor(k, m) + 0.1 * Eigen::Vector2d(std::cos(0.1 * f + k), std::sin(0.1 * f + k));
      pts.push_back(g.at(p.x(), p.y()));
    }
    frames.push_back(pts);
  }
  const auto factorizations = s.solver().factorizations();
  std::size_t f = 0;
  for (auto _ : state) {
    s.move_constraints(moved, frames[f++ % frames.size()]);
    benchmark::DoNotOptimize(s.uv().data());
  }
  if (s.solver().factorizations() != factorizations) state.SkipWithError("an update refactored");
  state.counters["vertices"] = static_cast<double>(g.patch.num_vertices());
  state.counters["residual"] = s.residual();
  for (ConstraintId id : ids) s.remove_constraint(id);
}

void BM_DragPath(benchmark::State& state) {
  const int cells = static_cast<int>(state.range(0)), m = static_cast<int>(state.range(1));
  constexpr solver::FactorizationBackend kBackends[] = {
      solver::FactorizationBackend::kEigenSimplicialLdlt, solver::FactorizationBackend::kCholmodSimplicialLdlt,
      solver::FactorizationBackend::kCholmodSupernodalLlt, solver::FactorizationBackend::kEigenSimplicialLdlt};
  const solver::FactorizationBackend backend = kBackends[state.range(2)];
  const Grid& g = grid(cells);
  DeformationSession& s = session(cells, backend, state.range(2) != 3);
  for (const auto& c : s.constraints()) s.remove_constraint(c.id);
  std::vector<ConstraintId> ids;
  for (int k = 0; k < m; ++k) ids.push_back(s.add_constraint(g.at(anchor(k, m).x(), anchor(k, m).y())));
  const int moving = std::min(m, 2);
  const std::vector<ConstraintId> moved(ids.begin(), ids.begin() + moving);
  // Circles of radius 0.2 through each moving anchor, 1/e grid step (the
  // legs of the triangles) per event; constraint k turns the other way
  // than constraint k - 1. Laps so that every case has >= 300 events.
  const double radius = 0.2, step = 2.0 / cells / static_cast<double>(state.range(3));
  const int lap = static_cast<int>(std::ceil(2.0 * M_PI * radius / step));
  const int laps = std::max(2, (300 + lap - 1) / lap);
  auto point = [&](int k, int event) {
    const double a = (k % 2 == 0 ? 1.0 : -1.0) * step / radius * event;
    const Eigen::Vector2d centre = anchor(k, m) - Eigen::Vector2d(radius, 0.0);
    return g.at(centre.x() + radius * std::cos(a), centre.y() + radius * std::sin(a));
  };
  std::vector<double> warm, cold;
  double warm_cpu = 0.0;
  std::int64_t warm_solves = 0;
  int repaired = 0;
  const auto factorizations = s.solver().factorizations();
  for (auto _ : state) {
    for (int l = 0; l < laps; ++l) {
      s.clear_column_cache();
      for (int e = 1; e <= lap; ++e) {
        std::vector<SurfacePoint> pts;
        for (int k = 0; k < moving; ++k) pts.push_back(point(k, e));
        const auto solves = s.solver().factor_solves();
        const double t0 = seconds(CLOCK_MONOTONIC), cpu0 = seconds(CLOCK_PROCESS_CPUTIME_ID);
        s.move_constraints(moved, pts);
        benchmark::DoNotOptimize(s.uv().data());
        const double t = seconds(CLOCK_MONOTONIC) - t0, cpu = seconds(CLOCK_PROCESS_CPUTIME_ID) - cpu0;
        (e == 1 ? cold : warm).push_back(t);
        repaired += s.fold_report().repaired ? 1 : 0;
        if (e > 1) {
          warm_solves += s.solver().factor_solves() - solves;
          warm_cpu += cpu;
        }
      }
    }
    double total = 0.0;
    for (double t : warm) total += t;
    state.SetIterationTime(total / static_cast<double>(warm.size()));
  }
  if (s.solver().factorizations() != factorizations) state.SkipWithError("an update refactored");
  std::sort(warm.begin(), warm.end());
  double cold_mean = 0.0;
  for (double t : cold) cold_mean += t / static_cast<double>(cold.size());
  state.counters["median_ms"] = 1e3 * warm[warm.size() / 2];
  state.counters["p90_ms"] = 1e3 * warm[warm.size() * 9 / 10];
  state.counters["max_ms"] = 1e3 * warm.back();
  state.counters["cold_ms"] = 1e3 * cold_mean;
  state.counters["cpu_ms"] = 1e3 * warm_cpu / static_cast<double>(warm.size());
  state.counters["solves"] = static_cast<double>(warm_solves) / static_cast<double>(warm.size());
  state.counters["events"] = static_cast<double>(warm.size() + cold.size());
  state.counters["repaired"] = repaired;  // events whose linear solve folded
  state.counters["vertices"] = static_cast<double>(g.patch.num_vertices());
  state.counters["residual"] = s.residual();
  state.SetLabel(std::string(solver::to_string(backend)) + (s.solver().solves_on_two_threads() ? ", 2 threads" : ""));
  for (ConstraintId id : ids) s.remove_constraint(id);
}

// What an update costs without SMW: refactor the session's system
// (numeric factorization of the Laplacian F, analysis reused), solve for the
// m constraint columns and the right-hand side, solve the Schur system.
// state.range(2) = 1 factors the bilaplacian Q = L^T M^-1 L directly instead
// (the thesis' matrix A), for comparison.
void BM_Refactorize(benchmark::State& state) {
  const int cells = static_cast<int>(state.range(0)), m = static_cast<int>(state.range(1));
  const bool bilaplacian = state.range(2) != 0;
  const Grid& g = grid(cells);
  const DeformationSession& s = session(cells);
  const std::vector<char> boundary = g.patch.boundary_mask();
  auto fix_boundary = [&](SparseMatrix M) {
    for (Eigen::Index j = 0; j < M.outerSize(); ++j)
      for (SparseMatrix::InnerIterator it(M, j); it; ++it)
        if (boundary[it.row()] || boundary[j]) it.valueRef() = (it.row() == j) ? 1.0 : 0.0;
    return M;
  };
  const SparseMatrix F = fix_boundary(-s.laplacian());
  const SparseMatrix Q = fix_boundary(s.energy_matrix());
  Eigen::VectorXd d = s.areas();
  for (Eigen::Index v = 0; v < d.size(); ++v)
    if (boundary[v]) d(v) = 1.0;
  const Eigen::MatrixXd B = Eigen::MatrixXd::Zero(F.rows(), 2);
  std::vector<ConstraintRow> rows;
  Eigen::MatrixXd values = Eigen::MatrixXd::Constant(m, 2, 0.01);
  for (int k = 0; k < m; ++k) {
    const SurfacePoint p = g.at(anchor(k, m).x(), anchor(k, m).y());
    ConstraintRow r;
    for (int c = 0; c < 3; ++c)
      if (!boundary[g.patch.F(p.face, c)] && p.barycentric(c) > 1e-12) {
        r.index.push_back(g.patch.F(p.face, c));
        r.weight.push_back(p.barycentric(c));
      }
    rows.push_back(r);
  }
  SmwConstraintSolver solver(s.options().backend);
  if (bilaplacian)
    solver.precompute(Q, B);
  else
    solver.precompute_product(F, d, B);
  for (auto _ : state) {
    if (bilaplacian)
      solver.refactorize(Q, B, rows, values);
    else
      solver.refactorize_product(F, d, B, rows, values);
    benchmark::DoNotOptimize(solver.solve().data());
  }
  state.counters["vertices"] = static_cast<double>(g.patch.num_vertices());
}

void BM_SessionPrecompute(benchmark::State& state) {
  const Grid& g = grid(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    DeformationSession s(g.patch, g.uv);
    benchmark::DoNotOptimize(&s);
  }
  state.counters["vertices"] = static_cast<double>(g.patch.num_vertices());
}

void BM_AirbrushDab(benchmark::State& state) {
  constexpr int kSize = 4096;
  static std::vector<float> pixels(static_cast<std::size_t>(kSize) * kSize * 4, 1.0f);
  const RgbaImage image{pixels.data(), kSize, kSize};
  // 1 uv unit = 2048 screen pixels, rotated by 30 degrees: 2 texels per pixel.
  Eigen::Matrix<double, 3, 2> uv, px;
  uv << 0, 0, 1, 0, 0, 1;
  const double c = std::cos(M_PI / 6), s = std::sin(M_PI / 6);
  px << 100, 100, 100 + 2048 * c, 100 + 2048 * s, 100 - 2048 * s, 100 + 2048 * c;
  const TextureToScreen map = TextureToScreen::from_triangle(uv, px);
  const Eigen::Vector2d centre = map(Eigen::Vector2d(0.5, 0.5));
  const double radius = static_cast<double>(state.range(0));
  for (auto _ : state) {
    // Tiny flow so the mask does not saturate over many iterations.
    const TexelRect r = airbrush_dab(image, map, centre, radius, 1e-7);
    benchmark::DoNotOptimize(r);
  }
  state.counters["texel_radius"] = 2.0 * radius;  // 2 texels per pixel
}

void BM_FoldRepairDrag(benchmark::State& state) {
  const int cells = static_cast<int>(state.range(0));
  const Grid& g = grid(cells);
  for (auto _ : state) {
    DeformationSession s(g.patch, g.uv);
    for (const auto& [x, y] : {std::pair{-0.4, 0.4}, {-0.4, -0.4}, {0.5, 0.5}, {0.5, -0.5}})
      s.add_constraint(g.at(x, y), ConstraintKind::kPushpin);
    const ConstraintId live = s.add_constraint(g.at(0.0, 0.0));
    constexpr int kEvents = 24;
    double total = 0.0, worst = 0.0, cpu = 0.0;
    int repaired = 0, clamped = 0, flips = 0, steps = 0, region = 0;
    for (int e = 1; e <= kEvents; ++e) {
      const double t0 = seconds(CLOCK_MONOTONIC), c0 = seconds(CLOCK_PROCESS_CPUTIME_ID);
      s.move_constraint(live, g.at(0.8 * e / kEvents, 0.05 * e / kEvents));
      const double dt = seconds(CLOCK_MONOTONIC) - t0, dc = seconds(CLOCK_PROCESS_CPUTIME_ID) - c0;
      flips = std::max(flips, s.fold_report().linear_flips);
      if (s.fold_report().repaired) {
        ++repaired;
        steps += s.fold_report().iterations;
        region = std::max(region, s.fold_report().region_vertices);
        total += dt;
        cpu += dc;
        worst = std::max(worst, dt);
      }
      clamped += s.clamped() ? 1 : 0;
    }
    const double t0 = seconds(CLOCK_MONOTONIC), c0 = seconds(CLOCK_PROCESS_CPUTIME_ID);
    s.release(live);
    const double release = seconds(CLOCK_MONOTONIC) - t0, release_cpu = seconds(CLOCK_PROCESS_CPUTIME_ID) - c0;
    state.SetIterationTime(repaired > 0 ? total / repaired : 0.0);
    state.counters["max_ms"] = 1e3 * worst;
    state.counters["cpu_ms"] = repaired > 0 ? 1e3 * cpu / repaired : 0.0;
    state.counters["release_ms"] = 1e3 * release;
    state.counters["release_cpu_ms"] = 1e3 * release_cpu;
    state.counters["linear_flips"] = flips;
    state.counters["repaired"] = repaired;
    state.counters["steps"] = repaired > 0 ? static_cast<double>(steps) / repaired : 0.0;
    state.counters["region"] = region;
    state.counters["clamped"] = clamped;
    state.counters["flips_after"] = static_cast<double>(s.flipped_faces().size());
    state.counters["residual"] = s.residual();
    state.counters["vertices"] = static_cast<double>(g.patch.num_vertices());
  }
}

// One more pushpin among m on a k x k lattice over the patch (k = ceil(sqrt m),
// a few grid steps apart): add_constraint() alone, the new pin between the
// lattice's first four, removed again untimed. How the cost grows with the
// pins already there (the Schur factor is extended, W streamed once).
void BM_PinAmongPins(benchmark::State& state) {
  const int cells = static_cast<int>(state.range(0)), m = static_cast<int>(state.range(1));
  const Grid& g = grid(cells);
  DeformationSession& s = session(cells);
  for (const auto& c : s.constraints()) s.remove_constraint(c.id);
  const int k = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(m))));
  const double spacing = 1.8 / k;
  std::vector<ConstraintId> pins;
  for (int i = 0; i < m; ++i) {
    const double x = -0.9 + spacing * (i % k + 0.5), y = -0.9 + spacing * (i / k + 0.5);
    pins.push_back(s.add_constraint(g.at(x, y), ConstraintKind::kPushpin));
  }
  const SurfacePoint extra = g.at(-0.9 + spacing, -0.9 + spacing);
  for (auto _ : state) {
    const double start = seconds(CLOCK_MONOTONIC);
    const ConstraintId id = s.add_constraint(extra, ConstraintKind::kPushpin);
    state.SetIterationTime(seconds(CLOCK_MONOTONIC) - start);
    s.remove_constraint(id);
  }
  for (auto it = pins.rbegin(); it != pins.rend(); ++it) s.remove_constraint(*it);  // last first: no refactoring
}

void DragArgs(benchmark::internal::Benchmark* b) {
  for (int cells : {45, 99, 315})
    for (int m = 1; m <= 10; ++m) b->Args({cells, m});
}

void DragPathArgs(benchmark::internal::Benchmark* b) {
  for (int cells : {45, 99, 315})
    for (int m = 1; m <= 10; ++m) b->Args({cells, m, 0, 1});
  for (int cells : {45, 99, 315})
    for (int m : {2, 10}) b->Args({cells, m, 0, 3});
  for (int cells : {45, 99, 315})
    for (int backend : {1, 2}) b->Args({cells, 2, backend, 1});
  for (int m : {1, 2, 10}) b->Args({315, m, 3, 1});
}

void RefactorArgs(benchmark::internal::Benchmark* b) {
  for (int cells : {45, 99, 315})
    for (int m : {1, 10})
      for (int bilaplacian : {0, 1}) b->Args({cells, m, bilaplacian});
}

BENCHMARK(BM_DragUpdate)->Apply(DragArgs)->Unit(benchmark::kMillisecond)->MinTime(0.2);
BENCHMARK(BM_DragPath)->Apply(DragPathArgs)->Unit(benchmark::kMillisecond)->UseManualTime()->Iterations(1);
BENCHMARK(BM_Refactorize)->Apply(RefactorArgs)->Unit(benchmark::kMillisecond)->MinTime(0.5);
BENCHMARK(BM_SessionPrecompute)->Arg(45)->Arg(99)->Arg(315)->Unit(benchmark::kMillisecond)->MinTime(0.5);
BENCHMARK(BM_PinAmongPins)
    ->ArgsProduct({{99, 315}, {10, 100, 1000}})
    ->Unit(benchmark::kMillisecond)
    ->UseManualTime()
    ->Iterations(20);
BENCHMARK(BM_FoldRepairDrag)->Arg(99)->Arg(315)->Unit(benchmark::kMillisecond)->UseManualTime()->Iterations(1);
BENCHMARK(BM_AirbrushDab)->Arg(32)->Arg(128)->Arg(512)->Arg(2048)->Unit(benchmark::kMillisecond)->MinTime(0.2);

}  // namespace
