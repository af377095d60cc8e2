// One evdev event as the touch code sees it: the fields of the kernel's
// struct input_event, with the time folded into microseconds.
//
// Type and code constants (EV_ABS, ABS_MT_SLOT, SYN_REPORT, ...) are the
// kernel's, from <linux/input-event-codes.h>, re-exported here so that
// callers that only feed recorded streams need no other header.
#pragma once

#include <linux/input-event-codes.h>

#include <cstdint>

namespace depict::touch {

struct InputEvent {
  // Event time in microseconds. TouchReader asks libevdev for
  // CLOCK_MONOTONIC, so reader times compare with std::chrono::steady_clock
  // and Python's time.monotonic(); recorded streams may use any origin.
  std::int64_t time_us = 0;
  std::uint16_t type = 0;   // EV_SYN, EV_KEY, EV_ABS, ...
  std::uint16_t code = 0;   // SYN_REPORT, ABS_MT_POSITION_X, ...
  std::int32_t value = 0;
};

}  // namespace depict::touch
