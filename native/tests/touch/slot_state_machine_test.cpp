// Tests for include/depict/touch/slot_state_machine.h: scripted and
// hand-written protocol-B event streams in, exact frames out.
#include "depict/touch/slot_state_machine.h"

#include <gtest/gtest.h>

#include <stdexcept>

#include "touch/fake_devices.h"
#include "touch/touch_script.h"

namespace depict::touch {
namespace {

using testing::contact;
using testing::feed_all;
using testing::frame;
using testing::info_of;
using testing::kPressurelessScreen;
using testing::kTouchpad;
using testing::kTouchscreen;
using testing::TouchScript;

constexpr TouchPhase kDown = TouchPhase::down;
constexpr TouchPhase kMove = TouchPhase::move;
constexpr TouchPhase kStill = TouchPhase::stationary;
constexpr TouchPhase kUp = TouchPhase::up;

constexpr std::int64_t t(int frame_index) {
  return TouchScript::kStartUs + frame_index * TouchScript::kPeriodUs;
}

InputEvent abs_event(std::int64_t time_us, std::uint16_t code, std::int32_t value) {
  return {time_us, EV_ABS, code, value};
}
InputEvent syn(std::int64_t time_us, std::uint16_t code = SYN_REPORT) {
  return {time_us, EV_SYN, code, 0};
}

TEST(SlotStateMachine, OneFingerDownMoveUp) {
  SlotStateMachine m(info_of(kTouchscreen));
  TouchScript s;
  s.down(0, 1000, 500, 51).frame()
   .move(0, 2000, 500, 102).frame()
   .frame()  // nothing changed: no frame
   .up(0).frame();
  const std::vector<TouchFrame> expected = {
      frame(t(0), 0, {contact(1, 0, 100, kDown, 0.25, 0.25, 1000, 500, 0.2)}),
      frame(t(1), 1, {contact(1, 0, 100, kMove, 0.5, 0.25, 2000, 500, 0.4)}),
      frame(t(3), 2, {contact(1, 0, 100, kUp, 0.5, 0.25, 2000, 500, 0.4)}),
  };
  EXPECT_EQ(feed_all(m, s.events()), expected);
  EXPECT_EQ(m.live_contacts(), 0u);
  EXPECT_EQ(m.stats().frames, 3u);
}

TEST(SlotStateMachine, TwoSimultaneousFingers) {
  SlotStateMachine m(info_of(kTouchscreen));
  TouchScript s;
  s.down(0, 1000, 500).down(1, 3000, 1500).frame()
   .move(1, 3000, 1000).frame()
   .up(0).frame()
   .up(1).frame();
  const std::vector<TouchFrame> expected = {
      frame(t(0), 0, {contact(1, 0, 100, kDown, 0.25, 0.25, 1000, 500, 0.0),
                      contact(2, 1, 101, kDown, 0.75, 0.75, 3000, 1500, 0.0)}),
      frame(t(1), 1, {contact(1, 0, 100, kStill, 0.25, 0.25, 1000, 500, 0.0),
                      contact(2, 1, 101, kMove, 0.75, 0.5, 3000, 1000, 0.0)}),
      frame(t(2), 2, {contact(1, 0, 100, kUp, 0.25, 0.25, 1000, 500, 0.0),
                      contact(2, 1, 101, kStill, 0.75, 0.5, 3000, 1000, 0.0)}),
      frame(t(3), 3, {contact(2, 1, 101, kUp, 0.75, 0.5, 3000, 1000, 0.0)}),
  };
  EXPECT_EQ(feed_all(m, s.events()), expected);
}

TEST(SlotStateMachine, TenFingersAllSlots) {
  SlotStateMachine m(info_of(kTouchscreen));
  TouchScript s;
  for (int i = 0; i < 10; ++i) s.down(i, 400 * i, 200 * i, 255);
  s.frame();
  const auto frames = feed_all(m, s.events());
  ASSERT_EQ(frames.size(), 1u);
  ASSERT_EQ(frames[0].contacts.size(), 10u);
  for (int i = 0; i < 10; ++i) {
    EXPECT_EQ(frames[0].contacts[static_cast<std::size_t>(i)],
              contact(static_cast<std::uint64_t>(i + 1), i, 100 + i, kDown, i / 10.0, i / 10.0,
                      400 * i, 200 * i, 1.0));
  }
  EXPECT_EQ(m.live_contacts(), 10u);
}

TEST(SlotStateMachine, SlotReuseKeepsSlotValuesAndGivesANewId) {
  SlotStateMachine m(info_of(kTouchscreen));
  TouchScript s;
  s.down(0, 1000, 500, 51).frame().up(0).frame();
  feed_all(m, s.take());
  // The second finger lands on the first one's x with the same pressure:
  // the kernel sends neither, the slot keeps them.
  s.down(0, 1000, 1500, 51).frame();
  const std::vector<InputEvent> second = s.take();
  for (const InputEvent& e : second) {
    EXPECT_FALSE(e.type == EV_ABS && (e.code == ABS_MT_POSITION_X || e.code == ABS_MT_PRESSURE));
  }
  const std::vector<TouchFrame> expected = {
      frame(t(2), 2, {contact(2, 0, 101, kDown, 0.25, 0.75, 1000, 1500, 0.2)}),
  };
  EXPECT_EQ(feed_all(m, second), expected);
}

TEST(SlotStateMachine, NewTrackingIdOverALiveOneEndsItAndStartsAnother) {
  SlotStateMachine m(info_of(kTouchscreen));
  TouchScript s;
  s.down(0, 1000, 500).frame();
  feed_all(m, s.take());
  const std::vector<InputEvent> events = {abs_event(t(1), ABS_MT_TRACKING_ID, 555), syn(t(1))};
  const std::vector<TouchFrame> expected = {
      frame(t(1), 1, {contact(1, 0, 100, kUp, 0.25, 0.25, 1000, 500, 0.0),
                      contact(2, 0, 555, kDown, 0.25, 0.25, 1000, 500, 0.0)}),
  };
  EXPECT_EQ(feed_all(m, events), expected);
  // The same ID again is a repeat, not a new contact.
  EXPECT_TRUE(feed_all(m, {abs_event(t(2), ABS_MT_TRACKING_ID, 555), syn(t(2))}).empty());
}

TEST(SlotStateMachine, TapWithinOneFrameIsReportedUp) {
  SlotStateMachine m(info_of(kTouchscreen));
  const std::vector<InputEvent> events = {
      abs_event(t(0), ABS_MT_TRACKING_ID, 7), abs_event(t(0), ABS_MT_POSITION_X, 2000),
      abs_event(t(0), ABS_MT_POSITION_Y, 1000), abs_event(t(0), ABS_MT_TRACKING_ID, -1),
      syn(t(0))};
  const std::vector<TouchFrame> expected = {
      frame(t(0), 0, {contact(1, 0, 7, kUp, 0.5, 0.5, 2000, 1000, 0.0)}),
  };
  EXPECT_EQ(feed_all(m, events), expected);
}

TEST(SlotStateMachine, MissingPressureAxisGivesNoPressure) {
  const TouchDeviceInfo info = info_of(kPressurelessScreen);
  ASSERT_FALSE(info.pressure.has_value());
  SlotStateMachine m(info);
  TouchScript s;
  s.down(0, 250, 750).frame();
  // A stray pressure value (the device announced no such axis) changes nothing.
  s.raw(EV_ABS, ABS_MT_PRESSURE, 50).move(0, 500, 750).frame();
  s.down(1, 1000, 0).frame();
  const std::vector<TouchFrame> expected = {
      frame(t(0), 0, {contact(1, 0, 100, kDown, 0.25, 0.75, 250, 750)}),
      frame(t(1), 1, {contact(1, 0, 100, kMove, 0.5, 0.75, 500, 750)}),
      frame(t(2), 2, {contact(1, 0, 100, kStill, 0.5, 0.75, 500, 750),
                      contact(2, 1, 101, kDown, 1.0, 0.0, 1000, 0)}),
  };
  EXPECT_EQ(feed_all(m, s.events()), expected);
}

TEST(SlotStateMachine, TouchpadCentredRangesTouchSizeAndClamping) {
  SlotStateMachine m(info_of(kTouchpad));
  TouchScript s;
  s.down(0, 0, 500, std::nullopt, 51).frame()
   .move(0, -1000, 500, std::nullopt, 102).frame()
   .move(0, 2500, -1500).frame();  // outside the announced range: clamped
  const std::vector<TouchFrame> expected = {
      frame(t(0), 0, {contact(1, 0, 100, kDown, 0.5, 0.75, 0, 500, std::nullopt, 0.2)}),
      frame(t(1), 1, {contact(1, 0, 100, kMove, 0.25, 0.75, -1000, 500, std::nullopt, 0.4)}),
      frame(t(2), 2, {contact(1, 0, 100, kMove, 1.0, 0.0, 2500, -1500, std::nullopt, 0.4)}),
  };
  EXPECT_EQ(feed_all(m, s.events()), expected);
}

TEST(SlotStateMachine, NonMultitouchEventsMakeNoFrame) {
  SlotStateMachine m(info_of(kTouchscreen));
  const std::vector<InputEvent> events = {
      {t(0), EV_KEY, BTN_TOUCH, 1}, abs_event(t(0), ABS_X, 100), {t(0), EV_MSC, MSC_TIMESTAMP, 9},
      syn(t(0), SYN_MT_REPORT), syn(t(0))};
  EXPECT_TRUE(feed_all(m, events).empty());
  EXPECT_EQ(m.stats().frames, 0u);
}

TEST(SlotStateMachine, OutOfRangeSlotIsIgnoredUntilAValidOne) {
  SlotStateMachine m(info_of(kTouchscreen));
  const std::vector<InputEvent> events = {
      abs_event(t(0), ABS_MT_SLOT, 12), abs_event(t(0), ABS_MT_TRACKING_ID, 1),
      abs_event(t(0), ABS_MT_POSITION_X, 5), abs_event(t(0), ABS_MT_SLOT, 3),
      abs_event(t(0), ABS_MT_TRACKING_ID, 2), abs_event(t(0), ABS_MT_POSITION_X, 4000), syn(t(0))};
  const std::vector<TouchFrame> expected = {
      frame(t(0), 0, {contact(1, 3, 2, kDown, 1.0, 0.0, 4000, 0, 0.0)}),
  };
  EXPECT_EQ(feed_all(m, events), expected);
  EXPECT_EQ(m.stats().invalid_slot_events, 3u);  // the bad slot and its two events
}

// SYN_DROPPED through libevdev (contract steps 1, 3): slot 0's finger
// lifted and a new one landed while events were lost, slot 1's finger
// moved. libevdev ends changed contacts in a first sync frame and starts
// the new ones in a second.
TEST(SlotStateMachine, SynDroppedThenLibevdevResync) {
  SlotStateMachine m(info_of(kTouchscreen));
  TouchScript s;
  s.down(0, 1000, 500).down(1, 3000, 1500).frame();
  ASSERT_EQ(feed_all(m, s.take()).size(), 1u);

  // Part of a frame arrives (slot 1's x), then the kernel drops the rest.
  EXPECT_FALSE(m.feed(abs_event(t(1), ABS_MT_POSITION_X, 2000)));
  EXPECT_FALSE(m.feed(syn(t(1), SYN_DROPPED)));
  EXPECT_TRUE(m.discarding());

  // libevdev's first sync frame: slot 0 terminated.
  const std::int64_t ts = t(5);
  EXPECT_FALSE(m.feed_sync(abs_event(ts, ABS_MT_SLOT, 0)));
  EXPECT_FALSE(m.discarding());
  EXPECT_FALSE(m.feed_sync(abs_event(ts, ABS_MT_TRACKING_ID, -1)));
  const auto first = m.feed_sync(syn(ts));
  ASSERT_TRUE(first);
  // Slot 1 shows the x it got before the drop: libevdev's deltas are
  // relative to a state that includes it.
  EXPECT_EQ(*first, frame(ts, 1, {contact(1, 0, 100, kUp, 0.25, 0.25, 1000, 500, 0.0),
                                  contact(2, 1, 101, kMove, 0.5, 0.75, 2000, 1500, 0.0)},
                          true));

  // Second sync frame: the new finger in slot 0, slot 1's new y, the
  // kernel's current slot.
  for (const InputEvent& e : {abs_event(ts, ABS_MT_SLOT, 0), abs_event(ts, ABS_MT_TRACKING_ID, 105),
                              abs_event(ts, ABS_MT_POSITION_X, 400),
                              abs_event(ts, ABS_MT_POSITION_Y, 200), abs_event(ts, ABS_MT_SLOT, 1),
                              abs_event(ts, ABS_MT_POSITION_Y, 1000),
                              abs_event(ts, ABS_MT_SLOT, 1)}) {
    EXPECT_FALSE(m.feed_sync(e));
  }
  const auto second = m.feed_sync(syn(ts));
  ASSERT_TRUE(second);
  EXPECT_EQ(*second, frame(ts, 2, {contact(3, 0, 105, kDown, 0.1, 0.1, 400, 200, 0.0),
                                   contact(2, 1, 101, kMove, 0.5, 0.5, 2000, 1000, 0.0)},
                           true));

  // Normal reading resumes; the current slot is 1 as synced.
  const std::vector<TouchFrame> after = feed_all(
      m, {abs_event(t(6), ABS_MT_POSITION_X, 2400), abs_event(t(6), ABS_MT_SLOT, 0),
          abs_event(t(6), ABS_MT_POSITION_X, 800), syn(t(6))});
  const std::vector<TouchFrame> expected_after = {
      frame(t(6), 3, {contact(3, 0, 105, kMove, 0.2, 0.1, 800, 200, 0.0),
                      contact(2, 1, 101, kMove, 0.6, 0.5, 2400, 1000, 0.0)}),
  };
  EXPECT_EQ(after, expected_after);
  EXPECT_EQ(m.stats().drops, 1u);
  EXPECT_EQ(m.stats().discarded_events, 0u);
}

// A raw recording with SYN_DROPPED and no sync (contract step 2): the rest
// of the cut frame is discarded, reading resumes after its SYN_REPORT.
TEST(SlotStateMachine, SynDroppedWithoutSyncDiscardsTheIncompleteFrame) {
  SlotStateMachine m(info_of(kTouchscreen));
  TouchScript s;
  s.down(0, 1000, 500).down(1, 3000, 1500).frame();
  feed_all(m, s.take());
  const std::vector<InputEvent> events = {
      syn(t(1), SYN_DROPPED), abs_event(t(1), ABS_MT_POSITION_X, 3333), syn(t(1)),
      abs_event(t(2), ABS_MT_SLOT, 0), abs_event(t(2), ABS_MT_POSITION_X, 2000), syn(t(2))};
  const std::vector<TouchFrame> expected = {
      frame(t(2), 1, {contact(1, 0, 100, kMove, 0.5, 0.25, 2000, 500, 0.0),
                      contact(2, 1, 101, kStill, 0.75, 0.75, 3000, 1500, 0.0)}),
  };
  EXPECT_EQ(feed_all(m, events), expected);
  EXPECT_FALSE(m.discarding());
  EXPECT_EQ(m.stats().discarded_events, 2u);
}

TEST(SlotStateMachine, ResyncWithoutChangesStillReportsAFrame) {
  SlotStateMachine m(info_of(kTouchscreen));
  TouchScript s;
  s.down(0, 1000, 500).frame();
  feed_all(m, s.take());
  EXPECT_FALSE(m.feed(syn(t(1), SYN_DROPPED)));
  const auto f = m.feed_sync(syn(t(2)));
  ASSERT_TRUE(f);
  EXPECT_EQ(*f, frame(t(2), 1, {contact(1, 0, 100, kStill, 0.25, 0.25, 1000, 500, 0.0)}, true));
}

// Contract step 4: synced axes of an empty slot create no contact, and the
// next contact in that slot starts from them.
TEST(SlotStateMachine, SyncedAxesOfAnEmptySlotCreateNoContact) {
  SlotStateMachine m(info_of(kTouchscreen));
  EXPECT_FALSE(m.feed(syn(t(0), SYN_DROPPED)));
  EXPECT_FALSE(m.feed_sync(abs_event(t(0), ABS_MT_SLOT, 2)));
  EXPECT_FALSE(m.feed_sync(abs_event(t(0), ABS_MT_POSITION_X, 1000)));
  EXPECT_FALSE(m.feed_sync(abs_event(t(0), ABS_MT_POSITION_Y, 1000)));
  const auto synced = m.feed_sync(syn(t(0)));
  ASSERT_TRUE(synced);
  EXPECT_EQ(*synced, frame(t(0), 0, {}, true));
  const std::vector<TouchFrame> expected = {
      frame(t(1), 1, {contact(1, 2, 200, kDown, 0.25, 0.5, 1000, 1000, 0.0)}),
  };
  EXPECT_EQ(feed_all(m, {abs_event(t(1), ABS_MT_TRACKING_ID, 200), syn(t(1))}), expected);
}

TEST(SlotStateMachine, LiftAllEndsEveryContactForGood) {
  SlotStateMachine m(info_of(kTouchscreen));
  TouchScript s;
  s.down(0, 1000, 500).down(1, 3000, 1500).frame();
  feed_all(m, s.take());
  // A change not closed by SYN_REPORT when the device vanishes.
  EXPECT_FALSE(m.feed(abs_event(t(1), ABS_MT_POSITION_X, 3200)));
  const TouchFrame last = m.lift_all(5000000);
  EXPECT_EQ(last, frame(5000000, 1,
                        {contact(1, 0, 100, kUp, 0.25, 0.25, 1000, 500, 0.0),
                         contact(2, 1, 101, kUp, 0.8, 0.75, 3200, 1500, 0.0)},
                        false, true));
  EXPECT_EQ(m.live_contacts(), 0u);
  // The device's lingering reports revive nothing ...
  EXPECT_TRUE(feed_all(m, {abs_event(t(2), ABS_MT_POSITION_X, 100), syn(t(2))}).empty());
  // ... a new tracking ID starts a new contact.
  const auto again = feed_all(m, {abs_event(t(3), ABS_MT_TRACKING_ID, 300), syn(t(3))});
  ASSERT_EQ(again.size(), 1u);
  EXPECT_EQ(again[0].contacts, std::vector<TouchContact>(
                                   {contact(3, 1, 300, kDown, 0.025, 0.75, 100, 1500, 0.0)}));
}

TEST(SlotStateMachine, LiftAllWithoutContactsIsAnEmptyFinalFrame) {
  SlotStateMachine m(info_of(kTouchscreen));
  EXPECT_EQ(m.lift_all(42), frame(42, 0, {}, false, true));
}

TEST(SlotStateMachine, RejectsDevicesWithoutSlotsOrRanges) {
  TouchDeviceInfo info = info_of(kTouchscreen);
  info.slots = 0;
  EXPECT_THROW(SlotStateMachine{info}, std::invalid_argument);
  info = info_of(kTouchscreen);
  info.y.maximum = info.y.minimum;
  EXPECT_THROW(SlotStateMachine{info}, std::invalid_argument);
}

}  // namespace
}  // namespace depict::touch
