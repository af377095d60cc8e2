// Touch scripts for the tests: fingers go down, move and lift in device
// units, and the script writes the protocol-B events a kernel driver would
// send, with the kernel's filtering (an unchanged value is not sent, a slot
// is selected only when one of its values is sent). frame() closes a frame
// with SYN_REPORT and advances time by one device period.
//
//   TouchScript s(device);
//   s.down(0, 1000, 500).frame()       // one finger
//    .down(1, 3000, 1500).frame()      // a second finger
//    .move(0, 1200, 500).frame()
//    .up(0).up(1).frame();
//   for (const InputEvent& e : s.events()) machine.feed(e);
//
// Plus exact comparison of frames for gtest.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <map>
#include <optional>
#include <ostream>
#include <vector>

#include "depict/touch/input_event.h"
#include "depict/touch/slot_state_machine.h"

namespace depict::touch {

// Exact equality: the frames are deterministic functions of the events.
inline bool operator==(const TouchContact& a, const TouchContact& b) {
  return a.id == b.id && a.slot == b.slot && a.tracking_id == b.tracking_id &&
         a.phase == b.phase && a.x == b.x && a.y == b.y && a.pressure == b.pressure &&
         a.touch_major == b.touch_major && a.raw_x == b.raw_x && a.raw_y == b.raw_y;
}

inline bool operator==(const TouchFrame& a, const TouchFrame& b) {
  return a.time_us == b.time_us && a.sequence == b.sequence && a.resynced == b.resynced &&
         a.final == b.final && a.contacts == b.contacts;
}

inline void PrintTo(const TouchContact& c, std::ostream* os) {
  *os << "{id " << c.id << ", slot " << c.slot << ", tid " << c.tracking_id << ", "
      << to_string(c.phase) << ", x " << c.x << ", y " << c.y << ", pressure ";
  if (c.pressure) *os << *c.pressure; else *os << "none";
  *os << ", major ";
  if (c.touch_major) *os << *c.touch_major; else *os << "none";
  *os << ", raw " << c.raw_x << "," << c.raw_y << "}";
}

inline void PrintTo(const TouchFrame& f, std::ostream* os) {
  *os << "frame{t " << f.time_us << ", seq " << f.sequence << (f.resynced ? ", resynced" : "")
      << (f.final ? ", final" : "") << ", [";
  for (const TouchContact& c : f.contacts) {
    PrintTo(c, os);
    *os << " ";
  }
  *os << "]}";
}

namespace testing {

class TouchScript {
 public:
  static constexpr std::int64_t kStartUs = 1000000;
  static constexpr std::int64_t kPeriodUs = 8000;  // a 125 Hz device

  explicit TouchScript(int first_tracking_id = 100) : next_tracking_id_(first_tracking_id) {}

  TouchScript& down(int slot, int x, int y, std::optional<int> pressure = std::nullopt,
                    std::optional<int> touch_major = std::nullopt) {
    mt(slot, ABS_MT_TRACKING_ID, next_tracking_id_++);
    return move(slot, x, y, pressure, touch_major);
  }

  TouchScript& move(int slot, int x, int y, std::optional<int> pressure = std::nullopt,
                    std::optional<int> touch_major = std::nullopt) {
    mt(slot, ABS_MT_POSITION_X, x);
    mt(slot, ABS_MT_POSITION_Y, y);
    if (pressure) mt(slot, ABS_MT_PRESSURE, *pressure);
    if (touch_major) mt(slot, ABS_MT_TOUCH_MAJOR, *touch_major);
    return *this;
  }

  TouchScript& up(int slot) {
    mt(slot, ABS_MT_TRACKING_ID, -1);
    return *this;
  }

  // Any event as is (SYN_DROPPED, noise), at the current time.
  TouchScript& raw(std::uint16_t type, std::uint16_t code, std::int32_t value) {
    events_.push_back({now_, type, code, value});
    return *this;
  }

  // BTN_TOUCH when the first finger lands or the last lifts (ignored by the
  // state machine, as real devices send it), then SYN_REPORT.
  TouchScript& frame() {
    int down_now = 0;
    for (const auto& [slot, values] : slots_) {
      const auto it = values.find(ABS_MT_TRACKING_ID);
      down_now += (it != values.end() && it->second >= 0) ? 1 : 0;
    }
    if ((down_now > 0) != touching_) {
      touching_ = down_now > 0;
      raw(EV_KEY, BTN_TOUCH, touching_ ? 1 : 0);
    }
    raw(EV_SYN, SYN_REPORT, 0);
    last_frame_us_ = now_;
    now_ += kPeriodUs;
    return *this;
  }

  const std::vector<InputEvent>& events() const { return events_; }
  // Events since the last take().
  std::vector<InputEvent> take() {
    std::vector<InputEvent> out(events_.begin() + static_cast<std::ptrdiff_t>(taken_), events_.end());
    taken_ = events_.size();
    return out;
  }
  // Time of the SYN_REPORT of the last frame().
  std::int64_t last_frame_us() const { return last_frame_us_; }
  int tracking_id(int slot) const {
    const auto s = slots_.find(slot);
    if (s == slots_.end()) return -1;
    const auto it = s->second.find(ABS_MT_TRACKING_ID);
    return it == s->second.end() ? -1 : it->second;
  }

 private:
  void mt(int slot, unsigned code, int value) {
    auto& values = slots_[slot];
    const auto it = values.find(code);
    if (it != values.end() && it->second == value) return;  // the kernel drops repeats
    values[code] = value;
    if (slot != current_slot_) {
      raw(EV_ABS, ABS_MT_SLOT, slot);
      current_slot_ = slot;
    }
    raw(EV_ABS, static_cast<std::uint16_t>(code), value);
  }

  std::vector<InputEvent> events_;
  std::size_t taken_ = 0;
  std::map<int, std::map<unsigned, int>> slots_;
  int current_slot_ = 0;
  int next_tracking_id_;
  bool touching_ = false;
  std::int64_t now_ = kStartUs;
  std::int64_t last_frame_us_ = 0;
};

// Feeds events in normal mode and returns every frame they produce.
inline std::vector<TouchFrame> feed_all(SlotStateMachine& machine,
                                        const std::vector<InputEvent>& events) {
  std::vector<TouchFrame> frames;
  for (const InputEvent& e : events) {
    if (auto f = machine.feed(e)) frames.push_back(std::move(*f));
  }
  return frames;
}

// A contact as a test expects it.
inline TouchContact contact(std::uint64_t id, int slot, int tracking_id, TouchPhase phase, double x,
                            double y, int raw_x, int raw_y,
                            std::optional<double> pressure = std::nullopt,
                            std::optional<double> touch_major = std::nullopt) {
  TouchContact c;
  c.id = id;
  c.slot = slot;
  c.tracking_id = tracking_id;
  c.phase = phase;
  c.x = x;
  c.y = y;
  c.raw_x = raw_x;
  c.raw_y = raw_y;
  c.pressure = pressure;
  c.touch_major = touch_major;
  return c;
}

inline TouchFrame frame(std::int64_t time_us, std::uint64_t sequence,
                        std::vector<TouchContact> contacts, bool resynced = false,
                        bool final = false) {
  TouchFrame f;
  f.time_us = time_us;
  f.sequence = sequence;
  f.resynced = resynced;
  f.final = final;
  f.contacts = std::move(contacts);
  return f;
}

}  // namespace testing
}  // namespace depict::touch
