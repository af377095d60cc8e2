// Python bindings of depict/touch, as the submodule depict_native.touch:
//
//   list_devices(directory="/dev/input") -> [dict]     multi-touch nodes + unreadable ones
//   scan_devices(directory="/dev/input") -> {"devices": [dict], "message": str}
//   TouchReader(path) / TouchReader.from_fd(fd, device)
//       start() -> status dict, stop(), poll_frames() -> [TouchFrame],
//       wait_for_frames(timeout_s) -> bool, status() -> dict, device -> dict
//   SlotStateMachine(device)  feed / feed_sync / feed_events / lift_all
//   similarity_from_two_fingers(p0, p1, q0, q1) -> Similarity2D | None
//   TwoFingerPlacement(width, height).update(frame)
//   LiveConstraintTracker(max_live=10, first_id=0).apply(frame) -> [ConstraintEvent]
//   encode_events([(type, code, value, time_s)]) -> bytes of struct input_event
//
// A device dict (list_devices, TouchReader.device) has path, name, bustype,
// vendor, product, kind ("touchscreen" | "touchpad"), direct, buttonpad,
// slots, x, y (axis dicts: min, max, resolution, fuzz, flat), pressure and
// touch_major (axis dict or None), width_mm, height_mm (None if unknown).
// SlotStateMachine and from_fd need only slots, x, y and optionally
// pressure, touch_major; an axis may also be a (min, max) pair.
//
// Times are seconds (float) on Python's side, CLOCK_MONOTONIC for devices
// read by TouchReader, so time.monotonic() - frame.time is the latency.
// Calls that wait or take the reader's lock release the GIL.
#include <linux/input.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <optional>
#include <system_error>
#include <string>
#include <utility>
#include <vector>

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "array_checks.h"
#include "bindings.h"
#include "depict/touch/event_source.h"
#include "depict/touch/live_constraint_tracker.h"
#include "depict/touch/slot_state_machine.h"
#include "depict/touch/touch_device.h"
#include "depict/touch/touch_reader.h"
#include "depict/touch/two_finger_similarity.h"

namespace py = pybind11;

