// TouchReader: one thread reads one touch device and publishes touch frames
// into a queue that the consumer (the add-on, through Python) drains
// without blocking.
//
//   reader thread: poll(device fd, wake-up eventfd)
//                  -> EventSource::read_available -> SlotStateMachine
//                  -> frame queue (mutex-guarded)
//   consumer:      poll_frames() takes every pending frame, never blocks
//
// Lifecycle: construct, start(), poll_frames() as often as wanted, stop()
// (or destroy). start() runs once per reader; to reconnect after an unplug,
// make a new reader. The last frame of every run has final = true and
// lists every contact still down as up, so a gesture in progress ends as if
// every finger had lifted: after an unplug (status disconnected), a read
// error (status error) or stop() (status stopped).
//
// Thread safety: poll_frames(), wait_for_frames() and status() may be
// called from any thread, concurrently with the reader thread. start() and
// stop() are for one controlling thread.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "depict/touch/event_source.h"
#include "depict/touch/slot_state_machine.h"
#include "depict/touch/touch_device.h"

namespace depict::touch {

enum class ReaderState {
  idle,               // constructed, start() not called yet
  running,
  stopped,            // stop() was called
  disconnected,       // the device went away (unplugged) or the stream ended
  permission_denied,  // start() could not open the node: EACCES/EPERM
  not_found,          // start() found no such node: ENOENT
  error,              // anything else: not multi-touch, read error, ...
};

const char* to_string(ReaderState state);

struct ReaderStatus {
  ReaderState state = ReaderState::idle;
  int error_code = 0;   // errno when a system call failed
  std::string message;  // empty while idle or running
  std::uint64_t events_read = 0;
  std::uint64_t frames_published = 0;
  std::uint64_t frames_dropped = 0;  // oldest frames dropped because the queue was full
  std::uint64_t syn_dropped = 0;     // SYN_DROPPED events (kernel buffer overruns)
};

class TouchReader {
 public:
  // Frames kept when nobody polls: 1024 frames is about 8 s of a 120 Hz
  // device. When full, the oldest frame is dropped (see frames_dropped);
  // LiveConstraintTracker tolerates the lost downs.
  static constexpr std::size_t kDefaultQueueCapacity = 1024;

  // Reads the evdev node at path through libevdev (opened by start()).
  explicit TouchReader(std::string path, std::size_t queue_capacity = kDefaultQueueCapacity);
  // Reads from a given source, e.g. a RawEventSource on a pipe; device
  // gives the axis ranges for normalisation.
  TouchReader(std::unique_ptr<EventSource> source, TouchDeviceInfo device,
              std::size_t queue_capacity = kDefaultQueueCapacity);
  ~TouchReader();  // stop()
  TouchReader(const TouchReader&) = delete;
  TouchReader& operator=(const TouchReader&) = delete;

  // Opens the device if needed and starts the reader thread. Returns the
  // status: running, or why not (permission_denied with the fix in the
  // message, not_found, error). Later calls return status() and do nothing.
  ReaderStatus start();
  // Wakes the thread through its eventfd and joins it; returns promptly
  // (no polling timeout is involved). Idempotent.
  void stop();

  // Every frame published since the last call, oldest first. Never blocks
  // on the reader beyond a short critical section.
  std::vector<TouchFrame> poll_frames();
  // Blocks until at least one frame is pending, the reader ends, or timeout
  // passes; returns whether frames are pending. For tests and benchmarks.
  bool wait_for_frames(std::chrono::nanoseconds timeout);

  ReaderStatus status() const;
  // The device being read; meaningful once start() returned running.
  const TouchDeviceInfo& device() const { return device_; }

 private:
  void run();
  void publish(TouchFrame frame);
  void push_locked(TouchFrame frame);  // requires mutex_
  void finish(ReaderState state, int error_code, std::string message);
  void set_status(ReaderState state, int error_code, std::string message);

  std::string path_;
  std::unique_ptr<EventSource> source_;
  TouchDeviceInfo device_;
  std::unique_ptr<SlotStateMachine> machine_;
  std::size_t capacity_;
  int wake_fd_ = -1;
  std::thread thread_;
  bool started_ = false;

  mutable std::mutex mutex_;  // guards queue_, status_
  std::condition_variable frames_ready_;
  std::vector<TouchFrame> queue_;
  ReaderStatus status_;
};

}  // namespace depict::touch
