#include "depict/common/cancellation.h"

#include <atomic>
#include <thread>

#include <gtest/gtest.h>

#include "annotate/annotate_test_helpers.h"
#include "depict/annotate/blend.h"
#include "depict/annotate/ellipsoid.h"
#include "depict/annotate/model.h"
#include "depict/annotate/polyline.h"
#include "depict/annotate/surface.h"

namespace depict {
namespace {

using namespace annotate;

// n thin crossing cylinders: every build meshes n surfaces.
Model cylinders(int n) {
  Model m;
  for (int i = 0; i < n; ++i) {
    Primitive p;
    p.id = i;
    const double y = 0.01 * i;
    p.cylinder.spine = resample_polyline(testing::segment({0.0, y}, {1.0, y + 0.3}, 2), 64);
    p.cylinder.scale_handles = {{0.0, 0.05}, {1.0, 0.05}};
    p.cylinder.tilt_handles = {{0.0, 0.0}, {1.0, 0.0}};
    m.primitives.push_back(p);
  }
  return m;
}

// Runs work() on its own thread, cancels the token once its progress passes
// `after`, and returns the progress just after cancel() and once work() stopped.
template <typename Work>
std::pair<double, double> cancel_midway(CancelToken& token, double after, Work work, bool& threw) {
  std::atomic<bool> done{false};
  threw = false;
  std::thread worker([&] {
    try {
      work();
    } catch (const Cancelled&) {
      threw = true;
    }
    done = true;
  });
  while (token.progress() < after && !done) std::this_thread::yield();
  token.cancel();
  const double at_cancel = token.progress();
  worker.join();
  return {at_cancel, token.progress()};
}

TEST(CancelToken, CheckThrowsOnlyOnceCancelledAndResetClearsIt) {
  CancelToken token;
  EXPECT_NO_THROW(token.check());
  EXPECT_NO_THROW(check_cancelled(nullptr));
  token.set_progress(1.5);
  EXPECT_EQ(token.progress(), 1.0);
  token.set_progress(-1.0);
  EXPECT_EQ(token.progress(), 0.0);
  report_progress(&token, 1, 4);
  EXPECT_EQ(token.progress(), 0.25);
  token.cancel();
  EXPECT_TRUE(token.cancelled());
  EXPECT_THROW(token.check(), Cancelled);
  EXPECT_THROW(check_cancelled(&token), Cancelled);
  token.reset();
  EXPECT_FALSE(token.cancelled());
  EXPECT_EQ(token.progress(), 0.0);
}

TEST(CancelToken, ModelBuildReportsPrimitivesMeshed) {
  CancelToken token;
  ModelBuilder builder;
  const ModelResult result = builder.build(cylinders(4), &token);
  EXPECT_EQ(result.parts.size(), 4u);
  EXPECT_EQ(token.progress(), 1.0);
}

TEST(CancelToken, CancelledModelBuildThrowsAndKeepsTheCache) {
  ModelBuilder builder;
  const Model small = cylinders(3);
  const ModelResult before = builder.build(small);
  CancelToken token;
  token.cancel();
  Model changed = cylinders(5);
  EXPECT_THROW(builder.build(changed, &token), Cancelled);
  EXPECT_EQ(builder.cached_primitives(), 3);
  // The cache is the one of `small`: rebuilding it meshes nothing.
  const ModelResult again = builder.build(small);
  EXPECT_EQ(builder.surfaces_generated(), 0);
  EXPECT_EQ(again.V, before.V);
}

TEST(CancelToken, CancelStopsAModelBuildWithinOnePrimitive) {
  constexpr int n = 200;
  const Model model = cylinders(n);
  CancelToken token;
  ModelBuilder builder;
  bool threw = false;
  const auto [at_cancel, at_end] = cancel_midway(token, 0.1, [&] { builder.build(model, &token); }, threw);
  ASSERT_TRUE(threw) << "the build finished before it was cancelled";
  EXPECT_GE(at_cancel, 0.1);
  EXPECT_LE(at_end, at_cancel + 1.0 / n + 1e-12) << "primitives were meshed after cancel()";
  EXPECT_EQ(builder.cached_primitives(), 0);
}

TEST(CancelToken, CancelledSurfaceStopsEveryTracingThread) {
  GeneralizedCylinder gc = solve_cylinder(cylinders(1).primitives[0].cylinder);
  SurfaceOptions options;
  options.threads = 4;
  CancelToken token;
  token.cancel();
  EXPECT_THROW(cylinder_surface(gc, options, &token), Cancelled);
  token.reset();
  EXPECT_EQ(cylinder_surface(gc, options, &token).V, cylinder_surface(gc, options).V);
}

TEST(CancelToken, CancelStopsTheBlendWithinOneIteration) {
  EllipsoidSpec a, b;
  a.ellipse.major = b.ellipse.major = 1.0;
  a.ellipse.minor = b.ellipse.minor = 0.4;
  b.ellipse.center = Eigen::Vector2d(0.8, 0.0);
  SurfaceOptions fine;
  fine.segments = fine.ellipsoid_rings = 64;
  const PrimitiveMesh ma = ellipsoid_surface(solve_ellipsoid(a), fine), mb = ellipsoid_surface(solve_ellipsoid(b), fine);
  const std::vector<PartSurface> parts{{ma.V, ma.F}, {mb.V, mb.F}};
  constexpr int iterations = 10000;
  CancelToken token;
  bool threw = false;
  const auto [at_cancel, at_end] = cancel_midway(
      token, 0.6, [&] { blend_junctions(ma.V, ma.F, parts, 0.3, iterations, &token); }, threw);
  ASSERT_TRUE(threw) << "the blend finished before it was cancelled";
  EXPECT_LE(at_end, at_cancel + 0.5 / iterations + 1e-12) << "iterations ran after cancel()";
  token.reset();
  EXPECT_EQ(blend_junctions(ma.V, ma.F, parts, 0.3, 3, &token), blend_junctions(ma.V, ma.F, parts, 0.3, 3));
}

}  // namespace
}  // namespace depict
