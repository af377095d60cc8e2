// One shading stroke end to end (thesis ch.2 §2.7): refine, trace and
// targets, build, factor, solve, through ShadingEditor::apply_stroke, at
// regions of interest of about 1k, 4k, 10k and 45k vertices.
//
//   build/native/depict_bench --benchmark_filter='Shading'
//
// Scene: an n x n grid with a gentle wave (so nothing is exactly planar),
// seen from above at 4 pixels per cell, its outer tenth frozen; a 20-pixel
// hard darkening stroke down the middle. The ROI is everything not frozen,
// so #ROI ~ (0.8 n)^2 plus what refinement adds under the stroke. Counters:
// roi (vertices that may move), constraints (crossed edges), and the
// per-stroke split in milliseconds (refine, trace = trace + highlights +
// targets + ROI + weights, build, analyze, factor, solve).
//
// BM_ShadingStrokePerspective: the same through a perspective camera (one
// interleaved 3 #ROI system), at about 1k, 4k and 10k ROI vertices.
// BM_ShadingEditorConstruction: loading the mesh into a session.
// BM_ShadingEditorSetMesh: loading the mesh a stroke left back into the
// session that applied it (what the add-on does before its next stroke):
// positions rounded to float32, faces in another order.
// BM_ShadingMeshTopology: the connectivity the session builds for every
// mesh (geometry::MeshTopology); BM_ShadingTriangleMeshAdjacency: the face
// adjacency and one-rings through geometry::TriangleMesh (OpenMesh)
// instead; BM_ShadingValidateMesh: the validation both include.
// BM_ShadingResolve: re-solving the last stroke with a new opacity
// (right-hand sides only). BM_ShadingPreview: the live preview while
// drawing (no refinement), on a stroke that grows every iteration, with the
// whole ROI and with the add-on's band of 4 stroke widths.
#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <memory>
#include <vector>

#include "depict/geometry/mesh_topology.h"
#include "depict/geometry/primitives.h"
#include "depict/geometry/triangle_mesh.h"
#include "depict/shading/shading_editor.h"
#include "shading/shading_fixtures.h"