namespace depict::python {
namespace {

using namespace depict::touch;

// Event times in seconds as microseconds; ValueError for a time that is
// not finite or does not fit (llround would be undefined).
std::int64_t to_us(double seconds) {
  if (!(std::abs(seconds) < 9e12)) {
    throw py::value_error("an event time must be finite seconds within +-9e12; got " + std::to_string(seconds));
  }
  return static_cast<std::int64_t>(std::llround(seconds * 1e6));
}
double to_seconds(std::int64_t us) { return static_cast<double>(us) / 1e6; }

py::object optional_double(const std::optional<double>& v) {
  return v ? py::object(py::float_(*v)) : py::object(py::none());
}

py::dict axis_dict(const AxisInfo& a) {
  py::dict d;
  d["min"] = a.minimum;
  d["max"] = a.maximum;
  d["resolution"] = a.resolution;
  d["fuzz"] = a.fuzz;
  d["flat"] = a.flat;
  return d;
}

py::object optional_axis_dict(const std::optional<AxisInfo>& a) {
  return a ? py::object(axis_dict(*a)) : py::object(py::none());
}

void fill_device_dict(py::dict& d, const TouchDeviceInfo& info) {
  d["path"] = info.path;
  d["name"] = info.name;
  d["bustype"] = info.bustype;
  d["vendor"] = info.vendor;
  d["product"] = info.product;
  d["kind"] = to_string(info.kind);
  d["direct"] = info.kind == TouchDeviceKind::touchscreen;
  d["buttonpad"] = info.buttonpad;
  d["slots"] = info.slots;
  d["x"] = axis_dict(info.x);
  d["y"] = axis_dict(info.y);
  d["pressure"] = optional_axis_dict(info.pressure);
  d["touch_major"] = optional_axis_dict(info.touch_major);
  d["width_mm"] = optional_double(info.x.length_mm());
  d["height_mm"] = optional_double(info.y.length_mm());
}

py::dict device_dict(const TouchDeviceInfo& info) {
  py::dict d;
  fill_device_dict(d, info);
  return d;
}

py::dict probe_dict(const DeviceProbe& p) {
  py::dict d;
  if (p.info) fill_device_dict(d, *p.info);
  d["path"] = p.path;
  d["status"] = to_string(p.status);
  d["error_code"] = p.error_code;
  d["message"] = p.message;
  return d;
}

int int_item(const py::dict& d, const char* key, const char* where, int fallback, bool required) {
  if (!d.contains(key) || d[key].is_none()) {
    if (required) throw py::value_error(std::string(where) + ": missing '" + key + "'");
    return fallback;
  }
  try {
    return d[key].cast<int>();
  } catch (const py::cast_error&) {
    throw py::value_error(std::string(where) + ": '" + key + "' must be an int, got " +
                          std::string(py::str(py::type::handle_of(d[key]).attr("__name__"))));
  }
}

AxisInfo parse_axis(const py::handle& h, const std::string& name) {
  AxisInfo a;
  if (py::isinstance<py::dict>(h)) {
    const py::dict d = py::reinterpret_borrow<py::dict>(h);
    const std::string where = "device axis '" + name + "'";
    a.minimum = int_item(d, "min", where.c_str(), 0, true);
    a.maximum = int_item(d, "max", where.c_str(), 0, true);
    a.resolution = int_item(d, "resolution", where.c_str(), 0, false);
    a.fuzz = int_item(d, "fuzz", where.c_str(), 0, false);
    a.flat = int_item(d, "flat", where.c_str(), 0, false);
    return a;
  }
  if (py::isinstance<py::sequence>(h) && !py::isinstance<py::str>(h) && py::len(h) == 2) {
    const py::sequence s = py::reinterpret_borrow<py::sequence>(h);
    a.minimum = s[0].cast<int>();
    a.maximum = s[1].cast<int>();
    return a;
  }
  throw py::value_error("device axis '" + name +
                        "' must be a dict with 'min' and 'max' or a (min, max) pair, got " +
                        std::string(py::str(py::type::handle_of(h).attr("__name__"))));
}

TouchDeviceInfo parse_device(const py::dict& d) {
  TouchDeviceInfo info;
  info.slots = int_item(d, "slots", "device", 0, true);
  for (const char* key : {"x", "y"}) {
    if (!d.contains(key)) throw py::value_error(std::string("device: missing axis '") + key + "'");
  }
  info.x = parse_axis(d["x"], "x");
  info.y = parse_axis(d["y"], "y");
  if (d.contains("pressure") && !d["pressure"].is_none()) info.pressure = parse_axis(d["pressure"], "pressure");
  if (d.contains("touch_major") && !d["touch_major"].is_none()) {
    info.touch_major = parse_axis(d["touch_major"], "touch_major");
  }
  if (d.contains("path") && !d["path"].is_none()) info.path = d["path"].cast<std::string>();
  if (d.contains("name") && !d["name"].is_none()) info.name = d["name"].cast<std::string>();
  if (d.contains("kind") && !d["kind"].is_none()) {
    info.kind = d["kind"].cast<std::string>() == "touchpad" ? TouchDeviceKind::touchpad
                                                            : TouchDeviceKind::touchscreen;
  }
  return info;
}

py::dict status_dict(const ReaderStatus& s) {
  py::dict d;
  d["state"] = to_string(s.state);
  d["error_code"] = s.error_code;
  d["message"] = s.message;
  d["events_read"] = s.events_read;
  d["frames_published"] = s.frames_published;
  d["frames_dropped"] = s.frames_dropped;
  d["syn_dropped"] = s.syn_dropped;
  return d;
}

py::dict stats_dict(const SlotStateMachineStats& s) {
  py::dict d;
  d["events"] = s.events;
  d["frames"] = s.frames;
  d["drops"] = s.drops;
  d["discarded_events"] = s.discarded_events;
  d["invalid_slot_events"] = s.invalid_slot_events;
  return d;
}

py::dict contact_dict(const TouchContact& c) {
  py::dict d;
  d["id"] = c.id;
  d["slot"] = c.slot;
  d["tracking_id"] = c.tracking_id;
  d["phase"] = to_string(c.phase);
  d["x"] = c.x;
  d["y"] = c.y;
  d["pressure"] = optional_double(c.pressure);
  d["touch_major"] = optional_double(c.touch_major);
  d["raw_x"] = c.raw_x;
  d["raw_y"] = c.raw_y;
  return d;
}

py::dict frame_dict(const TouchFrame& f) {
  py::dict d;
  d["time"] = to_seconds(f.time_us);
  d["time_us"] = f.time_us;
  d["sequence"] = f.sequence;
  d["resynced"] = f.resynced;
  d["final"] = f.final;
  py::list contacts;
  for (const TouchContact& c : f.contacts) contacts.append(contact_dict(c));
  d["contacts"] = contacts;
  return d;
}

// An event's type or code (16 bits in struct input_event) or value (32).
template <typename T>
T event_field(const py::handle& v, const char* name) {
  long long x = 0;
  try {
    x = v.cast<long long>();
  } catch (const py::cast_error&) {
    throw py::value_error(std::string("an event's ") + name + " must be an integer; got " + std::string(py::repr(v)));
  }
  if (x < std::numeric_limits<T>::min() || x > std::numeric_limits<T>::max()) {
    throw py::value_error(std::string("an event's ") + name + " must be in [" +
                          std::to_string(std::numeric_limits<T>::min()) + ", " +
                          std::to_string(std::numeric_limits<T>::max()) + "]; got " + std::to_string(x));
  }
  return static_cast<T>(x);
}

InputEvent event(const py::handle& type, const py::handle& code, const py::handle& value, double time) {
  InputEvent e;
  e.type = event_field<std::uint16_t>(type, "type");
  e.code = event_field<std::uint16_t>(code, "code");
  e.value = event_field<std::int32_t>(value, "value");
  e.time_us = to_us(time);
  return e;
}

InputEvent parse_event(const py::handle& h) {
  if (!py::isinstance<py::sequence>(h) || py::len(h) < 3 || py::len(h) > 4) {
    throw py::value_error("an event is (type, code, value) or (type, code, value, time_s), got " +
                          std::string(py::repr(h)));
  }
  const py::sequence s = py::reinterpret_borrow<py::sequence>(h);
  double time = 0.0;
  if (py::len(s) == 4) {
    try {
      time = s[3].cast<double>();
    } catch (const py::cast_error&) {
      throw py::value_error("an event's time_s must be a number; got " + std::string(py::repr(s[3])));
    }
  }
  return event(s[0], s[1], s[2], time);
}

py::bytes encode_events(const py::iterable& events) {
  std::vector<InputEvent> parsed;
  for (const py::handle& h : events) parsed.push_back(parse_event(h));
  const std::vector<unsigned char> bytes = encode_kernel_events(parsed);
  return py::bytes(reinterpret_cast<const char*>(bytes.data()), bytes.size());
}

std::pair<double, double> as_pair(const Point2& p) { return {p.x, p.y}; }
Point2 as_point(const std::pair<double, double>& p, const char* name) {
  return {require_moderate(p.first, name), require_moderate(p.second, name)};
}

// Kernel event codes, for feeding recorded streams.
void bind_event_codes(py::module_& m) {
  for (const auto& [name, value] : std::vector<std::pair<const char*, int>>{
           {"EV_SYN", EV_SYN}, {"EV_KEY", EV_KEY}, {"EV_ABS", EV_ABS}, {"EV_MSC", EV_MSC},
           {"SYN_REPORT", SYN_REPORT}, {"SYN_MT_REPORT", SYN_MT_REPORT},
           {"SYN_DROPPED", SYN_DROPPED}, {"BTN_TOUCH", BTN_TOUCH}, {"ABS_X", ABS_X},
           {"ABS_Y", ABS_Y}, {"ABS_MT_SLOT", ABS_MT_SLOT},
           {"ABS_MT_TOUCH_MAJOR", ABS_MT_TOUCH_MAJOR},
           {"ABS_MT_POSITION_X", ABS_MT_POSITION_X}, {"ABS_MT_POSITION_Y", ABS_MT_POSITION_Y},
           {"ABS_MT_TRACKING_ID", ABS_MT_TRACKING_ID}, {"ABS_MT_PRESSURE", ABS_MT_PRESSURE}}) {
    m.attr(name) = value;
  }
  m.attr("INPUT_EVENT_SIZE") = sizeof(input_event);
}

// Device scan (touch_device.h) and the event encoder (event_source.h).
void bind_devices(py::module_& m) {
  m.def(
      "list_devices",
      [](const std::string& directory) {
        DeviceScan scan;
        {
          py::gil_scoped_release release;
          scan = scan_touch_devices(directory);
        }
        py::list out;
        for (const DeviceProbe& p : scan.devices) out.append(probe_dict(p));
        return out;
      },
      py::arg("directory") = "/dev/input",
      "Multi-touch event nodes in directory, and nodes that could not be opened: dicts with "
      "path, status ('ok' | 'permission_denied' | 'error'), error_code, message and, for 'ok', "
      "the device fields (name, kind, slots, x, y, pressure, ...).");
  m.def(
      "scan_devices",
      [](const std::string& directory) {
        DeviceScan scan;
        {
          py::gil_scoped_release release;
          scan = scan_touch_devices(directory);
        }
        py::list devices;
        for (const DeviceProbe& p : scan.devices) devices.append(probe_dict(p));
        py::dict d;
        d["devices"] = devices;
        d["message"] = scan.message;
        return d;
      },
      py::arg("directory") = "/dev/input",
      "Like list_devices, plus 'message': empty when a device is usable, else why touch is "
      "unavailable (with the fix for permission problems).");
  m.def("encode_events", &encode_events, py::arg("events"),
        "Packs (type, code, value[, time_s]) tuples as struct input_event records, the format "
        "TouchReader.from_fd reads.");
}

// Contacts and frames (slot_state_machine.h).
void bind_frames(py::module_& m) {
  py::class_<TouchContact>(m, "TouchContact")
      .def_readonly("id", &TouchContact::id)
      .def_readonly("slot", &TouchContact::slot)
      .def_readonly("tracking_id", &TouchContact::tracking_id)
      .def_property_readonly("phase", [](const TouchContact& c) { return to_string(c.phase); },
                             "'down' | 'move' | 'stationary' | 'up'")
      .def_readonly("x", &TouchContact::x, "normalized to [0, 1] by the x axis range")
      .def_readonly("y", &TouchContact::y, "normalized to [0, 1] by the y axis range")
      .def_readonly("pressure", &TouchContact::pressure, "[0, 1], None without a pressure axis")
      .def_readonly("touch_major", &TouchContact::touch_major)
      .def_readonly("raw_x", &TouchContact::raw_x)
      .def_readonly("raw_y", &TouchContact::raw_y)
      .def("to_dict", &contact_dict)
      .def("__repr__", [](const TouchContact& c) {
        return "TouchContact(id=" + std::to_string(c.id) + ", " + to_string(c.phase) +
               ", x=" + std::to_string(c.x) + ", y=" + std::to_string(c.y) + ")";
      });

  py::class_<TouchFrame>(m, "TouchFrame")
      .def_property_readonly("time", [](const TouchFrame& f) { return to_seconds(f.time_us); },
                             "seconds; CLOCK_MONOTONIC for devices (compare time.monotonic())")
      .def_readonly("time_us", &TouchFrame::time_us)
      .def_readonly("sequence", &TouchFrame::sequence)
      .def_readonly("resynced", &TouchFrame::resynced)
      .def_readonly("final", &TouchFrame::final)
      .def_readonly("contacts", &TouchFrame::contacts)
      .def("to_dict", &frame_dict)
      .def("__repr__", [](const TouchFrame& f) {
        return "TouchFrame(seq=" + std::to_string(f.sequence) + ", t=" +
               std::to_string(to_seconds(f.time_us)) + ", contacts=" +
               std::to_string(f.contacts.size()) + (f.resynced ? ", resynced" : "") +
               (f.final ? ", final" : "") + ")";
      });
}

// The MT protocol-B slot state machine (slot_state_machine.h).
void bind_slot_state_machine(py::module_& m) {
  py::class_<SlotStateMachine>(m, "SlotStateMachine",
                               "MT protocol-B slot state machine (see slot_state_machine.h for "
                               "the SYN_DROPPED contract).")
      .def(py::init([](const py::dict& device) { return SlotStateMachine(parse_device(device)); }),
           py::arg("device"))
      .def(
          "feed",
          [](SlotStateMachine& self, const py::int_& type, const py::int_& code, const py::int_& value,
             double time) { return self.feed(event(type, code, value, time)); },
          py::arg("type"), py::arg("code"), py::arg("value"), py::arg("time") = 0.0,
          "One event read in normal mode; a TouchFrame at SYN_REPORT, else None.")
      .def(
          "feed_sync",
          [](SlotStateMachine& self, const py::int_& type, const py::int_& code, const py::int_& value,
             double time) { return self.feed_sync(event(type, code, value, time)); },
          py::arg("type"), py::arg("code"), py::arg("value"), py::arg("time") = 0.0,
          "One event of a libevdev resync (LIBEVDEV_READ_FLAG_SYNC).")
      .def(
          "feed_events",
          [](SlotStateMachine& self, const py::iterable& events, bool sync) {
            std::vector<InputEvent> parsed;
            for (const py::handle& h : events) parsed.push_back(parse_event(h));
            std::vector<TouchFrame> frames;
            for (const InputEvent& e : parsed) {
              auto f = sync ? self.feed_sync(e) : self.feed(e);
              if (f) frames.push_back(std::move(*f));
            }
            return frames;
          },
          py::arg("events"), py::arg("sync") = false,
          "Feeds (type, code, value[, time_s]) tuples; returns the frames they produce.")
      .def(
          "lift_all", [](SlotStateMachine& self, double time) { return self.lift_all(to_us(time)); },
          py::arg("time") = 0.0, "Ends every contact: a final frame with all of them up.")
      .def_property_readonly("discarding", &SlotStateMachine::discarding)
      .def_property_readonly("live_contacts", &SlotStateMachine::live_contacts)
      .def_property_readonly("slots", &SlotStateMachine::slots)
      .def_property_readonly("stats",
                             [](const SlotStateMachine& self) { return stats_dict(self.stats()); });
}

// The reader thread (touch_reader.h).
void bind_reader(py::module_& m) {
  py::class_<TouchReader>(m, "TouchReader",
                          "A reader thread on one touch device; poll_frames() never blocks.")
      .def(py::init([](const std::string& path, std::size_t capacity) {
             return std::make_unique<TouchReader>(path, capacity);
           }),
           py::arg("path"), py::arg("queue_capacity") = TouchReader::kDefaultQueueCapacity)
      .def_static(
          "from_fd",
          [](int fd, const py::dict& device, std::size_t capacity) {
            TouchDeviceInfo info = parse_device(device);
            std::unique_ptr<EventSource> source;
            try {
              source = std::make_unique<RawEventSource>(fd);
            } catch (const std::system_error& e) {
              throw py::value_error(std::string("TouchReader.from_fd: ") + e.what());
            }
            return std::make_unique<TouchReader>(std::move(source), std::move(info), capacity);
          },
          py::arg("fd"), py::arg("device"),
          py::arg("queue_capacity") = TouchReader::kDefaultQueueCapacity,
          "Reads raw struct input_event records (see encode_events) from a duplicate of fd, "
          "e.g. a pipe; device gives slots and axis ranges. End of stream = disconnected.")
      .def(
          "start",
          [](TouchReader& self) {
            ReaderStatus s;
            {
              py::gil_scoped_release release;
              s = self.start();
            }
            return status_dict(s);
          },
          "Opens the device and starts the thread; returns the status dict (state 'running' or "
          "why not: 'permission_denied', 'not_found', 'error').")
      .def("stop", &TouchReader::stop, py::call_guard<py::gil_scoped_release>(),
           "Stops the thread promptly; a last frame lifts every finger still down.")
      .def(
          "poll_frames",
          [](TouchReader& self) {
            std::vector<TouchFrame> frames;
            {
              py::gil_scoped_release release;
              frames = self.poll_frames();
            }
            return frames;
          },
          "Every frame published since the last call, oldest first; never blocks.")
      .def(
          "wait_for_frames",
          [](TouchReader& self, double timeout) {
            py::gil_scoped_release release;
            return self.wait_for_frames(std::chrono::nanoseconds(
                static_cast<std::int64_t>(std::max(0.0, timeout) * 1e9)));
          },
          py::arg("timeout"), "Blocks (GIL released) until frames are pending or the reader ends.")
      .def("status", [](const TouchReader& self) { return status_dict(self.status()); },
           "state ('idle' | 'running' | 'stopped' | 'disconnected' | 'permission_denied' | "
           "'not_found' | 'error'), message, error_code and counters.")
      .def_property_readonly("device", [](const TouchReader& self) { return device_dict(self.device()); })
      .def("__enter__",
           [](TouchReader& self) -> TouchReader& {
             {
               py::gil_scoped_release release;
               self.start();
             }
             return self;
           },
           py::return_value_policy::reference)
      .def("__exit__", [](TouchReader& self, const py::args&) {
        py::gil_scoped_release release;
        self.stop();
      });
}

// The similarity of two fingers' motion (two_finger_similarity.h).
void bind_similarity(py::module_& m) {
  py::class_<Similarity2D>(m, "Similarity2D", "z -> a z + b, a = a_re + i a_im, b = tx + i ty")
      .def(py::init([](double a_re, double a_im, double tx, double ty) {
             return Similarity2D{require_moderate(a_re, "a_re"), require_moderate(a_im, "a_im"),
                                 require_moderate(tx, "tx"), require_moderate(ty, "ty")};
           }),
           py::arg("a_re") = 1.0, py::arg("a_im") = 0.0, py::arg("tx") = 0.0, py::arg("ty") = 0.0)
      .def_static(
          "from_parts",
          [](double scale, double rotation, double tx, double ty) {
            return Similarity2D::from_parts(require_moderate(scale, "scale"), require_moderate(rotation, "rotation"),
                                            require_moderate(tx, "tx"), require_moderate(ty, "ty"));
          },
          py::arg("scale"), py::arg("rotation"), py::arg("tx"), py::arg("ty"))
      .def_readonly("a_re", &Similarity2D::a_re)
      .def_readonly("a_im", &Similarity2D::a_im)
      .def_readonly("tx", &Similarity2D::tx)
      .def_readonly("ty", &Similarity2D::ty)
      .def_property_readonly("scale", &Similarity2D::scale)
      .def_property_readonly("rotation", &Similarity2D::rotation, "radians, +x towards +y")
      .def("apply", [](const Similarity2D& s, std::pair<double, double> p) {
             return as_pair(s.apply(as_point(p, "point")));
           }, py::arg("point"))
      .def("inverse", [](const Similarity2D& s) {
             const Similarity2D inverse = s.inverse();
             if (!(s.scale() > 0.0) || !std::isfinite(inverse.a_re) || !std::isfinite(inverse.a_im) ||
                 !std::isfinite(inverse.tx) || !std::isfinite(inverse.ty))
               throw py::value_error("Similarity2D.inverse: scale " + std::to_string(s.scale()) +
                                     " has no finite inverse");
             return inverse;
           })
      .def("then", &Similarity2D::then, py::arg("next"), "this, then next")
      .def("matrix", [](const Similarity2D& s) {
        return std::vector<std::vector<double>>{{s.a_re, -s.a_im, s.tx}, {s.a_im, s.a_re, s.ty}};
      }, "2x3 rows [[a_re, -a_im, tx], [a_im, a_re, ty]]")
      .def("__repr__", [](const Similarity2D& s) {
        return "Similarity2D(scale=" + std::to_string(s.scale()) + ", rotation=" +
               std::to_string(s.rotation()) + ", t=(" + std::to_string(s.tx) + ", " +
               std::to_string(s.ty) + "))";
      });

  m.def(
      "similarity_from_two_fingers",
      [](std::pair<double, double> p0, std::pair<double, double> p1, std::pair<double, double> q0,
         std::pair<double, double> q1, double min_separation) {
        return similarity_from_two_fingers(as_point(p0, "p0"), as_point(p1, "p1"), as_point(q0, "q0"),
                                           as_point(q1, "q1"), require_moderate(min_separation, "min_separation"));
      },
      py::arg("p0"), py::arg("p1"), py::arg("q0"), py::arg("q1"),
      py::arg("min_separation") = kMinFingerSeparation,
      "The similarity S with S(p0) = q0, S(p1) = q1 (thesis Fig. 1.3), or None when the "
      "fingers started closer than min_separation. Use isotropic units (pixels, mm).");
}

// Two-finger texture placement (two_finger_similarity.h).
void bind_two_finger_placement(py::module_& m) {
  py::class_<TwoFingerPlacement>(m, "TwoFingerPlacement",
                                 "Two-finger texture placement over a frame sequence.")
      .def(py::init([](double width, double height) {
             // The contacts' x, y in [0, 1] are scaled by these: a size, so
             // moderate and > 0 (NaN here came out as a NaN transform).
             if (!(require_moderate(width, "width") > 0.0) || !(require_moderate(height, "height") > 0.0))
               throw py::value_error("TwoFingerPlacement: width and height must be > 0; got " +
                                     std::to_string(width) + ", " + std::to_string(height));
             return TwoFingerPlacement(width, height);
           }),
           py::arg("width"), py::arg("height"))
      .def(
          "update",
          [](TwoFingerPlacement& self, const TouchFrame& frame) -> py::object {
            const auto u = self.update(frame);
            if (!u) return py::none();
            py::dict d;
            d["transform"] = u->transform;
            d["fingers"] = u->fingers;
            d["began"] = u->began;
            d["ended"] = u->ended;
            return std::move(d);
          },
          py::arg("frame"),
          "None, or {'transform': Similarity2D since the gesture began, 'fingers', 'began', "
          "'ended'}.")
      .def_property_readonly("active", &TwoFingerPlacement::active);
}

// Live constraints (live_constraint_tracker.h).
void bind_live_constraints(py::module_& m) {
  py::class_<ConstraintEvent>(m, "ConstraintEvent")
      .def_property_readonly("kind", [](const ConstraintEvent& e) { return to_string(e.kind); },
                             "'add' | 'move' | 'pin'")
      .def_readonly("constraint_id", &ConstraintEvent::constraint_id)
      .def_readonly("contact_id", &ConstraintEvent::contact_id)
      .def_readonly("x", &ConstraintEvent::x)
      .def_readonly("y", &ConstraintEvent::y)
      .def_readonly("pressure", &ConstraintEvent::pressure)
      .def_property_readonly("time", [](const ConstraintEvent& e) { return to_seconds(e.time_us); })
      .def("to_dict", [](const ConstraintEvent& e) {
        py::dict d;
        d["kind"] = to_string(e.kind);
        d["constraint_id"] = e.constraint_id;
        d["contact_id"] = e.contact_id;
        d["x"] = e.x;
        d["y"] = e.y;
        d["pressure"] = optional_double(e.pressure);
        d["time"] = to_seconds(e.time_us);
        return d;
      })
      .def("__repr__", [](const ConstraintEvent& e) {
        return std::string(to_string(e.kind)) + "(constraint=" + std::to_string(e.constraint_id) +
               ", contact=" + std::to_string(e.contact_id) + ")";
      });

  py::class_<LiveConstraintTracker>(m, "LiveConstraintTracker",
                                    "Touch contacts -> live constraints: down add, move move, "
                                    "up pin (thesis §1.3).")
      .def(py::init<std::size_t, int>(), py::arg("max_live") = LiveConstraintTracker::kDefaultMaxLive,
           py::arg("first_id") = 0)
      .def("apply", &LiveConstraintTracker::apply, py::arg("frame"))
      .def(
          "apply_all",
          [](LiveConstraintTracker& self, const std::vector<TouchFrame>& frames) {
            std::vector<ConstraintEvent> out;
            for (const TouchFrame& f : frames) {
              for (ConstraintEvent& e : self.apply(f)) out.push_back(std::move(e));
            }
            return out;
          },
          py::arg("frames"))
      .def_property_readonly("live_count", &LiveConstraintTracker::live_count)
      .def("constraint_of", &LiveConstraintTracker::constraint_of, py::arg("contact_id"));
}

}  // namespace

void bind_touch(py::module_& parent) {
  py::module_ m = parent.def_submodule(
      "touch",
      "Multi-touch input through libevdev (thesis §1.2-1.3): device scan, MT protocol-B "
      "slot state machine, reader thread, two-finger similarity, live constraints.");

  bind_event_codes(m);
  bind_devices(m);
  bind_frames(m);
  bind_slot_state_machine(m);
  bind_reader(m);
  bind_similarity(m);
  bind_two_finger_placement(m);
  bind_live_constraints(m);
}

}  // namespace depict::python
