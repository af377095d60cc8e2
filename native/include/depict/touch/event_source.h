// Where TouchReader's events come from: a pollable file descriptor and a
// non-blocking read of everything available on it. Two sources:
//
//   LibevdevSource   a /dev/input/event* node through libevdev, with the
//                    SYN_DROPPED resync (LIBEVDEV_READ_FLAG_SYNC)
//   RawEventSource   raw struct input_event records on any fd (a pipe, a
//                    socket, a file): replayed recordings, tests, benchmarks
//
// A source is used by one thread at a time (the reader thread).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "depict/touch/input_event.h"
#include "depict/touch/touch_device.h"

struct libevdev;

namespace depict::touch {

struct SourceEvent {
  InputEvent event;
  // Read with LIBEVDEV_READ_FLAG_SYNC: pass to SlotStateMachine::feed_sync().
  bool sync = false;
};

enum class ReadOutcome {
  ok,            // everything available was read (the next read would block)
  disconnected,  // the device is gone (ENODEV) or the writer closed the stream
  error,         // another read error; errno in ReadResult::error_code
};

struct ReadResult {
  ReadOutcome outcome = ReadOutcome::ok;
  int error_code = 0;
};

class EventSource {
 public:
  virtual ~EventSource() = default;
  // The descriptor to poll for POLLIN; owned by the source.
  virtual int fd() const = 0;
  // Appends every event available now to out, without blocking. Events
  // appended before a disconnection or error are valid.
  virtual ReadResult read_available(std::vector<SourceEvent>& out) = 0;
  // Events that describe the state the device is already in when reading
  // starts (fingers already down), all with sync = true and ending with
  // SYN_REPORT; empty when the source cannot know. time_us stamps them.
  virtual std::vector<SourceEvent> initial_state(std::int64_t time_us) const;
};

// A libevdev device on an open evdev node.
class LibevdevSource final : public EventSource {
 public:
  // The outcome of open(): a source, or why there is none.
  struct Opened {
    std::unique_ptr<LibevdevSource> source;  // null on failure
    ProbeStatus status = ProbeStatus::ok;
    int error_code = 0;
    std::string message;
  };

  // Opens path read-only and non-blocking, initialises libevdev and sets
  // its clock to CLOCK_MONOTONIC. Fails (status error, error_code 0) for a
  // node that is not multi-touch.
  static Opened open(const std::string& path);

  ~LibevdevSource() override;
  LibevdevSource(const LibevdevSource&) = delete;
  LibevdevSource& operator=(const LibevdevSource&) = delete;

  int fd() const override { return fd_; }
  // Reads in normal mode; on SYN_DROPPED (returned as an event, sync =
  // false) reads the whole resync in sync mode before going on.
  ReadResult read_available(std::vector<SourceEvent>& out) override;
  // Every slot's values from libevdev's state, then its current slot.
  std::vector<SourceEvent> initial_state(std::int64_t time_us) const override;

  const TouchDeviceInfo& info() const { return info_; }

 private:
  LibevdevSource(int fd, libevdev* dev, TouchDeviceInfo info);
  int fd_;
  libevdev* dev_;
  TouchDeviceInfo info_;
};

// The bytes of struct input_event records (the kernel's layout on this
// machine) for events, as a device node or RawEventSource delivers them:
// what recorded streams, tests and benchmarks write into a pipe. Times
// before the origin are split with the seconds rounded down, as the kernel
// does (usec stays in [0, 1e6)).
std::vector<unsigned char> encode_kernel_events(const std::vector<InputEvent>& events);

// Raw struct input_event records (the kernel's layout on this machine) from
// any descriptor. A record split across reads is reassembled. End of stream
// (read returns 0) counts as a disconnection.
class RawEventSource final : public EventSource {
 public:
  // Duplicates fd (the caller keeps and closes its own) and makes the
  // duplicate non-blocking. Throws std::system_error if dup() fails.
  explicit RawEventSource(int fd);
  ~RawEventSource() override;
  RawEventSource(const RawEventSource&) = delete;
  RawEventSource& operator=(const RawEventSource&) = delete;

  int fd() const override { return fd_; }
  ReadResult read_available(std::vector<SourceEvent>& out) override;

 private:
  int fd_;
  std::vector<unsigned char> partial_;  // bytes of an incomplete record
};

}  // namespace depict::touch
