#include "depict/touch/touch_reader.h"

#include <poll.h>
#include <sys/eventfd.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <utility>

namespace depict::touch {

namespace {

std::int64_t monotonic_now_us() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
}

}  // namespace

const char* to_string(ReaderState state) {
  switch (state) {
    case ReaderState::idle: return "idle";
    case ReaderState::running: return "running";
    case ReaderState::stopped: return "stopped";
    case ReaderState::disconnected: return "disconnected";
    case ReaderState::permission_denied: return "permission_denied";
    case ReaderState::not_found: return "not_found";
    case ReaderState::error: return "error";
  }
  return "unknown";
}

TouchReader::TouchReader(std::string path, std::size_t queue_capacity)
    : path_(std::move(path)), capacity_(queue_capacity == 0 ? 1 : queue_capacity) {}

TouchReader::TouchReader(std::unique_ptr<EventSource> source, TouchDeviceInfo device,
                         std::size_t queue_capacity)
    : path_(device.path),
      source_(std::move(source)),
      device_(std::move(device)),
      capacity_(queue_capacity == 0 ? 1 : queue_capacity) {}

TouchReader::~TouchReader() {
  stop();
  if (wake_fd_ >= 0) ::close(wake_fd_);
}

ReaderStatus TouchReader::start() {
  if (started_) return status();
  started_ = true;

  if (!source_) {
    LibevdevSource::Opened opened = LibevdevSource::open(path_);
    if (!opened.source) {
      ReaderState state = ReaderState::error;
      if (opened.status == ProbeStatus::permission_denied) state = ReaderState::permission_denied;
      else if (opened.error_code == ENOENT) state = ReaderState::not_found;
      else if (opened.error_code == ENODEV) state = ReaderState::disconnected;
      set_status(state, opened.error_code, opened.message);
      return status();
    }
    device_ = opened.source->info();
    source_ = std::move(opened.source);
  }
  try {
    machine_ = std::make_unique<SlotStateMachine>(device_);
  } catch (const std::invalid_argument& e) {
    set_status(ReaderState::error, 0, e.what());
    return status();
  }
  wake_fd_ = ::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
  if (wake_fd_ < 0) {
    const int err = errno;
    set_status(ReaderState::error, err, std::string("eventfd: ") + std::strerror(err));
    return status();
  }

  // Fingers already down when reading starts become a first frame.
  std::optional<TouchFrame> initial;
  for (const SourceEvent& e : source_->initial_state(monotonic_now_us())) {
    if (auto frame = machine_->feed_sync(e.event)) initial = std::move(frame);
  }
  set_status(ReaderState::running, 0, {});
  if (initial && !initial->contacts.empty()) publish(std::move(*initial));

  thread_ = std::thread([this] { run(); });
  return status();
}

void TouchReader::stop() {
  if (!thread_.joinable()) return;
  const std::uint64_t one = 1;
  // A full eventfd counter (impossible here) would still leave it readable.
  [[maybe_unused]] const ssize_t n = ::write(wake_fd_, &one, sizeof one);
  thread_.join();
}

void TouchReader::run() {
  std::vector<SourceEvent> events;
  events.reserve(256);
  std::vector<TouchFrame> frames;
  pollfd fds[2] = {{source_->fd(), POLLIN, 0}, {wake_fd_, POLLIN, 0}};
  for (;;) {
    const int ready = ::poll(fds, 2, -1);
    if (ready < 0) {
      const int err = errno;
      if (err == EINTR) continue;
      finish(ReaderState::error, err, std::string("poll: ") + std::strerror(err));
      return;
    }
    if (fds[1].revents != 0) {
      finish(ReaderState::stopped, 0, "Stopped.");
      return;
    }
    if (fds[0].revents == 0) continue;

    // POLLHUP/POLLERR (unplugged) are handled by the read, which reports
    // ENODEV or end of stream.
    events.clear();
    const ReadResult result = source_->read_available(events);
    frames.clear();
    for (const SourceEvent& e : events) {
      std::optional<TouchFrame> frame =
          e.sync ? machine_->feed_sync(e.event) : machine_->feed(e.event);
      if (frame) frames.push_back(std::move(*frame));
    }
    {
      // Frames and counters in one critical section: a consumer that sees
      // the frames sees the counters that go with them.
      std::lock_guard<std::mutex> lock(mutex_);
      for (TouchFrame& f : frames) push_locked(std::move(f));
      status_.events_read += events.size();
      status_.syn_dropped = machine_->stats().drops;
    }
    if (!frames.empty()) frames_ready_.notify_all();
    if (result.outcome == ReadOutcome::disconnected) {
      finish(ReaderState::disconnected, result.error_code,
             "The touch device " + (path_.empty() ? std::string("stream") : path_) +
                 " was disconnected; every finger was lifted.");
      return;
    }
    if (result.outcome == ReadOutcome::error) {
      finish(ReaderState::error, result.error_code,
             "Reading " + path_ + " failed: " + std::strerror(result.error_code) +
                 "; every finger was lifted.");
      return;
    }
    if ((fds[0].revents & (POLLHUP | POLLERR | POLLNVAL)) != 0 && events.empty()) {
      // Hung up without an error from read: treat as gone rather than spin.
      finish(ReaderState::disconnected, 0,
             "The touch device " + path_ + " hung up; every finger was lifted.");
      return;
    }
  }
}

void TouchReader::push_locked(TouchFrame frame) {
  if (queue_.size() >= capacity_) {
    queue_.erase(queue_.begin());
    ++status_.frames_dropped;
  }
  queue_.push_back(std::move(frame));
  ++status_.frames_published;
}

void TouchReader::publish(TouchFrame frame) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    push_locked(std::move(frame));
  }
  frames_ready_.notify_all();
}

void TouchReader::finish(ReaderState state, int error_code, std::string message) {
  TouchFrame last = machine_->lift_all(monotonic_now_us());
  {
    // One critical section: a consumer sees the final frame and the new
    // state together.
    std::lock_guard<std::mutex> lock(mutex_);
    push_locked(std::move(last));
    status_.state = state;
    status_.error_code = error_code;
    status_.message = std::move(message);
    status_.syn_dropped = machine_->stats().drops;
  }
  frames_ready_.notify_all();
}

void TouchReader::set_status(ReaderState state, int error_code, std::string message) {
  std::lock_guard<std::mutex> lock(mutex_);
  status_.state = state;
  status_.error_code = error_code;
  status_.message = std::move(message);
}

std::vector<TouchFrame> TouchReader::poll_frames() {
  std::vector<TouchFrame> out;
  std::lock_guard<std::mutex> lock(mutex_);
  out.swap(queue_);
  return out;
}

bool TouchReader::wait_for_frames(std::chrono::nanoseconds timeout) {
  std::unique_lock<std::mutex> lock(mutex_);
  frames_ready_.wait_for(lock, timeout, [this] {
    return !queue_.empty() || (status_.state != ReaderState::running &&
                               status_.state != ReaderState::idle);
  });
  return !queue_.empty();
}

ReaderStatus TouchReader::status() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return status_;
}

}  // namespace depict::touch
