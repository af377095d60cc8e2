// Multi-touch devices: what a /dev/input/event* node reports, and how to
// find the ones Depict can use (thesis §1.2: the texturing system was built
// for a multi-touch table; two-finger placement, §1.3, needs one).
//
// A device is usable when it speaks MT protocol B: it has ABS_MT_SLOT,
// ABS_MT_POSITION_X and ABS_MT_POSITION_Y. Protocol-A devices (no slots)
// are not listed; the kernel has converted nearly all drivers to B.
#pragma once

#include <optional>
#include <string>
#include <vector>

struct libevdev;

namespace depict::touch {

// One absolute axis (the kernel's struct input_absinfo, without the value).
struct AxisInfo {
  int minimum = 0;
  int maximum = 0;
  int resolution = 0;  // units per mm for positions (0: unknown)
  int fuzz = 0;
  int flat = 0;

  // (raw - minimum) / (maximum - minimum), clamped to [0, 1]. Returns 0 for
  // an empty range (maximum <= minimum), which some drivers report for
  // axes they never send.
  double normalize(int raw) const;

  // Physical length of the axis in mm, when the resolution is known.
  std::optional<double> length_mm() const;
};

// Direct devices put the touch where the finger is (touchscreens, the
// thesis's table): the kernel sets INPUT_PROP_DIRECT. Indirect devices
// (touchpads) move a pointer and need a mapping to a viewport region.
enum class TouchDeviceKind { touchscreen, touchpad };

const char* to_string(TouchDeviceKind kind);

// What the slot state machine and the add-on need to know about a device.
struct TouchDeviceInfo {
  std::string path;  // /dev/input/eventN; empty for a device not on disk
  std::string name;
  int bustype = 0;
  int vendor = 0;
  int product = 0;
  TouchDeviceKind kind = TouchDeviceKind::touchscreen;  // from INPUT_PROP_DIRECT
  bool buttonpad = false;  // INPUT_PROP_BUTTONPAD: a clickpad, the pad is the button
  int slots = 0;           // ABS_MT_SLOT maximum + 1: simultaneous contacts tracked
  AxisInfo x;              // ABS_MT_POSITION_X
  AxisInfo y;              // ABS_MT_POSITION_Y
  std::optional<AxisInfo> pressure;     // ABS_MT_PRESSURE, when reported
  std::optional<AxisInfo> touch_major;  // ABS_MT_TOUCH_MAJOR, when reported
};

// True when dev reports ABS_MT_SLOT, ABS_MT_POSITION_X and ABS_MT_POSITION_Y.
bool is_multitouch(const libevdev* dev);

// Reads a multi-touch device's description from libevdev (a device opened
// with libevdev_new_from_fd, or one built by hand with libevdev_new and
// libevdev_enable_event_code). path is copied into the result. Returns
// nullopt when !is_multitouch(dev).
std::optional<TouchDeviceInfo> describe_device(const libevdev* dev, const std::string& path = {});

// The outcome of looking at one event node.
enum class ProbeStatus {
  ok,                 // a multi-touch device; info is set
  permission_denied,  // open() failed with EACCES or EPERM; see message for the fix
  error,              // open() or libevdev failed otherwise (errno in error_code)
};

const char* to_string(ProbeStatus status);

struct DeviceProbe {
  std::string path;
  ProbeStatus status = ProbeStatus::ok;
  int error_code = 0;   // errno for permission_denied and error
  std::string message;  // human-readable; for permission_denied it says how to fix it
  std::optional<TouchDeviceInfo> info;
};

struct DeviceScan {
  // Multi-touch devices and nodes that could not be opened, ordered by
  // event number (event2 before event10). Nodes that open but are not
  // multi-touch (keyboards, mice) and files that are not evdev nodes are
  // left out.
  std::vector<DeviceProbe> devices;
  // Empty when at least one device has status ok; otherwise why touch is
  // unavailable (no input directory, permission denied with the fix, or no
  // multi-touch device), suitable for the add-on's status line.
  std::string message;
};

// Looks at every "event*" node in directory (the default is where udev
// puts them). Opens each read-only and non-blocking, reads its description,
// closes it. Never throws for a missing directory or unreadable nodes.
DeviceScan scan_touch_devices(const std::string& directory = "/dev/input");

// The status message for an open() failure on path with errno error_code:
// for EACCES/EPERM, names the node's group (normally "input") and says how
// to join it.
std::string open_error_message(const std::string& path, int error_code);

}  // namespace depict::touch
