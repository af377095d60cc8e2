// Tests for include/depict/touch/live_constraint_tracker.h: replayed
// multi-finger frames become add / move / pin events (thesis §1.3: a live
// constraint converts into a pushpin when released).
#include "depict/touch/live_constraint_tracker.h"

#include <gtest/gtest.h>

#include <ostream>

#include "touch/fake_devices.h"
#include "touch/touch_script.h"

namespace depict::touch {

inline bool operator==(const ConstraintEvent& a, const ConstraintEvent& b) {
  return a.kind == b.kind && a.constraint_id == b.constraint_id && a.contact_id == b.contact_id &&
         a.x == b.x && a.y == b.y && a.pressure == b.pressure && a.time_us == b.time_us;
}

inline void PrintTo(const ConstraintEvent& e, std::ostream* os) {
  *os << to_string(e.kind) << "(constraint " << e.constraint_id << ", contact " << e.contact_id
      << ", " << e.x << ", " << e.y << ", t " << e.time_us << ")";
}

namespace {

using testing::feed_all;
using testing::info_of;
using testing::kTouchscreen;
using testing::TouchScript;

constexpr auto kAdd = ConstraintEventKind::add;
constexpr auto kMove = ConstraintEventKind::move;
constexpr auto kPin = ConstraintEventKind::pin;

constexpr std::int64_t t(int frame_index) {
  return TouchScript::kStartUs + frame_index * TouchScript::kPeriodUs;
}

ConstraintEvent ev(ConstraintEventKind kind, int constraint, std::uint64_t contact_id, double x,
                   double y, std::int64_t time_us, std::optional<double> pressure = 0.0) {
  ConstraintEvent e;
  e.kind = kind;
  e.constraint_id = constraint;
  e.contact_id = contact_id;
  e.x = x;
  e.y = y;
  e.pressure = pressure;
  e.time_us = time_us;
  return e;
}

std::vector<ConstraintEvent> replay(LiveConstraintTracker& tracker,
                                    const std::vector<TouchFrame>& frames) {
  std::vector<ConstraintEvent> out;
  for (const TouchFrame& f : frames) {
    for (const ConstraintEvent& e : tracker.apply(f)) out.push_back(e);
  }
  return out;
}

TEST(LiveConstraintTracker, DownMoveUpIsAddMovePin) {
  SlotStateMachine m(info_of(kTouchscreen));
  TouchScript s;
  s.down(0, 1000, 500, 51).down(1, 3000, 1500, 102).frame()
   .move(0, 2000, 500, 51).frame()
   .up(0).frame()
   .move(1, 3000, 1000, 102).frame()
   .up(1).frame();
  LiveConstraintTracker tracker(10, 7);
  const std::vector<ConstraintEvent> expected = {
      ev(kAdd, 7, 1, 0.25, 0.25, t(0), 0.2), ev(kAdd, 8, 2, 0.75, 0.75, t(0), 0.4),
      ev(kMove, 7, 1, 0.5, 0.25, t(1), 0.2),  // contact 2 stationary: nothing
      ev(kPin, 7, 1, 0.5, 0.25, t(2), 0.2),
      ev(kMove, 8, 2, 0.75, 0.5, t(3), 0.4),
      ev(kPin, 8, 2, 0.75, 0.5, t(4), 0.4),
  };
  EXPECT_EQ(replay(tracker, feed_all(m, s.events())), expected);
  EXPECT_EQ(tracker.live_count(), 0u);
}

TEST(LiveConstraintTracker, FingersBeyondTheLimitAreIgnoredForTheirWholeLife) {
  SlotStateMachine m(info_of(kTouchscreen));
  TouchScript s;
  s.down(0, 0, 0).down(1, 400, 0).down(2, 800, 0).frame()
   .move(2, 1200, 0).frame()
   .up(0).frame()
   .move(2, 1600, 0).frame()  // a place is free now, but finger 2 stays ignored
   .up(2).frame();
  LiveConstraintTracker tracker(2);
  const std::vector<ConstraintEvent> expected = {
      ev(kAdd, 0, 1, 0.0, 0.0, t(0)), ev(kAdd, 1, 2, 0.1, 0.0, t(0)),
      ev(kPin, 0, 1, 0.0, 0.0, t(2)),
  };
  EXPECT_EQ(replay(tracker, feed_all(m, s.events())), expected);
  EXPECT_EQ(tracker.live_count(), 1u);
  EXPECT_EQ(tracker.constraint_of(2), 1);
  EXPECT_FALSE(tracker.constraint_of(3));
}

// Frames lost from a full queue: a contact first seen moving is added, one
// first seen lifting is added and pinned at once.
TEST(LiveConstraintTracker, FirstSightAddsWhateverThePhase) {
  SlotStateMachine m(info_of(kTouchscreen));
  TouchScript s;
  s.down(0, 1000, 500).down(1, 3000, 500).frame().move(0, 2000, 500).frame().up(1).frame();
  const std::vector<TouchFrame> frames = feed_all(m, s.events());
  ASSERT_EQ(frames.size(), 3u);
  // Only frame 1 arrives: contact 1 is moving, contact 2 stationary.
  LiveConstraintTracker tracker;
  const std::vector<ConstraintEvent> expected = {
      ev(kAdd, 0, 1, 0.5, 0.25, t(1)),
      ev(kAdd, 1, 2, 0.75, 0.25, t(1)),
  };
  EXPECT_EQ(replay(tracker, {frames[1]}), expected);
  EXPECT_EQ(tracker.constraint_of(1), 0);
  // Only frame 2 arrives: contact 2 is lifting.
  LiveConstraintTracker late;
  const std::vector<ConstraintEvent> expected_late = {
      ev(kAdd, 0, 1, 0.5, 0.25, t(2)),
      ev(kAdd, 1, 2, 0.75, 0.25, t(2)),
      ev(kPin, 1, 2, 0.75, 0.25, t(2)),
  };
  EXPECT_EQ(replay(late, {frames[2]}), expected_late);
  EXPECT_EQ(late.live_count(), 1u);
}

TEST(LiveConstraintTracker, AFinalFramePinsEveryLiveConstraint) {
  SlotStateMachine m(info_of(kTouchscreen));
  TouchScript s;
  s.down(0, 1000, 500).down(1, 3000, 500).frame();
  std::vector<TouchFrame> frames = feed_all(m, s.events());
  frames.push_back(m.lift_all(9000000));
  LiveConstraintTracker tracker;
  const std::vector<ConstraintEvent> expected = {
      ev(kAdd, 0, 1, 0.25, 0.25, t(0)), ev(kAdd, 1, 2, 0.75, 0.25, t(0)),
      ev(kPin, 0, 1, 0.25, 0.25, 9000000), ev(kPin, 1, 2, 0.75, 0.25, 9000000),
  };
  EXPECT_EQ(replay(tracker, frames), expected);
  EXPECT_EQ(tracker.live_count(), 0u);
}

}  // namespace
}  // namespace depict::touch
