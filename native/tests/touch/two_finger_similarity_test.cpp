// Tests for include/depict/touch/two_finger_similarity.h: the similarity
// two fingers define (thesis Fig. 1.3) keeps the texture points under the
// fingers under them, and TwoFingerPlacement over replayed frames.
#include "depict/touch/two_finger_similarity.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "touch/fake_devices.h"
#include "touch/touch_script.h"

namespace depict::touch {
namespace {

using testing::feed_all;
using testing::info_of;
using testing::kTouchscreen;
using testing::TouchScript;

constexpr double kExact = 1e-12;

double distance(const Point2& a, const Point2& b) { return std::hypot(a.x - b.x, a.y - b.y); }

#define EXPECT_POINT_NEAR(a, b, tol)   \
  do {                                 \
    const Point2 pa_ = (a);            \
    const Point2 pb_ = (b);            \
    EXPECT_NEAR(pa_.x, pb_.x, (tol));  \
    EXPECT_NEAR(pa_.y, pb_.y, (tol));  \
  } while (0)

TEST(Similarity2D, KnownTransforms) {
  // Second finger from (1, 0) to (0, 2) around a fixed first finger: scale
  // 2, a quarter turn.
  auto s = similarity_from_two_fingers({0, 0}, {1, 0}, {0, 0}, {0, 2});
  ASSERT_TRUE(s);
  EXPECT_NEAR(s->scale(), 2.0, kExact);
  EXPECT_NEAR(s->rotation(), M_PI / 2, kExact);
  EXPECT_POINT_NEAR(s->apply({1, 1}), (Point2{-2, 2}), kExact);

  // Both fingers moved by the same vector: a translation.
  s = similarity_from_two_fingers({1, 2}, {4, 6}, {11, -3}, {14, 1});
  ASSERT_TRUE(s);
  EXPECT_NEAR(s->a_re, 1.0, kExact);
  EXPECT_NEAR(s->a_im, 0.0, kExact);
  EXPECT_NEAR(s->tx, 10.0, kExact);
  EXPECT_NEAR(s->ty, -5.0, kExact);

  // Pinch apart symmetrically: scale about the midpoint, which stays.
  s = similarity_from_two_fingers({-1, 0}, {1, 0}, {-3, 0}, {3, 0});
  ASSERT_TRUE(s);
  EXPECT_NEAR(s->scale(), 3.0, kExact);
  EXPECT_NEAR(s->rotation(), 0.0, kExact);
  EXPECT_POINT_NEAR(s->apply({0, 0}), (Point2{0, 0}), kExact);
}

TEST(Similarity2D, CoincidentStartHasNoSimilarity) {
  EXPECT_FALSE(similarity_from_two_fingers({1, 1}, {1, 1}, {0, 0}, {2, 2}));
  EXPECT_FALSE(similarity_from_two_fingers({1, 1}, {1, 1 + 1e-10}, {0, 0}, {2, 2}));
  EXPECT_TRUE(similarity_from_two_fingers({1, 1}, {1, 1 + 1e-10}, {0, 0}, {2, 2}, 1e-11));
  // Fingers pinched onto one point: scale 0, reported as such.
  const auto s = similarity_from_two_fingers({0, 0}, {1, 0}, {5, 5}, {5, 5});
  ASSERT_TRUE(s);
  EXPECT_EQ(s->scale(), 0.0);
}

TEST(Similarity2D, PartsInverseAndComposition) {
  const Similarity2D s = Similarity2D::from_parts(1.5, 0.7, -2.0, 3.0);
  EXPECT_NEAR(s.scale(), 1.5, kExact);
  EXPECT_NEAR(s.rotation(), 0.7, kExact);
  const Similarity2D t = Similarity2D::from_parts(0.25, -2.0, 1.0, 1.0);
  const Point2 p{0.3, -0.9};
  EXPECT_POINT_NEAR(s.then(t).apply(p), t.apply(s.apply(p)), kExact);
  EXPECT_POINT_NEAR(s.inverse().apply(s.apply(p)), p, kExact);
  const Similarity2D id = s.then(s.inverse());
  EXPECT_NEAR(id.a_re, 1.0, kExact);
  EXPECT_NEAR(id.a_im, 0.0, kExact);
  EXPECT_NEAR(id.tx, 0.0, kExact);
  EXPECT_NEAR(id.ty, 0.0, kExact);
}

// Fig. 1.3: the texture is placed on the screen by a similarity P (texture
// coordinates -> screen). Fingers land on p0, p1, over texture points
// u_i = P^-1(p_i), and move to q0, q1. The new placement P' = S ∘ P puts
// u_i exactly under q_i, and stays a similarity.
TEST(Similarity2D, TexturePointsUnderTheFingersStayUnderThem) {
  std::mt19937_64 rng(20240611);
  std::uniform_real_distribution<double> coord(0.0, 1.6);  // a 16:10 region, isotropic units
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  std::uniform_real_distribution<double> scale(0.2, 5.0);
  for (int trial = 0; trial < 1000; ++trial) {
    const Similarity2D placement =
        Similarity2D::from_parts(scale(rng), angle(rng), coord(rng), coord(rng));
    const Point2 p0{coord(rng), coord(rng)}, p1{coord(rng), coord(rng)};
    const Point2 q0{coord(rng), coord(rng)}, q1{coord(rng), coord(rng)};
    if (distance(p0, p1) < 1e-3) continue;
    const auto s = similarity_from_two_fingers(p0, p1, q0, q1);
    ASSERT_TRUE(s);
    const Similarity2D moved = placement.then(*s);
    const Point2 u0 = placement.inverse().apply(p0);
    const Point2 u1 = placement.inverse().apply(p1);
    SCOPED_TRACE(trial);
    EXPECT_POINT_NEAR(moved.apply(u0), q0, kExact);
    EXPECT_POINT_NEAR(moved.apply(u1), q1, kExact);
    // Uniform scale: every distance scales by |q1 - q0| / |p1 - p0|.
    const Point2 v{coord(rng), coord(rng)}, w{coord(rng), coord(rng)};
    EXPECT_NEAR(distance(moved.apply(v), moved.apply(w)),
                distance(placement.apply(v), placement.apply(w)) * distance(q0, q1) /
                    distance(p0, p1),
                1e-9);
  }
}

TEST(Similarity2D, PixelScaleCoordinatesAreExactRelativeToTheirSize) {
  const Point2 p0{312.5, 801.25}, p1{1544.0, 210.0}, q0{900.0, 1000.0}, q1{120.75, 64.5};
  const auto s = similarity_from_two_fingers(p0, p1, q0, q1);
  ASSERT_TRUE(s);
  EXPECT_POINT_NEAR(s->apply(p0), q0, kExact * 2000);
  EXPECT_POINT_NEAR(s->apply(p1), q1, kExact * 2000);
}

// Replayed two-finger frames through the state machine: the device is
// 200 x 100 mm, so normalized positions times (200, 100) are millimetres.
class Placement : public ::testing::Test {
 protected:
  Point2 mm(int raw_x, int raw_y) const { return {raw_x / 20.0, raw_y / 20.0}; }
  std::vector<TwoFingerPlacement::Update> replay(TouchScript& s) {
    std::vector<TwoFingerPlacement::Update> out;
    for (const TouchFrame& f : feed_all(machine_, s.take())) {
      if (auto u = placement_.update(f)) out.push_back(*u);
    }
    return out;
  }
  SlotStateMachine machine_{info_of(kTouchscreen)};
  TwoFingerPlacement placement_{200.0, 100.0};
};

TEST_F(Placement, TwoFingersDriveTheSimilarity) {
  TouchScript s;
  s.down(0, 1000, 500).down(1, 3000, 1500).frame();
  auto u = replay(s);
  ASSERT_EQ(u.size(), 1u);
  EXPECT_TRUE(u[0].began);
  EXPECT_EQ(u[0].fingers, 2);
  EXPECT_NEAR(u[0].transform.scale(), 1.0, kExact);

  // Rotate and spread: finger 0 stays, finger 1 swings.
  s.move(1, 1000, 1900).frame().move(0, 1400, 300).frame();
  u = replay(s);
  ASSERT_EQ(u.size(), 2u);
  const Similarity2D& last = u[1].transform;
  EXPECT_POINT_NEAR(last.apply(mm(1000, 500)), mm(1400, 300), kExact);
  EXPECT_POINT_NEAR(last.apply(mm(3000, 1500)), mm(1000, 1900), kExact);
  const auto direct = similarity_from_two_fingers(mm(1000, 500), mm(3000, 1500), mm(1400, 300),
                                                  mm(1000, 1900));
  ASSERT_TRUE(direct);
  EXPECT_NEAR(last.scale(), direct->scale(), kExact);
  EXPECT_NEAR(last.rotation(), direct->rotation(), kExact);
}

TEST_F(Placement, FingersArrivingAndLeavingNeverMakeTheTextureJump) {
  TouchScript s;
  // One finger: a drag.
  s.down(0, 1000, 500).frame().move(0, 1200, 600).frame();
  auto u = replay(s);
  ASSERT_EQ(u.size(), 2u);
  EXPECT_EQ(u[1].fingers, 1);
  EXPECT_POINT_NEAR(u[1].transform.apply(mm(1000, 500)), mm(1200, 600), kExact);

  // A second finger lands: same transform in that frame.
  s.down(1, 3000, 1000).frame();
  u = replay(s);
  ASSERT_EQ(u.size(), 1u);
  EXPECT_EQ(u[0].fingers, 2);
  EXPECT_FALSE(u[0].began);
  EXPECT_POINT_NEAR(u[0].transform.apply(mm(1000, 500)), mm(1200, 600), kExact);

  // Both move: the point under finger 0 since the start and the point under
  // finger 1 since it landed stay under them.
  const Point2 under1 = u[0].transform.inverse().apply(mm(3000, 1000));
  s.move(0, 800, 800).move(1, 3600, 400).frame();
  u = replay(s);
  ASSERT_EQ(u.size(), 1u);
  EXPECT_POINT_NEAR(u[0].transform.apply(mm(1000, 500)), mm(800, 800), kExact);
  EXPECT_POINT_NEAR(u[0].transform.apply(under1), mm(3600, 400), kExact);

  // A third finger is ignored.
  s.down(2, 2000, 2000).frame();
  u = replay(s);
  ASSERT_EQ(u.size(), 1u);
  EXPECT_EQ(u[0].fingers, 2);

  // Finger 0 lifts: finger 1 alone drags on from where the texture is.
  const Similarity2D before_lift = u[0].transform;
  s.up(0).frame().move(1, 3700, 500).frame();
  u = replay(s);
  ASSERT_EQ(u.size(), 2u);
  EXPECT_EQ(u[0].fingers, 1);
  EXPECT_NEAR(u[0].transform.tx, before_lift.tx, kExact);
  EXPECT_NEAR(u[0].transform.ty, before_lift.ty, kExact);
  EXPECT_POINT_NEAR(u[1].transform.apply(under1), mm(3700, 500), kExact);
  EXPECT_NEAR(u[1].transform.scale(), before_lift.scale(), kExact);

  // The last driving finger lifts: the gesture ends; the ignored third
  // finger does not start a new one.
  s.up(1).frame().move(2, 2100, 2000).frame();
  u = replay(s);
  ASSERT_EQ(u.size(), 1u);
  EXPECT_TRUE(u[0].ended);
  EXPECT_EQ(u[0].fingers, 0);
  EXPECT_FALSE(placement_.active());
}

TEST_F(Placement, FramesWithoutFingersGiveNoUpdate) {
  EXPECT_FALSE(placement_.update(TouchFrame{}));
  EXPECT_FALSE(placement_.active());
}

}  // namespace
}  // namespace depict::touch
