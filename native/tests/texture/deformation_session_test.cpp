// Tests for depict/texture/deformation_session.h: exactness, incremental ==
// from-scratch, pushpins, plastic memory, glue walls, radius, fold-overs
// (thesis Fig. 1.8) and the error cases.
#include "depict/texture/deformation_session.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "depict/texture/errors.h"
#include "depict/texture/lscm.h"
#include "depict/texture/radius_widget.h"
#include "texture/texture_fixtures.h"

namespace depict::texture {
namespace {

using testing::curved_grid;
using testing::max_abs_diff;
using testing::point_above;
using testing::reference_solve;
using testing::whole_patch;
using Kind = TextureError::Kind;

struct Fixture {
  geometry::MeshData mesh;
  Patch patch;
  TextureCoords uv;
  explicit Fixture(int n = 24) : mesh(curved_grid(n)), patch(whole_patch(mesh)) {
    uv = free_boundary_parameterization(patch.V, patch.F, patch.boundary);
  }
  SurfacePoint at(double x, double y) const { return point_above(mesh, x, y); }
  // repair_iterations = 0: the linear maps alone (no fold repair).
  DeformationSession session(DeformationEnergy e = DeformationEnergy::kBending,
                             int repair_iterations = SessionOptions{}.repair_iterations) const {
    SessionOptions o;
    o.energy = e;
    o.repair_iterations = repair_iterations;
    return DeformationSession(patch, uv, o);
  }
};

template <typename F>
Kind kind_of(F&& f) {
  try {
    f();
  } catch (const TextureError& e) {
    return e.kind();
  }
  ADD_FAILURE() << "no TextureError";
  return Kind::kInvalidArgument;
}

TEST(DeformationSession, StartsAtRestAndGrabbingMovesNothing) {
  const Fixture fx;
  DeformationSession s = fx.session();
  EXPECT_EQ(s.uv(), fx.uv);
  s.add_constraint(fx.at(0.1, 0.2));
  EXPECT_LT(max_abs_diff(s.uv(), fx.uv), 1e-12);
}

TEST(DeformationSession, ConstraintIsExactAnywhereInAFace) {
  const Fixture fx;
  DeformationSession s = fx.session();
  const SurfacePoint p = fx.at(0.13, -0.27);
  const Eigen::Vector2d target = s.uv_at(p) + Eigen::Vector2d(0.21, -0.08);
  s.add_constraint(p, target);
  EXPECT_LE(s.residual(), 1e-9);
  EXPECT_LT((s.uv_at(p) - target).norm(), 1e-9);
  EXPECT_GT(max_abs_diff(s.uv(), fx.uv), 0.05);
}

TEST(DeformationSession, IncrementalUpdatesMatchFromScratchKktAndNeverRefactor) {
  const Fixture fx;
  DeformationSession s = fx.session(DeformationEnergy::kBending, 0);  // the linear path
  std::vector<ConstraintId> ids;
  const double xs[] = {-0.5, -0.2, 0.1, 0.4, 0.6};
  for (double x : xs) ids.push_back(s.add_constraint(fx.at(x, 0.3 * x)));
  auto expect_matches = [&](const char* step) {
    SCOPED_TRACE(step);
    EXPECT_LE(s.residual(), 1e-9);
    EXPECT_LT(max_abs_diff(s.uv(), reference_solve(s)), 1e-8);
  };
  expect_matches("added");
  const auto solves0 = s.solver().column_solves();
  for (int frame = 1; frame <= 5; ++frame) {
    s.move_constraints({ids[1], ids[3]}, {fx.at(-0.2 + 0.03 * frame, 0.02 * frame), fx.at(0.4, -0.04 * frame)});
    expect_matches("two moving");
  }
  // u and v share the columns: one solve per moved constraint and frame.
  EXPECT_EQ(s.solver().column_solves() - solves0, 10);
  s.move_constraint(ids[0], fx.at(-0.55, -0.1));
  expect_matches("one moving");
  s.set_texture_point(ids[2], s.constraint(ids[2]).texture_point + Eigen::Vector2d(0.05, 0.02));
  expect_matches("new texture point");
  s.remove_constraint(ids[1]);
  expect_matches("removed");
  EXPECT_EQ(s.solver().column_solves() - solves0, 11);
  EXPECT_EQ(s.solver().factorizations(), 1);
}

// Long drags of two live constraints, a third of a triangle leg per event
// (the cached unit columns of SmwConstraintSolver), interleaved with what
// changes the factor (glue, plastic) or the constraint set (pin removal):
// every state equals the from-scratch solve, and the drag never refactors.
TEST(DeformationSession, LongDragsWithCachedColumnsMatchFromScratch) {
  const Fixture fx(20);  // triangle legs 0.1
  DeformationSession s = fx.session(DeformationEnergy::kBending, 0);  // the linear path
  const ConstraintId pin = s.add_constraint(fx.at(-0.5, -0.5));
  s.move_constraint(pin, fx.at(-0.45, -0.52));
  s.release(pin);
  const ConstraintId a = s.add_constraint(fx.at(-0.33, 0.21)), b = s.add_constraint(fx.at(0.27, -0.18));
  auto drag = [&](int events, double phase) {
    for (int e = 1; e <= events; ++e) {
      const double t = phase + 0.11 * e;  // ~0.03 along a circle of radius ~0.3 per event
      s.move_constraints({a, b}, {fx.at(-0.33 + 0.3 * std::sin(t), 0.21 + 0.3 * (1.0 - std::cos(t))),
                                  fx.at(0.27 - 0.25 * (1.0 - std::cos(t)), -0.18 + 0.25 * std::sin(t))});
      if (e % 5 == 0) {
        SCOPED_TRACE("event " + std::to_string(e));
        EXPECT_LE(s.residual(), 1e-9);
        EXPECT_LT(max_abs_diff(s.uv(), reference_solve(s)), 1e-8);
      }
    }
  };
  const auto solves0 = s.solver().factor_solves();
  drag(57, 0.0);  // a whole lap
  // 114 moves, about three per triangle: fewer solves than moves, and the
  // second lap is all cached.
  const auto lap = s.solver().factor_solves() - solves0;
  EXPECT_LT(lap, 114);
  drag(57, 0.0);
  EXPECT_EQ(s.solver().factor_solves() - solves0, lap);
  EXPECT_GT(s.solver().column_cache().hits(), 0);
  EXPECT_EQ(s.solver().factorizations(), 1);
  // Removing the pin changes the constraint set, not the factor.
  s.remove_constraint(pin);
  EXPECT_LT(max_abs_diff(s.uv(), reference_solve(s)), 1e-8);
  drag(10, 0.5);
  // Glue refactors: the cached columns of the old factor must not be used.
  std::vector<int> stroke;
  for (double x = -0.9; x <= 0.9; x += 0.05) stroke.push_back(fx.at(x, -0.75).face);
  s.glue(stroke);
  EXPECT_EQ(s.solver().factorizations(), 2);
  EXPECT_LT(max_abs_diff(s.uv(), reference_solve(s)), 1e-8);
  drag(57, 0.0);  // the first lap's triangles again
  // Plastic: release, convert (refactors, drops the pins), grab and drag again.
  s.release(a);
  s.release(b);
  s.make_plastic();
  EXPECT_EQ(s.num_constraints(), 0);
  const ConstraintId c = s.add_constraint(fx.at(-0.33, 0.21));
  for (int e = 1; e <= 15; ++e) {
    s.move_constraint(c, fx.at(-0.33 + 0.04 * e, 0.21 - 0.02 * e));
    if (e % 5 == 0) {
      EXPECT_LE(s.residual(), 1e-9);
      EXPECT_LT(max_abs_diff(s.uv(), reference_solve(s)), 1e-8);
    }
  }
}

// Large patches solve on two threads (SessionOptions::two_thread_entries);
// forced here on a small one: the same drag, a glue (refactorization) and
// more drag match a one-thread session and the from-scratch solve.
TEST(DeformationSession, TwoThreadSolvesMatchOneThreadAndFromScratch) {
  const Fixture fx(40);
  SessionOptions two, one;
  two.two_thread_entries = 0;
  one.two_thread_entries = std::numeric_limits<Eigen::Index>::max();
  DeformationSession s(fx.patch, fx.uv, two), t(fx.patch, fx.uv, one);
  ASSERT_TRUE(s.solver().solves_on_two_threads());
  ASSERT_FALSE(t.solver().solves_on_two_threads());
  std::vector<ConstraintId> ids;
  for (DeformationSession* session : {&s, &t}) {
    ids = {session->add_constraint(fx.at(-0.4, 0.2)), session->add_constraint(fx.at(0.3, -0.3)),
           session->add_constraint(fx.at(0.5, 0.5))};
    session->release(ids[2]);
  }
  auto drag = [&](int events) {
    for (int e = 1; e <= events; ++e) {
      const std::vector<SurfacePoint> points = {fx.at(-0.4 + 0.02 * e, 0.2 + 0.01 * e),
                                                fx.at(0.3 - 0.015 * e, -0.3 + 0.02 * e)};
      s.move_constraints({ids[0], ids[1]}, points);
      t.move_constraints({ids[0], ids[1]}, points);
    }
    EXPECT_LE(s.residual(), 1e-9);
    EXPECT_LT(max_abs_diff(s.uv(), t.uv()), 1e-12);
    EXPECT_LT(max_abs_diff(s.uv(), reference_solve(s)), 1e-8);
  };
  drag(12);
  std::vector<int> stroke;
  for (double x = -0.9; x <= 0.9; x += 0.05) stroke.push_back(fx.at(x, -0.75).face);
  s.glue(stroke);
  t.glue(stroke);
  EXPECT_TRUE(s.solver().solves_on_two_threads());
  drag(12);
  EXPECT_EQ(s.solver().factorizations(), 2);
}

TEST(DeformationSession, RemovingPushpinsSpringsBackToTheUnconstrainedState) {
  // Fig. 1.5: squeeze with two pins, stretch with two more, remove the
  // first two: the texture bounces back to what the last two alone give.
  const Fixture fx;
  DeformationSession s = fx.session();
  const ConstraintId a = s.add_constraint(fx.at(-0.4, 0.0));
  const ConstraintId b = s.add_constraint(fx.at(0.4, 0.0));
  s.move_constraints({a, b}, {fx.at(-0.25, 0.0), fx.at(0.25, 0.0)});
  s.release(a);
  s.release(b);
  EXPECT_EQ(s.constraint(a).kind, ConstraintKind::kPushpin);
  const ConstraintId c = s.add_constraint(fx.at(0.0, -0.4));
  const ConstraintId d = s.add_constraint(fx.at(0.0, 0.4));
  s.move_constraints({c, d}, {fx.at(0.0, -0.6), fx.at(0.0, 0.6)});
  s.release(c);
  s.release(d);

  DeformationSession only_cd = fx.session();
  only_cd.add_constraint(s.constraint(c).point, s.constraint(c).texture_point);
  only_cd.add_constraint(s.constraint(d).point, s.constraint(d).texture_point);
  s.remove_constraint(a);
  s.remove_constraint(b);
  EXPECT_LT(max_abs_diff(s.uv(), only_cd.uv()), 1e-10);
  s.remove_constraint(c);
  s.remove_constraint(d);
  EXPECT_LT(max_abs_diff(s.uv(), fx.uv), 1e-12);
  EXPECT_EQ(s.solver().factorizations(), 1);
}

TEST(DeformationSession, PlasticConversionKeepsTheTextureAndLaterEditsCompose) {
  // Fig. 1.4: squeeze plastically, then stretch elsewhere; releasing the
  // stretch returns to the squeezed state, not to the original.
  const Fixture fx;
  DeformationSession s = fx.session();
  const ConstraintId a = s.add_constraint(fx.at(-0.3, 0.1));
  s.move_constraint(a, fx.at(-0.1, 0.1));
  s.release(a);
  const TextureCoords squeezed = s.uv();
  const Eigen::Vector2d a_texture = s.constraint(a).texture_point;
  s.make_plastic();
  EXPECT_EQ(s.uv(), squeezed);  // bit for bit
  EXPECT_EQ(s.num_constraints(), 0);
  EXPECT_EQ(s.metric(), RestMetric::kTexture);
  EXPECT_EQ(s.rest_uv(), squeezed);
  EXPECT_EQ(s.solver().factorizations(), 2);
  // Plastic memory: the squeezed feature stays where it was put.
  EXPECT_LT((s.uv_at(fx.at(-0.1, 0.1)) - a_texture).norm(), 1e-9);

  const ConstraintId b = s.add_constraint(fx.at(0.5, -0.2));
  s.move_constraint(b, fx.at(0.65, -0.3));
  EXPECT_LE(s.residual(), 1e-9);
  EXPECT_LT(max_abs_diff(s.uv(), reference_solve(s)), 1e-8);
  // Composes on top of the squeeze: the same as a session whose rest state
  // is the squeezed texture (what a saved plastic state restores to).
  SessionOptions restored;
  restored.metric = RestMetric::kTexture;
  DeformationSession from_squeezed(fx.patch, squeezed, restored);
  from_squeezed.add_constraint(s.constraint(b).point, s.constraint(b).texture_point);
  EXPECT_LT(max_abs_diff(s.uv(), from_squeezed.uv()), 1e-10);
  s.remove_constraint(b);
  // ... and springs back to it, not to the original placement.
  EXPECT_LT(max_abs_diff(s.uv(), squeezed), 1e-12);
  EXPECT_GT(max_abs_diff(s.uv(), fx.uv), 0.01);
}

// Vertices glued by the ring under a circle in the xy-plane.
std::vector<int> ring_faces(const Fixture& fx, const Eigen::Vector2d& c, double r) {
  ScreenPoints screen = fx.mesh.V.leftCols<2>();
  return faces_under_circle(screen, fx.mesh.F, c, r);
}

TEST(DeformationSession, GlueRingIsAWallInBothDirections) {
  const Fixture fx(30);
  DeformationSession s = fx.session();
  const Eigen::Vector2d centre(0.05, 0.0);
  const double r = 0.45;
  const TextureCoords before = s.uv();
  const GlueId g = s.glue(ring_faces(fx, centre, r));
  EXPECT_LT(max_abs_diff(s.uv(), before), 1e-12);  // gluing moves nothing
  EXPECT_EQ(s.solver().factorizations(), 2);       // one refactorization per stroke
  const std::vector<char> glued = s.glued_mask();
  auto region = [&](int v) {  // -1 inside free, +1 outside free, 0 glued or boundary
    if (glued[v] || s.patch().boundary_mask()[v]) return 0;
    return (s.patch().V.row(v).head<2>().transpose() - centre).norm() < r ? -1 : 1;
  };
  auto changed = [&](const TextureCoords& a, const TextureCoords& b, int side) {
    double worst = 0.0;
    for (int v = 0; v < s.patch().num_vertices(); ++v)
      if (region(v) == side) worst = std::max(worst, (a.row(v) - b.row(v)).norm());
    return worst;
  };
  // Inside edit: the outside does not move.
  const ConstraintId in = s.add_constraint(fx.at(0.05, 0.05));
  s.move_constraint(in, fx.at(0.2, 0.1));
  EXPECT_GT(changed(s.uv(), before, -1), 1e-3);
  EXPECT_LT(changed(s.uv(), before, +1), 1e-13);
  const TextureCoords after_inside = s.uv();
  // Outside edit: the inside does not move.
  const ConstraintId out = s.add_constraint(fx.at(0.75, -0.6));
  s.move_constraint(out, fx.at(0.6, -0.7));
  EXPECT_GT(changed(s.uv(), after_inside, +1), 1e-3);
  EXPECT_LT(changed(s.uv(), after_inside, -1), 1e-13);
  EXPECT_LT(max_abs_diff(s.uv(), reference_solve(s)), 1e-8);
  // Without the wall the inside edit does reach outside.
  s.unglue(g);
  EXPECT_LT(max_abs_diff(s.uv(), reference_solve(s)), 1e-8);
  EXPECT_GT(changed(s.uv(), after_inside, +1), 1e-4);
}

TEST(DeformationSession, GluingADeformedRegionMovesNothing) {
  const Fixture fx(24);
  DeformationSession s = fx.session();
  const ConstraintId a = s.add_constraint(fx.at(0.0, 0.0));
  s.move_constraint(a, fx.at(0.15, 0.1));
  s.release(a);
  const TextureCoords bent = s.uv();
  // A stroke right through the bent area.
  std::vector<int> stroke;
  for (double x = -0.6; x <= 0.6; x += 0.02) stroke.push_back(fx.at(x, 0.25).face);
  s.glue(stroke);
  EXPECT_LT(max_abs_diff(s.uv(), bent), 1e-12);
  EXPECT_GT(s.frozen_bending().cwiseAbs().maxCoeff(), 0.0);
  EXPECT_LT(max_abs_diff(s.uv(), reference_solve(s)), 1e-8);
  // Removing the pin springs back, but the glued stroke stays put.
  s.remove_constraint(a);
  EXPECT_LT(max_abs_diff(s.uv(), reference_solve(s)), 1e-8);
  const std::vector<char> glued = s.glued_mask();
  for (int v = 0; v < s.patch().num_vertices(); ++v) {
    if (glued[v]) {
      EXPECT_EQ(s.uv().row(v), bent.row(v));
    }
  }
}

// Saving and reopening a session (the add-on stores uv, glue faces and
// frozen bending values): glue applied at two moments, with the pin moved
// in between, is restored exactly only with the saved frozen values.
TEST(DeformationSession, GlueAppliedAtSeveralTimesRestoresWithFrozenBending) {
  const Fixture fx(24);
  DeformationSession s = fx.session();
  const ConstraintId a = s.add_constraint(fx.at(0.0, 0.0));
  s.move_constraint(a, fx.at(0.12, 0.08));
  std::vector<int> first, second;
  for (double x = -0.6; x <= 0.6; x += 0.02) first.push_back(fx.at(x, 0.3).face);
  s.glue(first);
  s.move_constraint(a, fx.at(0.05, -0.1));
  for (double x = -0.6; x <= 0.6; x += 0.02) second.push_back(fx.at(x, -0.3).face);
  s.glue(second);
  s.move_constraint(a, fx.at(-0.08, 0.05));
  s.release(a);
  const ConstraintInfo pin = s.constraint(a);

  std::vector<int> all = first;
  all.insert(all.end(), second.begin(), second.end());
  auto restore = [&](const TextureCoords* frozen) {
    DeformationSession r = fx.session();
    r.glue(all, nullptr, &s.uv(), frozen);
    r.add_constraint(pin.point, pin.texture_point, ConstraintKind::kPushpin);
    return r;
  };
  const DeformationSession exact = restore(&s.frozen_bending());
  EXPECT_LT(max_abs_diff(exact.uv(), s.uv()), 1e-10);
  EXPECT_LT(max_abs_diff(exact.frozen_bending(), s.frozen_bending()), 1e-14);
  EXPECT_EQ(exact.glued_mask(), s.glued_mask());
  // Freezing at the final state instead moves the texture.
  const DeformationSession refrozen = restore(nullptr);
  EXPECT_GT(max_abs_diff(refrozen.uv(), s.uv()), 1e-6);
  // Wrong size: an error, nothing changes.
  DeformationSession r = fx.session();
  const TextureCoords wrong = TextureCoords::Zero(3, 2);
  EXPECT_EQ(kind_of([&] { r.glue(all, nullptr, nullptr, &wrong); }), Kind::kInvalidArgument);
  EXPECT_TRUE(r.glue_ids().empty());
}

TEST(DeformationSession, RadiusWidgetLimitsTheEditToTheCircle) {
  const Fixture fx(30);
  DeformationSession s = fx.session();
  const Eigen::Vector2d centre(-0.2, 0.15);
  const double r = 0.3;
  const TextureCoords before = s.uv();
  s.glue(ring_faces(fx, centre, r));
  const ConstraintId c = s.add_constraint(fx.at(centre.x(), centre.y()));
  s.move_constraint(c, fx.at(centre.x() + 0.1, centre.y() - 0.05));
  double outside = 0.0, inside = 0.0;
  for (int v = 0; v < s.patch().num_vertices(); ++v) {
    const double d = (s.patch().V.row(v).head<2>().transpose() - centre).norm();
    const double moved = (s.uv().row(v) - before.row(v)).norm();
    (d >= r ? outside : inside) = std::max(d >= r ? outside : inside, moved);
  }
  EXPECT_LT(outside, 1e-13);
  EXPECT_GT(inside, 1e-3);
}

TEST(DeformationSession, GlueAbsorbsCoveredPushpinsAndRefusesLiveOnes) {
  const Fixture fx;
  DeformationSession s = fx.session();
  const SurfacePoint p = fx.at(0.2, 0.2);
  const ConstraintId live = s.add_constraint(p);
  s.move_constraint(live, fx.at(0.25, 0.22));
  const TextureCoords before = s.uv();
  std::vector<int> faces = {p.face};
  EXPECT_EQ(kind_of([&] { s.glue(faces); }), Kind::kConstraintInsideGlue);
  EXPECT_EQ(s.uv(), before);
  EXPECT_TRUE(s.glue_ids().empty());
  s.release(live);
  const SurfacePoint q = s.constraint(live).point;
  std::vector<ConstraintId> absorbed;
  s.glue({q.face}, &absorbed);
  ASSERT_EQ(absorbed.size(), 1u);
  EXPECT_EQ(absorbed[0], live);
  EXPECT_EQ(s.num_constraints(), 0);
  EXPECT_LT(max_abs_diff(s.uv(), before), 1e-12);  // the glue holds it where the pin did
}

TEST(DeformationSession, FoldOversBendingNoneHarmonicSome) {
  // Fig. 1.8: a large interior constraint displacement on a curved mesh.
  const Fixture fx(24);
  // The linear maps alone: bending does not fold, harmonic does.
  DeformationSession bending = fx.session(DeformationEnergy::kBending, 0);
  DeformationSession harmonic = fx.session(DeformationEnergy::kHarmonic, 0);
  // With fold repair the harmonic drag is fold-free, the constraint exact
  // or clamped (held where the last fold-free iterate put it).
  DeformationSession repaired = fx.session(DeformationEnergy::kHarmonic);
  ASSERT_EQ(count_flipped_triangles(fx.patch.F, fx.uv), 0);
  ConstraintId repaired_id = 0;
  for (DeformationSession* s : {&bending, &harmonic, &repaired}) {
    const ConstraintId id = s->add_constraint(fx.at(-0.05, 0.02));
    s->move_constraint(id, fx.at(0.4, 0.25));
    EXPECT_LE(s->residual(), 1e-9);
    repaired_id = id;
  }
  EXPECT_EQ(count_flipped_triangles(fx.patch.F, bending.uv()), 0);
  EXPECT_FALSE(bending.fold_report().repaired);
  EXPECT_GT(count_flipped_triangles(fx.patch.F, harmonic.uv()), 0);
  EXPECT_GT(repaired.fold_report().linear_flips, 0);
  EXPECT_TRUE(repaired.fold_report().repaired);
  EXPECT_EQ(count_flipped_triangles(fx.patch.F, repaired.uv()), 0);
  EXPECT_TRUE(repaired.flipped_faces().empty());
  const ConstraintInfo c = repaired.constraint(repaired_id);
  EXPECT_EQ(c.clamped, repaired.clamped());
  if (!c.clamped) {
    EXPECT_LE((repaired.uv_at(c.point) - c.texture_point).norm(), 1e-9);
  }
  repaired.release(repaired_id);
  EXPECT_EQ(count_flipped_triangles(fx.patch.F, repaired.uv()), 0);
  EXPECT_LE(repaired.residual(), 1e-9);
  EXPECT_FALSE(repaired.clamped());
  EXPECT_LE((repaired.uv_at(c.point) - repaired.constraint(repaired_id).texture_point).norm(), 1e-9);
}

TEST(DeformationSession, ErrorsLeaveTheSessionUnchanged) {
  const Fixture fx;
  DeformationSession s = fx.session();
  const SurfacePoint p = fx.at(0.1, 0.1);
  const ConstraintId a = s.add_constraint(p, s.uv_at(p) + Eigen::Vector2d(0.02, 0.0));
  const TextureCoords before = s.uv();
  auto unchanged = [&] {
    EXPECT_EQ(s.uv(), before);
    EXPECT_EQ(s.num_constraints(), 1);
  };
  EXPECT_EQ(kind_of([&] { s.add_constraint(p, s.constraint(a).texture_point); }), Kind::kDuplicateConstraint);
  unchanged();
  EXPECT_EQ(kind_of([&] { s.add_constraint(p, Eigen::Vector2d(0.3, 0.3)); }), Kind::kContradictoryConstraint);
  unchanged();
  EXPECT_EQ(kind_of([&] { s.add_constraint({-1, Eigen::Vector3d(1, 0, 0)}); }), Kind::kInvalidArgument);
  EXPECT_EQ(kind_of([&] { s.add_constraint({p.face, Eigen::Vector3d(0.7, 0.7, 0.7)}); }), Kind::kInvalidArgument);
  EXPECT_EQ(kind_of([&] { s.remove_constraint(999); }), Kind::kUnknownId);
  EXPECT_EQ(kind_of([&] { s.make_plastic(); }), Kind::kLiveConstraints);
  unchanged();
  // A point on the boundary edge of a boundary face is fixed.
  const SurfacePoint corner = fx.at(-1.0, -1.0);
  EXPECT_EQ(kind_of([&] { s.add_constraint(corner); }), Kind::kConstraintOnBoundary);
  unchanged();
  // A point inside glue.
  const SurfacePoint g = fx.at(-0.5, 0.5);
  s.glue({g.face});
  const TextureCoords glued = s.uv();
  EXPECT_EQ(kind_of([&] { s.add_constraint(g); }), Kind::kConstraintInsideGlue);
  EXPECT_EQ(kind_of([&] { s.move_constraint(a, g); }), Kind::kConstraintInsideGlue);
  EXPECT_EQ(s.uv(), glued);
  EXPECT_EQ(s.num_constraints(), 1);
}

TEST(DeformationSession, PickOutsideThePatch) {
  const geometry::MeshData m = curved_grid(20);
  const geometry::TriangleMesh mesh(m.V, m.F);
  const Patch small = grow_disk_patch(mesh, point_above(m, 0.0, 0.0), 0.5);
  const TextureCoords uv = free_boundary_parameterization(small.V, small.F, small.boundary);
  DeformationSession s(small, uv);
  EXPECT_EQ(kind_of([&] { s.add_constraint(point_above(m, 0.9, 0.9)); }), Kind::kPickOutsidePatch);
  EXPECT_EQ(kind_of([&] { s.uv_at(point_above(m, 0.9, 0.9)); }), Kind::kPickOutsidePatch);
  EXPECT_EQ(s.num_constraints(), 0);
}

TEST(DeformationSession, MoreConstraintsThanThePatchCanSatisfy) {
  // 3 by 3 cells: 4 interior vertices, so at most 4 independent constraints.
  const geometry::MeshData m = testing::flat_grid(3);
  const Patch patch = whole_patch(m);
  DeformationSession s(patch, free_boundary_parameterization(patch.V, patch.F, patch.boundary));
  const double pts[][2] = {{-0.3, -0.3}, {0.3, -0.3}, {0.3, 0.3}, {-0.3, 0.3}, {0.0, 0.05}};
  for (int i = 0; i < 4; ++i) s.add_constraint(point_above(m, pts[i][0], pts[i][1]));
  const TextureCoords before = s.uv();
  EXPECT_EQ(kind_of([&] { s.add_constraint(point_above(m, pts[4][0], pts[4][1])); }), Kind::kTooManyConstraints);
  EXPECT_EQ(s.num_constraints(), 4);
  EXPECT_EQ(s.uv(), before);
}

TEST(DeformationSession, PlasticRefusesFoldedTexture) {
  const Fixture fx;
  DeformationSession s = fx.session(DeformationEnergy::kHarmonic, 0);  // linear: it folds
  const ConstraintId id = s.add_constraint(fx.at(-0.05, 0.02));
  s.move_constraint(id, fx.at(0.4, 0.25));
  s.release(id);
  ASSERT_GT(count_flipped_triangles(fx.patch.F, s.uv()), 0);
  const TextureCoords before = s.uv();
  EXPECT_EQ(kind_of([&] { s.make_plastic(); }), Kind::kFoldedTexture);
  EXPECT_EQ(s.uv(), before);
  EXPECT_EQ(s.num_constraints(), 1);
}

TEST(DeformationSession, EachTextureHasItsOwnSession) {
  const Fixture fx;
  DeformationSession first = fx.session();
  DeformationSession second = fx.session();
  const ConstraintId id = first.add_constraint(fx.at(0.0, 0.0));
  first.move_constraint(id, fx.at(0.2, 0.0));
  second.glue({fx.at(0.5, 0.5).face});
  EXPECT_EQ(second.uv(), fx.uv);
  EXPECT_EQ(second.num_constraints(), 0);
  EXPECT_TRUE(first.glue_ids().empty());
  first.release(id);
  first.make_plastic();
  EXPECT_EQ(second.plastic_conversions(), 0);
  EXPECT_EQ(second.uv(), fx.uv);
}

}  // namespace
}  // namespace depict::texture
