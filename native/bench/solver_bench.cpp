// SparseFactorization backends on the bending-energy system of thesis
// ch.1 §1.4: A = B + M with B = L^T M^-1 L (geometry/laplacian.h) and M the
// mixed-area mass matrix, which makes A definite without changing B's
// pattern. Meshes: planar grids of 100 x 100 and 316 x 316 vertices
// (10,000 and 99,856 unknowns).
//
//   build/native/depict_bench --benchmark_filter='Factorization|StreamRead'
//
// BM_FactorizationSolveSparse: the same solve for unit-vector right-hand
// sides through solve_sparse() (forward substitution on the elimination-tree
// reach only).
//
// Counters: factor_nnz (stored entries of L), factor_MB (bytes of L read by
// one triangular solve, see factor_bytes), GBps
// (2 * factor_MB per solve, forward and back substitution, over the CPU
// time). BM_StreamRead measures the machine's read bandwidth on buffers of
// similar sizes for comparison.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdint>
#include <map>
#include <numeric>
#include <utility>
#include <vector>

#include "depict/geometry/laplacian.h"
#include "depict/geometry/primitives.h"
#include "depict/solver/sparse_factorization.h"

namespace depict::solver {
namespace {

// With --benchmark_repetitions=N, also report the fastest repetition: on a
// shared machine the minimum is the least disturbed measurement.
double fastest(const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); }

const SparseMatrix& bending_system(int side) {
  static std::map<int, SparseMatrix> cache;
  auto it = cache.find(side);
  if (it == cache.end()) {
    const geometry::MeshData grid = geometry::grid_mesh(side - 1, side - 1);
    SparseMatrix A = geometry::bilaplacian(grid.V, grid.F);
    const Eigen::VectorXd areas = geometry::mixed_voronoi_areas(grid.V, grid.F);
    for (Eigen::Index i = 0; i < A.rows(); ++i) A.coeffRef(i, i) += areas[i];
    A.makeCompressed();
    it = cache.emplace(side, std::move(A)).first;
  }
  return it->second;
}

FactorizationBackend backend_of(const benchmark::State& state) {
  return static_cast<FactorizationBackend>(state.range(0));
}

int side_of(const benchmark::State& state) { return static_cast<int>(state.range(1)); }

// Bytes of the factor one triangular solve reads: the CHOLMOD backends
// solve with a simplicial factor (the supernodal one is converted), 8 bytes
// of value and 4 of row index per entry; the Eigen backend with its
// supernodal form, 8 bytes per entry (the row indices, one per row of a
// run, are few).
double factor_bytes(const SparseFactorization& solver) {
  const double per_entry = solver.backend() == FactorizationBackend::kEigenSimplicialLdlt ? 8.0 : 12.0;
  return per_entry * static_cast<double>(solver.factor_nonzeros());
}

void set_counters(benchmark::State& state, const SparseFactorization& solver) {
  state.counters["n"] = static_cast<double>(solver.size());
  state.counters["factor_nnz"] = static_cast<double>(solver.factor_nonzeros());
  state.counters["factor_MB"] = factor_bytes(solver) / 1e6;
  state.SetLabel(to_string(solver.backend()));
}

void BM_FactorizationAnalyze(benchmark::State& state) {
  const SparseMatrix& A = bending_system(side_of(state));
  SparseFactorization solver(backend_of(state));
  for (auto _ : state) solver.analyze(A);
  solver.factorize(A);
  set_counters(state, solver);
}

void BM_FactorizationFactorize(benchmark::State& state) {
  const SparseMatrix& A = bending_system(side_of(state));
  SparseFactorization solver(backend_of(state));
  solver.analyze(A);
  for (auto _ : state) solver.factorize(A);
  set_counters(state, solver);
}

void BM_FactorizationSolve(benchmark::State& state) {
  const SparseMatrix& A = bending_system(side_of(state));
  const auto columns = static_cast<Eigen::Index>(state.range(2));
  SparseFactorization solver(backend_of(state));
  solver.compute(A);
  const Eigen::MatrixXd B = Eigen::MatrixXd::Random(A.rows(), columns);
  for (auto _ : state) benchmark::DoNotOptimize(solver.solve(B));
  set_counters(state, solver);
  state.counters["columns"] = static_cast<double>(columns);
  state.counters["GBps"] = benchmark::Counter(2.0 * factor_bytes(solver) / 1e9 * static_cast<double>(state.iterations()),
                                              benchmark::Counter::kIsRate);
}

// solve_sparse() on unit vectors e_v (what a texture constraint's unit
// column costs), k of them at once, at vertices spread over the grid; the
// counter forward_share is the fraction of the factor's columns the sparse
// forward substitutions visited (1 for a dense solve).
void BM_FactorizationSolveSparse(benchmark::State& state) {
  const SparseMatrix& A = bending_system(side_of(state));
  const auto columns = static_cast<Eigen::Index>(state.range(2));
  SparseFactorization solver(backend_of(state));
  solver.compute(A);
  std::vector<SparseMatrix> unit_blocks;
  for (Eigen::Index v0 = 0; v0 < 16; ++v0) {
    SparseMatrix E(A.rows(), columns);
    for (Eigen::Index c = 0; c < columns; ++c) E.insert((v0 * 7919 + c * 104729) % A.rows(), c) = 1.0;
    unit_blocks.push_back(E);
  }
  std::size_t i = 0;
  double visited = 0.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(solver.solve_sparse(unit_blocks[i++ % unit_blocks.size()]));
    visited += static_cast<double>(solver.last_forward_columns());
  }
  set_counters(state, solver);
  state.counters["columns"] = static_cast<double>(columns);
  state.counters["forward_share"] =
      visited / static_cast<double>(state.iterations()) / static_cast<double>(A.rows() * columns);
}

