// Picking on a ~1.3M-triangle mesh: TriangleBvh build, refit and per-query
// cost. Target: a pick well under 1 ms, so it can run on every mouse move.
//
//   build/native/depict_bench --benchmark_filter='Bvh|Pick'
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "depict/geometry/bvh.h"
#include "depict/geometry/primitives.h"

namespace depict::geometry {
namespace {

// With --benchmark_repetitions=N, also report the fastest repetition: on a
// shared machine the minimum is the least disturbed measurement.
double fastest(const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); }

constexpr int kSubdivisions = 8;  // icosphere: 1,310,720 faces, 655,362 vertices

const MeshData& big_sphere() {
  static const MeshData mesh = icosphere(kSubdivisions);
  return mesh;
}

const TriangleBvh& big_tree() {
  static const TriangleBvh tree(big_sphere().V, big_sphere().F);
  return tree;
}

// Mouse rays: a camera at distance 3 looking at the sphere, through random
// pixels of a square that covers the silhouette (about 79% of them hit).
struct MouseRays {
  Rays origins, directions;
};

MouseRays mouse_rays(int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  MouseRays rays{Rays(count, 3), Rays(count, 3)};
  for (int r = 0; r < count; ++r) {
    rays.origins.row(r) << 0.0, 0.0, 3.0;
    rays.directions.row(r) << u(rng), u(rng), -3.0;
  }
  return rays;
}

void set_mesh_counters(benchmark::State& state, const TriangleBvh& tree) {
  state.counters["faces"] = tree.num_faces();
  state.counters["nodes"] = tree.num_nodes();
  state.counters["depth"] = tree.depth();
}

void BM_BvhBuild(benchmark::State& state) {
  const MeshData& mesh = big_sphere();
  for (auto _ : state) {
    TriangleBvh tree(mesh.V, mesh.F);
    benchmark::DoNotOptimize(tree.num_nodes());
  }
  set_mesh_counters(state, big_tree());
}
BENCHMARK(BM_BvhBuild)->Unit(benchmark::kMillisecond)->Iterations(5)->ComputeStatistics("min", fastest);

void BM_BvhRefit(benchmark::State& state) {
  const MeshData& mesh = big_sphere();
  TriangleBvh tree(mesh.V, mesh.F);
  Vertices moved = mesh.V * 1.01;
  for (auto _ : state) {
    tree.refit(moved);
    benchmark::ClobberMemory();
  }
  set_mesh_counters(state, tree);
}
BENCHMARK(BM_BvhRefit)->Unit(benchmark::kMillisecond)->ComputeStatistics("min", fastest);

// One pick per iteration, cycling through 4096 rays.
void BM_BvhPick(benchmark::State& state) {
  const TriangleBvh& tree = big_tree();
  const MouseRays rays = mouse_rays(4096, 1);
  Eigen::Index r = 0;
  std::int64_t hits = 0;
  for (auto _ : state) {
    const auto hit = tree.intersect(rays.origins.row(r).transpose(), rays.directions.row(r).transpose());
    hits += hit.has_value();
    benchmark::DoNotOptimize(hit);
    r = (r + 1) % rays.origins.rows();
  }
  state.counters["hit_fraction"] = static_cast<double>(hits) / static_cast<double>(state.iterations());
  set_mesh_counters(state, tree);
}
BENCHMARK(BM_BvhPick)->Unit(benchmark::kMicrosecond)->ComputeStatistics("min", fastest);

// A ray that misses the sphere but crosses its bounding box.
void BM_BvhPickMiss(benchmark::State& state) {
  const TriangleBvh& tree = big_tree();
  const Eigen::Vector3d origin(0.0, 0.0, 3.0), direction(0.95, 0.95, -3.0);
  for (auto _ : state) benchmark::DoNotOptimize(tree.intersect(origin, direction));
}
BENCHMARK(BM_BvhPickMiss)->Unit(benchmark::kMicrosecond)->ComputeStatistics("min", fastest);

// 4096 rays per iteration through intersect_many; items/s is rays/s.
void BM_BvhPickBatch(benchmark::State& state) {
  const TriangleBvh& tree = big_tree();
  const MouseRays rays = mouse_rays(4096, 2);
  for (auto _ : state) benchmark::DoNotOptimize(tree.intersect_many(rays.origins, rays.directions));
  state.SetItemsProcessed(state.iterations() * rays.origins.rows());
}
BENCHMARK(BM_BvhPickBatch)->Unit(benchmark::kMillisecond)->ComputeStatistics("min", fastest);

// Closest point from points at relative distance range(0) / 1000 from the
// unit sphere: 1 (a stroke sample just off the surface, a fifth of an
// edge length) and 100 (far: every face within 0.1 + a box size is a
// candidate, a few hundred here).
void BM_BvhClosestPoint(benchmark::State& state) {
  const TriangleBvh& tree = big_tree();
  const double offset = static_cast<double>(state.range(0)) / 1000.0;
  std::mt19937 rng(3);
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> radius(1.0 - offset, 1.0 + offset);
  std::vector<Eigen::Vector3d> points(4096);
  for (auto& p : points) p = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized() * radius(rng);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(tree.closest_point(points[i]));
    i = (i + 1) % points.size();
  }
}
BENCHMARK(BM_BvhClosestPoint)->Arg(1)->Arg(100)->Unit(benchmark::kMicrosecond)->ComputeStatistics("min", fastest);

// Baseline: one pick by testing every face.
void BM_BruteForcePick(benchmark::State& state) {
  const MeshData& mesh = big_sphere();
  const MouseRays rays = mouse_rays(64, 4);
  Eigen::Index r = 0;
  for (auto _ : state) {
    const Eigen::Vector3d o = rays.origins.row(r).transpose(), d = rays.directions.row(r).transpose();
    double best = std::numeric_limits<double>::infinity();
    for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
      const auto hit = intersect_triangle(mesh.V.row(mesh.F(f, 0)).transpose(), mesh.V.row(mesh.F(f, 1)).transpose(),
                                          mesh.V.row(mesh.F(f, 2)).transpose(), o, d, 0.0, best);
      if (hit) best = hit->t;
    }
    benchmark::DoNotOptimize(best);
    r = (r + 1) % rays.origins.rows();
  }
}
BENCHMARK(BM_BruteForcePick)->Unit(benchmark::kMillisecond)->Iterations(10)->ComputeStatistics("min", fastest);

}  // namespace
}  // namespace depict::geometry
