#include "depict/touch/event_source.h"

#include <fcntl.h>
#include <libevdev/libevdev.h>
#include <linux/input.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <system_error>

namespace depict::touch {

namespace {

InputEvent from_kernel(const input_event& ev) {
  InputEvent e;
  e.time_us = static_cast<std::int64_t>(ev.input_event_sec) * 1000000 +
              static_cast<std::int64_t>(ev.input_event_usec);
  e.type = ev.type;
  e.code = ev.code;
  e.value = ev.value;
  return e;
}

SourceEvent synthetic(std::int64_t time_us, unsigned code, int value) {
  SourceEvent s;
  s.event.time_us = time_us;
  s.event.type = EV_ABS;
  s.event.code = static_cast<std::uint16_t>(code);
  s.event.value = value;
  s.sync = true;
  return s;
}

// The errno of a read that reports a vanished device.
bool is_disconnection(int err) { return err == ENODEV; }

}  // namespace

std::vector<unsigned char> encode_kernel_events(const std::vector<InputEvent>& events) {
  std::vector<unsigned char> bytes(events.size() * sizeof(input_event));
  for (std::size_t i = 0; i < events.size(); ++i) {
    const std::int64_t t = events[i].time_us;
    const std::int64_t sec = t >= 0 ? t / 1000000 : -((-t + 999999) / 1000000);
    input_event ev{};
    ev.input_event_sec = static_cast<decltype(ev.input_event_sec)>(sec);
    ev.input_event_usec = static_cast<decltype(ev.input_event_usec)>(t - sec * 1000000);
    ev.type = events[i].type;
    ev.code = events[i].code;
    ev.value = events[i].value;
    std::memcpy(bytes.data() + i * sizeof ev, &ev, sizeof ev);
  }
  return bytes;
}

std::vector<SourceEvent> EventSource::initial_state(std::int64_t) const { return {}; }

LibevdevSource::LibevdevSource(int fd, libevdev* dev, TouchDeviceInfo info)
    : fd_(fd), dev_(dev), info_(std::move(info)) {}

LibevdevSource::~LibevdevSource() {
  libevdev_free(dev_);
  ::close(fd_);
}

LibevdevSource::Opened LibevdevSource::open(const std::string& path) {
  Opened result;
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    result.error_code = errno;
    result.status = (result.error_code == EACCES || result.error_code == EPERM)
                        ? ProbeStatus::permission_denied
                        : ProbeStatus::error;
    result.message = open_error_message(path, result.error_code);
    return result;
  }
  libevdev* dev = nullptr;
  if (const int rc = libevdev_new_from_fd(fd, &dev); rc < 0) {
    ::close(fd);
    result.status = ProbeStatus::error;
    result.error_code = -rc;
    result.message = path + " is not an evdev input device (" + std::strerror(-rc) + ").";
    return result;
  }
  std::optional<TouchDeviceInfo> info = describe_device(dev, path);
  if (!info || info->slots < 1 || info->x.maximum <= info->x.minimum ||
      info->y.maximum <= info->y.minimum) {
    result.status = ProbeStatus::error;
    result.message = path + " ('" + libevdev_get_name(dev) +
                     "') is not a multi-touch device: it lacks ABS_MT_SLOT or "
                     "ABS_MT_POSITION_X/Y, or reports empty ranges.";
    libevdev_free(dev);
    ::close(fd);
    return result;
  }
  // Frame times comparable with steady_clock and Python's time.monotonic().
  if (const int rc = libevdev_set_clock_id(dev, CLOCK_MONOTONIC); rc < 0) {
    result.status = ProbeStatus::error;
    result.error_code = -rc;
    result.message = "Cannot set the clock of " + path + ": " + std::strerror(-rc) + ".";
    libevdev_free(dev);
    ::close(fd);
    return result;
  }
  result.source.reset(new LibevdevSource(fd, dev, std::move(*info)));
  return result;
}