void backends_and_sizes(benchmark::internal::Benchmark* b) {
  for (int backend = 0; backend < 3; ++backend)
    for (int side : {100, 316}) b->Args({backend, side});
}

void backends_sizes_columns(benchmark::internal::Benchmark* b) {
  for (int backend = 0; backend < 3; ++backend)
    for (int side : {100, 316})
      for (int columns : {1, 3}) b->Args({backend, side, columns});
}

BENCHMARK(BM_FactorizationAnalyze)->Apply(backends_and_sizes)->Unit(benchmark::kMillisecond)->ComputeStatistics("min", fastest);
BENCHMARK(BM_FactorizationFactorize)->Apply(backends_and_sizes)->Unit(benchmark::kMillisecond)->ComputeStatistics("min", fastest);
BENCHMARK(BM_FactorizationSolveSparse)->Apply(backends_sizes_columns)->Unit(benchmark::kMillisecond)->ComputeStatistics("min", fastest);
BENCHMARK(BM_FactorizationSolve)->Apply(backends_sizes_columns)->Unit(benchmark::kMillisecond)->ComputeStatistics("min", fastest);

// Sequential read bandwidth: sums a buffer of range(0) MB of doubles with
// eight independent accumulators, so the adds are not the bottleneck.
double sum(const std::vector<double>& buffer) {
  double acc[8] = {};
  const std::size_t n = buffer.size() / 8 * 8;
  for (std::size_t i = 0; i < n; i += 8)
    for (std::size_t k = 0; k < 8; ++k) acc[k] += buffer[i + k];
  for (std::size_t i = n; i < buffer.size(); ++i) acc[0] += buffer[i];
  return std::accumulate(acc, acc + 8, 0.0);
}

void BM_StreamRead(benchmark::State& state) {
  const auto count = static_cast<std::size_t>(state.range(0)) * 1000 * 1000 / sizeof(double);
  std::vector<double> buffer(count, 1.0);
  for (auto _ : state) benchmark::DoNotOptimize(sum(buffer));
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(count * sizeof(double)));
}
BENCHMARK(BM_StreamRead)->Arg(16)->Arg(64)->Arg(256)->Arg(1024)->Unit(benchmark::kMillisecond)->ComputeStatistics("min", fastest);

}  // namespace
}  // namespace depict::solver
