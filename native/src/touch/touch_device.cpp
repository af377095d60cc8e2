#include "depict/touch/touch_device.h"

#include <dirent.h>
#include <fcntl.h>
#include <grp.h>
#include <libevdev/libevdev.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <cstdlib>

namespace depict::touch {

double AxisInfo::normalize(int raw) const {
  if (maximum <= minimum) return 0.0;
  const double t = (static_cast<double>(raw) - minimum) / (static_cast<double>(maximum) - minimum);
  return std::clamp(t, 0.0, 1.0);
}

std::optional<double> AxisInfo::length_mm() const {
  if (resolution <= 0 || maximum <= minimum) return std::nullopt;
  return (static_cast<double>(maximum) - minimum) / resolution;
}

const char* to_string(TouchDeviceKind kind) {
  switch (kind) {
    case TouchDeviceKind::touchscreen: return "touchscreen";
    case TouchDeviceKind::touchpad: return "touchpad";
  }
  return "unknown";
}

const char* to_string(ProbeStatus status) {
  switch (status) {
    case ProbeStatus::ok: return "ok";
    case ProbeStatus::permission_denied: return "permission_denied";
    case ProbeStatus::error: return "error";
  }
  return "unknown";
}

bool is_multitouch(const libevdev* dev) {
  return libevdev_has_event_code(dev, EV_ABS, ABS_MT_SLOT) &&
         libevdev_has_event_code(dev, EV_ABS, ABS_MT_POSITION_X) &&
         libevdev_has_event_code(dev, EV_ABS, ABS_MT_POSITION_Y);
}

namespace {

AxisInfo axis_of(const libevdev* dev, unsigned code) {
  const input_absinfo* abs = libevdev_get_abs_info(dev, code);
  AxisInfo axis;
  if (abs != nullptr) {
    axis.minimum = abs->minimum;
    axis.maximum = abs->maximum;
    axis.resolution = abs->resolution;
    axis.fuzz = abs->fuzz;
    axis.flat = abs->flat;
  }
  return axis;
}

std::optional<AxisInfo> optional_axis(const libevdev* dev, unsigned code) {
  if (!libevdev_has_event_code(dev, EV_ABS, code)) return std::nullopt;
  return axis_of(dev, code);
}

// "event12" -> 12; other names sort after every event node.
long event_number(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
  if (name.size() <= 5) return -1;
  char* end = nullptr;
  const long n = std::strtol(name.c_str() + 5, &end, 10);
  return (end != nullptr && *end == '\0') ? n : -1;
}

}  // namespace

std::optional<TouchDeviceInfo> describe_device(const libevdev* dev, const std::string& path) {
  if (dev == nullptr || !is_multitouch(dev)) return std::nullopt;
  TouchDeviceInfo info;
  info.path = path;
  info.name = libevdev_get_name(dev);
  info.bustype = libevdev_get_id_bustype(dev);
  info.vendor = libevdev_get_id_vendor(dev);
  info.product = libevdev_get_id_product(dev);
  info.kind = libevdev_has_property(dev, INPUT_PROP_DIRECT) ? TouchDeviceKind::touchscreen
                                                            : TouchDeviceKind::touchpad;
  info.buttonpad = libevdev_has_property(dev, INPUT_PROP_BUTTONPAD) != 0;
  // From the axis rather than libevdev_get_num_slots(), which is only set
  // once libevdev has read a real fd.
  const AxisInfo slot_axis = axis_of(dev, ABS_MT_SLOT);
  info.slots = std::max(0, slot_axis.maximum + 1);
  info.x = axis_of(dev, ABS_MT_POSITION_X);
  info.y = axis_of(dev, ABS_MT_POSITION_Y);
  info.pressure = optional_axis(dev, ABS_MT_PRESSURE);
  info.touch_major = optional_axis(dev, ABS_MT_TOUCH_MAJOR);
  return info;
}

std::string open_error_message(const std::string& path, int error_code) {
  if (error_code == EACCES || error_code == EPERM) {
    std::string group_name = "input";
    struct stat st {};
    if (::stat(path.c_str(), &st) == 0) {
      // getgrgid_r: scans may run on several threads.
      struct group entry {};
      struct group* g = nullptr;
      std::vector<char> buffer(16384);
      if (::getgrgid_r(st.st_gid, &entry, buffer.data(), buffer.size(), &g) == 0 && g != nullptr &&
          g->gr_name != nullptr && std::strcmp(g->gr_name, "root") != 0) {
        group_name = g->gr_name;
      }
    }
    return "Permission denied reading " + path + ". Touch devices belong to the '" + group_name +
           "' group: run `sudo usermod -aG " + group_name +
           " $USER`, then log out and back in (or reboot). The mouse keeps working meanwhile.";
  }
  if (error_code == ENOENT) return "No input device at " + path + " (unplugged?).";
  if (error_code == ENODEV) return "The device at " + path + " was disconnected.";
  return "Cannot read " + path + ": " + std::strerror(error_code) + ".";
}

DeviceScan scan_touch_devices(const std::string& directory) {
  DeviceScan scan;
  DIR* dir = ::opendir(directory.c_str());
  if (dir == nullptr) {
    const int err = errno;
    scan.message = "No input devices: cannot list " + directory + " (" + std::strerror(err) +
                   "). Multi-touch needs Linux evdev; the mouse keeps working.";
    return scan;
  }
  std::vector<std::string> paths;
  while (const dirent* entry = ::readdir(dir)) {
    if (std::strncmp(entry->d_name, "event", 5) == 0) paths.push_back(directory + "/" + entry->d_name);
  }
  ::closedir(dir);
  std::sort(paths.begin(), paths.end(), [](const std::string& a, const std::string& b) {
    const long na = event_number(a), nb = event_number(b);
    if (na != nb) return (na < 0 ? 1L << 30 : na) < (nb < 0 ? 1L << 30 : nb);
    return a < b;
  });

  std::size_t denied = 0;
  for (const std::string& path : paths) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) {
      const int err = errno;
      if (err == ENOENT || err == ENODEV) continue;  // vanished while scanning
      DeviceProbe probe;
      probe.path = path;
      probe.status = (err == EACCES || err == EPERM) ? ProbeStatus::permission_denied
                                                     : ProbeStatus::error;
      probe.error_code = err;
      probe.message = open_error_message(path, err);
      if (probe.status == ProbeStatus::permission_denied) ++denied;
      scan.devices.push_back(std::move(probe));
      continue;
    }
    libevdev* dev = nullptr;
    // Failure here means not an evdev node (ENOTTY, EINVAL): not listed.
    if (libevdev_new_from_fd(fd, &dev) == 0) {
      if (auto info = describe_device(dev, path)) {
        DeviceProbe probe;
        probe.path = path;
        probe.status = ProbeStatus::ok;
        probe.message = std::string(to_string(info->kind)) + " '" + info->name + "'";
        probe.info = std::move(info);
        scan.devices.push_back(std::move(probe));
      }
      libevdev_free(dev);
    }
    ::close(fd);
  }

  const bool any_ok = std::any_of(scan.devices.begin(), scan.devices.end(),
                                  [](const DeviceProbe& p) { return p.status == ProbeStatus::ok; });
  if (!any_ok) {
    if (denied > 0) {
      scan.message = open_error_message(
          std::find_if(scan.devices.begin(), scan.devices.end(),
                       [](const DeviceProbe& p) { return p.status == ProbeStatus::permission_denied; })
              ->path,
          EACCES);
    } else if (!scan.devices.empty()) {
      scan.message = scan.devices.front().message;
    } else {
      scan.message = "No multi-touch device found in " + directory + "; the mouse keeps working.";
    }
  }
  return scan;
}

}  // namespace depict::touch
