// The multi-touch protocol-B slot state machine: evdev events in, touch
// frames out. It never touches a file descriptor (TouchReader does), so
// tests and Python can feed it recorded event streams.
//
// Protocol B in one paragraph (kernel Documentation/input/multi-touch-
// protocol.rst): the device has N slots. ABS_MT_SLOT selects the slot the
// following ABS_MT_* events apply to. ABS_MT_TRACKING_ID >= 0 starts a
// contact in the current slot, -1 ends it. Only changed values are sent,
// so every slot keeps its last position and pressure, even across contacts:
// a new contact that lands on the old one's x sends no ABS_MT_POSITION_X.
// SYN_REPORT closes a frame.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "depict/touch/input_event.h"
#include "depict/touch/touch_device.h"

namespace depict::touch {

// What happened to a contact in the frame (the states Qt calls pressed,
// moved, stationary and released).
enum class TouchPhase {
  down,        // the contact began in this frame
  move,        // it existed before and its position, pressure or size changed
  stationary,  // it existed before and nothing changed
  up,          // it ended in this frame; x, y, pressure are its last values
};

const char* to_string(TouchPhase phase);

struct TouchContact {
  // Unique for the life of the state machine (1, 2, 3, ...), assigned when
  // the contact begins. Kernel tracking IDs wrap and may be reused by
  // replayed streams, so they are reported but not used as the identity.
  std::uint64_t id = 0;
  int slot = 0;
  int tracking_id = -1;
  TouchPhase phase = TouchPhase::down;
  // Position normalized by the device's axis ranges, each in [0, 1],
  // (0, 0) at (x.minimum, y.minimum). Not an isotropic frame: scale by the
  // region's or the device's size before measuring angles or distances.
  double x = 0.0;
  double y = 0.0;
  // Pressure normalized by ABS_MT_PRESSURE's range, absent when the device
  // has no pressure axis. touch_major likewise for ABS_MT_TOUCH_MAJOR.
  std::optional<double> pressure;
  std::optional<double> touch_major;
  int raw_x = 0;
  int raw_y = 0;
};

struct TouchFrame {
  std::int64_t time_us = 0;   // time of the SYN_REPORT that closed the frame
  std::uint64_t sequence = 0; // 0, 1, 2, ... over the frames this machine emitted
  // The frame closed a resynchronisation after SYN_DROPPED (its SYN_REPORT
  // came through feed_sync()).
  bool resynced = false;
  // The frame came from lift_all(): the stream ended (device unplugged,
  // read error or reader stopped) and every contact is reported up.
  bool final = false;
  // Ordered by slot; within a slot a contact that ended comes before the
  // one that began after it.
  std::vector<TouchContact> contacts;
};

// Counters for diagnostics and tests.
struct SlotStateMachineStats {
  std::uint64_t events = 0;            // events passed to feed() or feed_sync()
  std::uint64_t frames = 0;            // frames emitted
  std::uint64_t drops = 0;             // SYN_DROPPED events seen
  std::uint64_t discarded_events = 0;  // events ignored while waiting for the resync
  std::uint64_t invalid_slot_events = 0;  // MT events for a slot outside [0, slots)
};

// Contract for SYN_DROPPED (the kernel dropped events because the reader
// fell behind):
//
//  1. feed(SYN_DROPPED) keeps the changes fed since the last SYN_REPORT.
//     libevdev updates its own state with every event it hands out, and the
//     sync events it generates afterwards are the difference between that
//     state and the device's, so the two together are the device's state.
//  2. From then on, feed() discards events up to and including the next
//     SYN_REPORT: the kernel's rule for the incomplete frame. libevdev
//     itself discards those events before syncing, so in the libevdev path
//     this only matters for raw recordings that carry a SYN_DROPPED.
//  3. The reader then calls libevdev_next_event(LIBEVDEV_READ_FLAG_SYNC)
//     until it returns -EAGAIN and passes every event it gets to
//     feed_sync(). feed_sync() applies the event like feed() and ends the
//     discarding of step 2; each SYN_REPORT it receives emits a frame with
//     resynced = true, even one in which nothing changed. libevdev
//     terminates changed contacts in one frame and starts the new ones in a
//     second, so a resync can produce two frames; a contact whose tracking
//     ID changed while events were lost appears as up, then down (new id).
//  4. Axis values synced for a slot without a contact update the slot but
//     create no contact (libevdev's documentation warns about exactly this).
//
// Frames: feed() and feed_sync() return a frame at SYN_REPORT when at least
// one contact is down, moved or up (a SYN_REPORT that only carries BTN_TOUCH
// or ABS_X emulation returns nothing), and feed_sync() always returns one.
// Every frame lists all current contacts, stationary ones included.
//
// Ignored: non-MT events (EV_KEY, ABS_X/Y emulation, EV_MSC), MT axes other
// than position, pressure and touch major, SYN_MT_REPORT (protocol A).
// A repeated ABS_MT_TRACKING_ID equal to the slot's current one is ignored;
// a different valid ID over a live one ends the old contact and begins a
// new one in the same frame (libevdev filters that case, raw streams may not).
class SlotStateMachine {
 public:
  // Uses device.slots, x, y, pressure and touch_major. slots must be >= 1
  // and x, y non-empty ranges: throws std::invalid_argument otherwise.
  explicit SlotStateMachine(const TouchDeviceInfo& device);

  // An event read in normal mode.
  std::optional<TouchFrame> feed(const InputEvent& event);
  // An event read with LIBEVDEV_READ_FLAG_SYNC after SYN_DROPPED (or the
  // synthetic initial state TouchReader builds from libevdev when it starts).
  std::optional<TouchFrame> feed_sync(const InputEvent& event);

  // Ends every contact: returns a frame with final = true listing every
  // live contact (and any that ended since the last SYN_REPORT) as up with
  // the latest values fed, possibly empty. Contacts the device still
  // reports afterwards are not revived: a slot starts a contact again only
  // at its next ABS_MT_TRACKING_ID >= 0.
  TouchFrame lift_all(std::int64_t time_us);

  // True between a SYN_DROPPED and the end of its incomplete frame (step 2).
  bool discarding() const { return discarding_; }
  std::size_t live_contacts() const;
  const SlotStateMachineStats& stats() const { return stats_; }
  int slots() const { return static_cast<int>(slots_.size()); }

 private:
  struct Slot {
    int tracking_id = -1;
    int x = 0;
    int y = 0;
    int pressure = 0;
    int touch_major = 0;
    std::uint64_t contact_id = 0;  // 0: no contact in this slot
    bool began = false;            // since the last SYN_REPORT
    bool changed = false;          // since the last SYN_REPORT
  };

  std::optional<TouchFrame> apply(const InputEvent& event, bool from_sync);
  void end_contact(int slot_index);
  TouchContact make_contact(const Slot& slot, int slot_index, TouchPhase phase) const;
  TouchFrame close_frame(std::int64_t time_us);

  AxisInfo x_axis_;
  AxisInfo y_axis_;
  std::optional<AxisInfo> pressure_axis_;
  std::optional<AxisInfo> touch_major_axis_;
  std::vector<Slot> slots_;
  std::vector<TouchContact> ended_;  // contacts that ended since the last SYN_REPORT
  int current_slot_ = 0;             // -1 after an out-of-range ABS_MT_SLOT
  bool discarding_ = false;
  std::uint64_t next_contact_id_ = 1;
  std::uint64_t next_sequence_ = 0;
  SlotStateMachineStats stats_;
};

}  // namespace depict::touch