namespace depict::shading {
namespace {

struct Scene {
  geometry::MeshData mesh;
  std::vector<bool> frozen;
  Camera camera;
  ShadingModel shading = fixtures::frontal_light();
  StrokeAttributes attributes;
  Curve2 stroke;
};

Scene make_scene(int n) {
  Scene s;
  s.mesh = geometry::grid_mesh(n, n);
  for (Eigen::Index v = 0; v < s.mesh.V.rows(); ++v) {
    s.mesh.V(v, 2) = 0.02 * std::sin(6.0 * s.mesh.V(v, 0)) * std::cos(5.0 * s.mesh.V(v, 1));
  }
  s.frozen.resize(static_cast<std::size_t>(s.mesh.V.rows()));
  for (Eigen::Index v = 0; v < s.mesh.V.rows(); ++v) {
    const double x = s.mesh.V(v, 0), y = s.mesh.V(v, 1);
    s.frozen[v] = x < 0.1 || x > 0.9 || y < 0.1 || y > 0.9;
  }
  const double size = 4.0 * n;  // pixels
  s.camera = fixtures::top_camera(size);
  s.attributes.width = 20.0;
  s.attributes.softness = 0.0;
  s.attributes.value = 0.7;
  s.stroke = fixtures::line({0.503 * size, 0.15 * size}, {0.52 * size, 0.85 * size}, 200);
  return s;
}

// Grid sizes giving ROIs of about 1k, 4k, 10k and 45k vertices.
int grid_for(benchmark::State& state) { return static_cast<int>(state.range(0)); }

// The split of the last stroke (all strokes of a run are the same).
void set_counters(benchmark::State& state, const StrokeResult& r) {
  state.counters["roi"] = static_cast<double>(r.roi.size());
  state.counters["constraints"] = static_cast<double>(r.targets.crossings.size());
  state.counters["trace_ms"] = r.trace_seconds * 1e3;
  state.counters["build_ms"] = r.timings.build * 1e3;
  state.counters["analyze_ms"] = r.timings.analyze * 1e3;
  state.counters["factor_ms"] = r.timings.factor * 1e3;
  state.counters["solve_ms"] = r.timings.solve * 1e3;
  state.counters["refine_ms"] = r.refine_seconds * 1e3;
}

// One stroke per iteration, each in a fresh session, so nothing is reused
// from the last one (loading the mesh is not part of a stroke).
void run_strokes(benchmark::State& state, const Scene& s) {
  StrokeResult last;
  for (auto _ : state) {
    state.PauseTiming();
    auto editor = std::make_unique<ShadingEditor>(s.mesh.V, s.mesh.F);
    editor->set_frozen(s.frozen);
    state.ResumeTiming();
    last = editor->apply_stroke(s.stroke, s.attributes, s.camera, s.shading);
    state.PauseTiming();
    editor.reset();
    state.ResumeTiming();
  }
  set_counters(state, last);
}

void BM_ShadingStroke(benchmark::State& state) { run_strokes(state, make_scene(grid_for(state))); }
// CPU time is the whole process's (both factorization threads).
BENCHMARK(BM_ShadingStroke)
    ->Arg(40)
    ->Arg(80)
    ->Arg(125)
    ->Arg(265)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

// The same stroke seen by a perspective camera from above (same image):
// one interleaved 3 #ROI system instead of the two ortho ones.
void BM_ShadingStrokePerspective(benchmark::State& state) {
  Scene s = make_scene(grid_for(state));
  const double height = 2.0;
  s.camera = fixtures::top_perspective_camera(height, s.camera.scale * height, 0.5, 0.5);
  run_strokes(state, s);
}
BENCHMARK(BM_ShadingStrokePerspective)
    ->Arg(40)
    ->Arg(80)
    ->Arg(125)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

void BM_ShadingResolve(benchmark::State& state) {
  const Scene s = make_scene(grid_for(state));
  ShadingEditor editor(s.mesh.V, s.mesh.F);
  editor.set_frozen(s.frozen);
  StrokeResult last = editor.apply_stroke(s.stroke, s.attributes, s.camera, s.shading);
  StrokeAttributes a = s.attributes;
  int i = 0;
  for (auto _ : state) {
    a.opacity = (i++ % 2) ? 1.0 : 0.6;
    benchmark::DoNotOptimize(editor.resolve_last(a));
  }
  state.counters["roi"] = static_cast<double>(last.roi.size());
}
BENCHMARK(BM_ShadingResolve)->Arg(125)->Arg(265)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

void BM_ShadingPreview(benchmark::State& state) {
  const Scene s = make_scene(grid_for(state));
  StrokeOptions options;
  // Second argument: the ROI radius in stroke widths (0: unlimited); the
  // add-on's live preview uses 4 (engine.PREVIEW_BAND_WIDTHS).
  if (state.range(1) > 0) options.region.radius = static_cast<double>(state.range(1)) * s.attributes.width;
  ShadingEditor editor(s.mesh.V, s.mesh.F);
  editor.set_frozen(s.frozen);
  const Eigen::Index n = s.stroke.rows();
  Eigen::Index length = n / 4;
  StrokeResult last;
  for (auto _ : state) {
    // The stroke as drawn so far: a new structure every time.
    last = editor.preview_stroke(s.stroke.topRows(length), s.attributes, s.camera, s.shading, options);
    length = length + 8 <= n ? length + 8 : n / 4;
  }
  state.counters["roi"] = static_cast<double>(last.roi.size());
  state.counters["factor_ms"] = last.timings.factor * 1e3;
}
BENCHMARK(BM_ShadingPreview)->Args({125, 0})->Args({125, 4})->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

// Loading a mesh into a session (validation, connectivity, BVH):
// the add-on pays it once per stroke, as it opens a session per stroke.
void BM_ShadingEditorConstruction(benchmark::State& state) {
  const Scene s = make_scene(grid_for(state));
  for (auto _ : state) {
    ShadingEditor editor(s.mesh.V, s.mesh.F);
    benchmark::DoNotOptimize(editor.vertices().data());
  }
  state.counters["vertices"] = static_cast<double>(s.mesh.V.rows());
}
// Meshes of about 16k, 40k and 71k vertices.
void mesh_sizes(benchmark::internal::Benchmark* b) {
  b->Arg(125)->Arg(200)->Arg(265)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();
}
BENCHMARK(BM_ShadingEditorConstruction)->Apply(mesh_sizes);

void BM_ShadingEditorSetMesh(benchmark::State& state) {
  const Scene s = make_scene(grid_for(state));
  ShadingEditor editor(s.mesh.V, s.mesh.F);
  const StrokeResult first = editor.apply_stroke(s.stroke, s.attributes, s.camera, s.shading);
  const geometry::Vertices V = first.V.cast<float>().cast<double>();
  const geometry::Faces F = first.F.colwise().reverse();
  for (auto _ : state) {
    editor.set_mesh(V, F);
    benchmark::DoNotOptimize(editor.vertices().data());
  }
  state.counters["vertices"] = static_cast<double>(V.rows());
}
BENCHMARK(BM_ShadingEditorSetMesh)->Apply(mesh_sizes);

void BM_ShadingMeshTopology(benchmark::State& state) {
  const Scene s = make_scene(grid_for(state));
  for (auto _ : state) {
    const geometry::MeshTopology topology(s.mesh.V.rows(), s.mesh.F);
    benchmark::DoNotOptimize(topology.face_adjacency().data());
  }
}
BENCHMARK(BM_ShadingMeshTopology)->Arg(265)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

void BM_ShadingTriangleMeshAdjacency(benchmark::State& state) {
  const Scene s = make_scene(grid_for(state));
  for (auto _ : state) {
    const geometry::TriangleMesh mesh(s.mesh.V, s.mesh.F);
    geometry::Faces adjacency = mesh.face_adjacency();
    std::vector<std::vector<int>> rings(static_cast<std::size_t>(s.mesh.V.rows()));
    for (int v = 0; v < static_cast<int>(s.mesh.V.rows()); ++v) rings[static_cast<std::size_t>(v)] = mesh.vertex_one_ring(v);
    benchmark::DoNotOptimize(adjacency.data());
    benchmark::DoNotOptimize(rings.data());
  }
}
BENCHMARK(BM_ShadingTriangleMeshAdjacency)->Arg(265)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

void BM_ShadingValidateMesh(benchmark::State& state) {
  const Scene s = make_scene(grid_for(state));
  for (auto _ : state) geometry::validate_mesh(s.mesh.V, s.mesh.F);
}
BENCHMARK(BM_ShadingValidateMesh)->Arg(265)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

}  // namespace
}  // namespace depict::shading