ReadResult LibevdevSource::read_available(std::vector<SourceEvent>& out) {
  for (;;) {
    input_event ev{};
    int rc = libevdev_next_event(dev_, LIBEVDEV_READ_FLAG_NORMAL, &ev);
    if (rc == LIBEVDEV_READ_STATUS_SUCCESS) {
      out.push_back({from_kernel(ev), false});
      continue;
    }
    if (rc == LIBEVDEV_READ_STATUS_SYNC) {
      // ev is the SYN_DROPPED; the state machine starts discarding. Then
      // the delta libevdev computed, until it reports -EAGAIN.
      out.push_back({from_kernel(ev), false});
      for (;;) {
        rc = libevdev_next_event(dev_, LIBEVDEV_READ_FLAG_SYNC, &ev);
        if (rc != LIBEVDEV_READ_STATUS_SYNC) break;
        out.push_back({from_kernel(ev), true});
      }
      if (rc == -EAGAIN) continue;
    }
    if (rc == -EAGAIN) return {ReadOutcome::ok, 0};
    if (is_disconnection(-rc)) return {ReadOutcome::disconnected, -rc};
    return {ReadOutcome::error, -rc};
  }
}

std::vector<SourceEvent> LibevdevSource::initial_state(std::int64_t time_us) const {
  std::vector<SourceEvent> out;
  const unsigned codes[] = {ABS_MT_POSITION_X, ABS_MT_POSITION_Y, ABS_MT_PRESSURE,
                            ABS_MT_TOUCH_MAJOR, ABS_MT_TRACKING_ID};
  for (int slot = 0; slot < info_.slots; ++slot) {
    out.push_back(synthetic(time_us, ABS_MT_SLOT, slot));
    for (const unsigned code : codes) {
      if (!libevdev_has_event_code(dev_, EV_ABS, code)) continue;
      out.push_back(synthetic(time_us, code,
                              libevdev_get_slot_value(dev_, static_cast<unsigned>(slot), code)));
    }
  }
  out.push_back(synthetic(time_us, ABS_MT_SLOT, libevdev_get_current_slot(dev_)));
  SourceEvent report;
  report.event.time_us = time_us;
  report.event.type = EV_SYN;
  report.event.code = SYN_REPORT;
  report.sync = true;
  out.push_back(report);
  return out;
}

RawEventSource::RawEventSource(int fd) : fd_(::fcntl(fd, F_DUPFD_CLOEXEC, 0)) {
  if (fd_ < 0) throw std::system_error(errno, std::generic_category(), "RawEventSource: dup");
  const int flags = ::fcntl(fd_, F_GETFL);
  if (flags < 0 || ::fcntl(fd_, F_SETFL, flags | O_NONBLOCK) < 0) {
    const int err = errno;
    ::close(fd_);
    throw std::system_error(err, std::generic_category(), "RawEventSource: O_NONBLOCK");
  }
}

RawEventSource::~RawEventSource() { ::close(fd_); }

ReadResult RawEventSource::read_available(std::vector<SourceEvent>& out) {
  constexpr std::size_t kRecord = sizeof(input_event);
  unsigned char buffer[64 * sizeof(input_event)];
  for (;;) {
    const ssize_t n = ::read(fd_, buffer, sizeof buffer);
    if (n == 0) return {ReadOutcome::disconnected, 0};
    if (n < 0) {
      const int err = errno;
      if (err == EINTR) continue;
      if (err == EAGAIN || err == EWOULDBLOCK) return {ReadOutcome::ok, 0};
      if (is_disconnection(err)) return {ReadOutcome::disconnected, err};
      return {ReadOutcome::error, err};
    }
    partial_.insert(partial_.end(), buffer, buffer + n);
    std::size_t used = 0;
    for (; used + kRecord <= partial_.size(); used += kRecord) {
      input_event ev{};
      std::memcpy(&ev, partial_.data() + used, kRecord);
      out.push_back({from_kernel(ev), false});
    }
    partial_.erase(partial_.begin(), partial_.begin() + static_cast<std::ptrdiff_t>(used));
  }
}

}  // namespace depict::touch
