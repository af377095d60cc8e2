// Structured annotations (thesis ch.3): the cost of one handle-drag event in
// a 10-primitive character at the default resolution (SurfaceOptions{}):
// the handle operation on the spec, then build_model() regenerating every
// mesh and re-applying every annotation. Target: <= 16 ms (60 Hz).
#include <benchmark/benchmark.h>

#include <cmath>

#include "depict/annotate/model.h"
#include "depict/annotate/polyline.h"

namespace {

using namespace depict::annotate;

Points2 line(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  Points2 P(2, 2);
  P.row(0) = a.transpose();
  P.row(1) = b.transpose();
  return P;
}

Primitive cylinder(int id, const Points2& spine, double scale, double tilt = 0.0) {
  Primitive p;
  p.id = id;
  p.cylinder.spine = resample_polyline(spine, CylinderOptions{}.spine_samples);
  p.cylinder.scale_handles = {{0.0, scale}, {1.0, 0.8 * scale}};
  p.cylinder.tilt_handles = {{0.0, tilt}, {1.0, 0.0}};
  p.cylinder.director_handles = {{0.5, 0.0}};
  return p;
}

Primitive ellipsoid(int id, const Eigen::Vector2d& c, double a, double b) {
  Primitive p;
  p.id = id;
  p.kind = PrimitiveKind::kEllipsoid;
  p.ellipsoid.ellipse.center = c;
  p.ellipsoid.ellipse.major = a;
  p.ellipsoid.ellipse.minor = b;
  p.ellipsoid.ellipse.angle = M_PI / 2;
  return p;
}

Connection connect(int a, int b, double x, double y) {
  Connection c;
  c.first = a;
  c.second = b;
  c.curve = line({x, y - 0.02}, {x, y + 0.02});
  return c;
}

// Body, head, two upper arms, two forearms, two thighs, two shins; the
// body's sheet is the sagittal plane; same-length on the limbs; the
// curved arms are tilted out of the image plane.
Model character() {
  Model m;
  Primitive body = cylinder(1, line({0.0, -0.35}, {0.0, 0.35}), 0.2);
  body.cylinder.director_handles = {{0.5, M_PI / 2}};
  m.primitives.push_back(body);
  m.primitives.push_back(ellipsoid(2, {0.0, 0.62}, 0.16, 0.13));
  Points2 arm_r(3, 2), arm_l(3, 2);
  arm_r << 0.12, 0.28, 0.35, 0.22, 0.5, 0.05;
  arm_l << -0.12, 0.28, -0.35, 0.22, -0.5, 0.05;
  m.primitives.push_back(cylinder(3, arm_r, 0.06, 0.4));
  m.primitives.push_back(cylinder(4, arm_l, 0.06, -0.3));
  m.primitives.push_back(cylinder(5, line({0.5, 0.05}, {0.55, -0.25}), 0.05));
  m.primitives.push_back(cylinder(6, line({-0.5, 0.05}, {-0.55, -0.25}), 0.05));
  m.primitives.push_back(cylinder(7, line({0.1, -0.4}, {0.15, -0.8}), 0.08));
  m.primitives.push_back(cylinder(8, line({-0.1, -0.4}, {-0.15, -0.8}), 0.08));
  m.primitives.push_back(cylinder(9, line({0.15, -0.8}, {0.17, -1.15}), 0.06));
  m.primitives.push_back(cylinder(10, line({-0.15, -0.8}, {-0.17, -1.15}), 0.06));
  Annotations& a = m.annotations;
  a.connections = {connect(2, 1, 0.0, 0.46), connect(3, 1, 0.14, 0.27),  connect(4, 1, -0.14, 0.27),
                   connect(5, 3, 0.5, 0.04), connect(6, 4, -0.5, 0.04),  connect(7, 1, 0.1, -0.42),
                   connect(8, 1, -0.1, -0.42), connect(9, 7, 0.15, -0.8), connect(10, 8, -0.15, -0.8)};
  a.same_length = {{{3, 4}}, {{7, 8}}};
  a.same_scale = {{{{5, 0.0}, {6, 0.0}}}};
  a.alignments = {{1, {3, 4}}};
  return m;
}

// One drag event: the right arm's start scale handle follows the mouse.
// The editing session keeps one ModelBuilder, so only the primitives the
// drag changes are meshed again (the arm, and its same-length partner).
void BM_HandleDragRegeneratesModel(benchmark::State& state) {
  const Model start = character();
  const CylinderSpec arm = start.primitives[2].cylinder;
  const GeneralizedCylinder gc = solve_cylinder(arm);
  const Eigen::Vector2d p = gc.spine.row(0).head<2>().transpose();
  int frame = 0;
  Model model = start;
  ModelBuilder builder;
  builder.build(model);
  double meshed = 0.0;
  for (auto _ : state) {
    const double grow = 1.0 + 0.3 * std::sin(0.1 * frame++);
    const Eigen::Vector2d mouse = p + Eigen::Vector2d(0.0, -grow * gc.scale(0));
    model.primitives[2].cylinder = drag_scale_handle(arm, 0, -1, mouse, false);
    ModelResult result = builder.build(model);
    meshed += builder.surfaces_generated();
    benchmark::DoNotOptimize(result.V.data());
  }
  state.counters["primitives"] = 10;
  state.counters["vertices"] = static_cast<double>(build_model(start).V.rows());
  state.counters["meshed_per_frame"] = meshed / static_cast<double>(state.iterations());
}
BENCHMARK(BM_HandleDragRegeneratesModel)->MeasureProcessCPUTime()->UseRealTime()->Unit(benchmark::kMillisecond);

// The same drag without the session cache: every primitive is solved and
// meshed again on every event (the worst case, e.g. the first frame).
void BM_HandleDragRebuildsEverything(benchmark::State& state) {
  const Model start = character();
  const CylinderSpec arm = start.primitives[2].cylinder;
  const GeneralizedCylinder gc = solve_cylinder(arm);
  const Eigen::Vector2d p = gc.spine.row(0).head<2>().transpose();
  int frame = 0;
  Model model = start;
  for (auto _ : state) {
    const double grow = 1.0 + 0.3 * std::sin(0.1 * frame++);
    const Eigen::Vector2d mouse = p + Eigen::Vector2d(0.0, -grow * gc.scale(0));
    model.primitives[2].cylinder = drag_scale_handle(arm, 0, -1, mouse, false);
    ModelResult result = build_model(model);
    benchmark::DoNotOptimize(result.V.data());
  }
}
BENCHMARK(BM_HandleDragRebuildsEverything)->MeasureProcessCPUTime()->UseRealTime()->Unit(benchmark::kMillisecond);

// A tilt-handle drag on the body: the root moves in depth, its children
// are translated, and only the body is meshed again.
void BM_TiltDragRegeneratesModel(benchmark::State& state) {
  Model model = character();
  ModelBuilder builder;
  builder.build(model);
  int frame = 0;
  for (auto _ : state) {
    model.primitives[0].cylinder.tilt_handles[0].angle = 0.3 * std::sin(0.1 * frame++);
    ModelResult result = builder.build(model);
    benchmark::DoNotOptimize(result.V.data());
  }
}
BENCHMARK(BM_TiltDragRegeneratesModel)->MeasureProcessCPUTime()->UseRealTime()->Unit(benchmark::kMillisecond);

// A spine peel on the right thigh (§3.4.1): its middle sample is dragged
// sideways by up to a third of its length (as in
// blender_scripts/bench_annotate_drag.py), so the spine bends sharply and its
// surface needs the most integration work (the smoothed distance field
// turns where the spine bends). The thigh is re-meshed, its shin follows.
// This is the slowest handle drag of the add-on's Annotate tool.
CylinderSpec peeled_thigh(const CylinderSpec& thigh, int frame) {
  const GeneralizedCylinder gc = solve_cylinder(thigh);
  const Eigen::Index mid = gc.spine.rows() / 2;
  const Eigen::Vector2d grabbed = gc.spine.row(mid).head<2>().transpose();
  const double amount = 0.13 * (0.5 + 0.5 * std::sin(0.1 * frame));
  return peel_spine(thigh, 0.5, grabbed + Eigen::Vector2d(amount, 0.0));
}

// Argument: SurfaceOptions::threads (1 = the serial tracing of before).
// The CPU column is the whole process's (both threads).
SurfaceOptions with_threads(const benchmark::State& state) {
  SurfaceOptions options;
  options.threads = static_cast<int>(state.range(0));
  return options;
}

void BM_PeelDragRegeneratesModel(benchmark::State& state) {
  const Model start = character();
  const CylinderSpec thigh = start.primitives[6].cylinder;
  Model model = start;
  ModelBuilder builder(with_threads(state));
  builder.build(model);
  int frame = 0;
  double meshed = 0.0;
  for (auto _ : state) {
    model.primitives[6].cylinder = peeled_thigh(thigh, frame++);
    ModelResult result = builder.build(model);
    meshed += builder.surfaces_generated();
    benchmark::DoNotOptimize(result.V.data());
  }
  state.counters["meshed_per_frame"] = meshed / static_cast<double>(state.iterations());
}
BENCHMARK(BM_PeelDragRegeneratesModel)->Arg(1)->Arg(2)->MeasureProcessCPUTime()->UseRealTime()->Unit(
    benchmark::kMillisecond);

// The surface of the thigh at its most bent (the peel's end).
void BM_BentCylinderSurface(benchmark::State& state) {
  const CylinderSpec thigh = character().primitives[6].cylinder;
  const GeneralizedCylinder gc = solve_cylinder(peeled_thigh(thigh, 16));  // sin(1.6) ~ 1
  const SurfaceOptions options = with_threads(state);
  for (auto _ : state) {
    PrimitiveMesh mesh = cylinder_surface(gc, options);
    benchmark::DoNotOptimize(mesh.V.data());
  }
}
BENCHMARK(BM_BentCylinderSurface)->Arg(1)->Arg(2)->MeasureProcessCPUTime()->UseRealTime()->Unit(
    benchmark::kMicrosecond);

// Parts of the work: one cylinder surface, one solve.
void BM_CylinderSurface(benchmark::State& state) {
  const GeneralizedCylinder gc = solve_cylinder(character().primitives[2].cylinder);
  for (auto _ : state) {
    PrimitiveMesh mesh = cylinder_surface(gc);
    benchmark::DoNotOptimize(mesh.V.data());
  }
}
BENCHMARK(BM_CylinderSurface)->MeasureProcessCPUTime()->UseRealTime()->Unit(benchmark::kMicrosecond);

void BM_SolveCylinder(benchmark::State& state) {
  const CylinderSpec spec = character().primitives[2].cylinder;
  for (auto _ : state) {
    GeneralizedCylinder gc = solve_cylinder(spec);
    benchmark::DoNotOptimize(gc.spine.data());
  }
}
BENCHMARK(BM_SolveCylinder)->Unit(benchmark::kMicrosecond);

}  // namespace
