// Fake multi-touch devices for the touch tests, described as tables: the
// properties, keys and absolute axes a kernel driver would announce. The
// same table builds a libevdev device in memory (no fd: enough for
// describe_device) or, through libevdev-uinput, a real virtual device.
#pragma once

#include <libevdev/libevdev.h>
#include <linux/input.h>

#include <memory>
#include <stdexcept>
#include <vector>

#include "depict/touch/touch_device.h"

namespace depict::touch::testing {

struct FakeAxis {
  unsigned code;
  int minimum;
  int maximum;
  int resolution;
  int fuzz;
  int flat;
};

struct FakeDevice {
  const char* name;
  int bustype;
  int vendor;
  int product;
  std::vector<unsigned> props;
  std::vector<unsigned> keys;
  std::vector<unsigned> rels;
  std::vector<FakeAxis> axes;
};

// A 200 x 100 mm touchscreen with pressure and ten slots, like the
// thesis's table (scaled down).
inline const FakeDevice kTouchscreen = {
    "Depict fake touchscreen", BUS_USB, 0x1d6b, 0x0104,
    {INPUT_PROP_DIRECT},
    {BTN_TOUCH},
    {},
    {
        //  code                 min    max    res  fuzz flat
        {ABS_X,                  0,     4000,  20,  0,   0},
        {ABS_Y,                  0,     2000,  20,  0,   0},
        {ABS_MT_SLOT,            0,     9,     0,   0,   0},
        {ABS_MT_TRACKING_ID,     0,     65535, 0,   0,   0},
        {ABS_MT_POSITION_X,      0,     4000,  20,  0,   0},
        {ABS_MT_POSITION_Y,      0,     2000,  20,  0,   0},
        {ABS_MT_PRESSURE,        0,     255,   0,   0,   0},
    },
};

// A clickpad with a centred coordinate system (negative minimum), touch
// size instead of pressure, five slots.
inline const FakeDevice kTouchpad = {
    "Depict fake touchpad", BUS_I8042, 0x0002, 0x0007,
    {INPUT_PROP_POINTER, INPUT_PROP_BUTTONPAD},
    {BTN_LEFT, BTN_TOUCH, BTN_TOOL_FINGER, BTN_TOOL_DOUBLETAP, BTN_TOOL_TRIPLETAP},
    {},
    {
        //  code                 min    max    res  fuzz flat
        {ABS_X,                  -2000, 2000,  40,  0,   0},
        {ABS_Y,                  -1000, 1000,  40,  0,   0},
        {ABS_MT_SLOT,            0,     4,     0,   0,   0},
        {ABS_MT_TRACKING_ID,     0,     65535, 0,   0,   0},
        {ABS_MT_POSITION_X,      -2000, 2000,  40,  8,   0},
        {ABS_MT_POSITION_Y,      -1000, 1000,  40,  8,   0},
        {ABS_MT_TOUCH_MAJOR,     0,     255,   0,   0,   0},
    },
};

// A cheap two-slot touchscreen without pressure or touch size.
inline const FakeDevice kPressurelessScreen = {
    "Depict fake pressureless touchscreen", BUS_USB, 0x1d6b, 0x0105,
    {INPUT_PROP_DIRECT},
    {BTN_TOUCH},
    {},
    {
        //  code                 min    max    res  fuzz flat
        {ABS_X,                  0,     1000,  0,   0,   0},
        {ABS_Y,                  0,     1000,  0,   0,   0},
        {ABS_MT_SLOT,            0,     1,     0,   0,   0},
        {ABS_MT_TRACKING_ID,     0,     65535, 0,   0,   0},
        {ABS_MT_POSITION_X,      0,     1000,  0,   0,   0},
        {ABS_MT_POSITION_Y,      0,     1000,  0,   0,   0},
    },
};

// Not multi-touch: an old single-touch screen and a mouse.
inline const FakeDevice kSingleTouchScreen = {
    "Depict fake single-touch screen", BUS_USB, 0x1d6b, 0x0106,
    {INPUT_PROP_DIRECT},
    {BTN_TOUCH},
    {},
    {
        {ABS_X, 0, 1000, 0, 0, 0},
        {ABS_Y, 0, 1000, 0, 0, 0},
    },
};

inline const FakeDevice kMouse = {
    "Depict fake mouse", BUS_USB, 0x1d6b, 0x0107,
    {INPUT_PROP_POINTER},
    {BTN_LEFT, BTN_RIGHT, BTN_MIDDLE},
    {REL_X, REL_Y, REL_WHEEL},
    {},
};

struct LibevdevDeleter {
  void operator()(libevdev* dev) const { libevdev_free(dev); }
};
using LibevdevPtr = std::unique_ptr<libevdev, LibevdevDeleter>;

// The table as a libevdev device without a file descriptor.
inline LibevdevPtr make_libevdev(const FakeDevice& fake) {
  LibevdevPtr dev(libevdev_new());
  if (!dev) throw std::runtime_error("libevdev_new failed");
  libevdev_set_name(dev.get(), fake.name);
  libevdev_set_id_bustype(dev.get(), fake.bustype);
  libevdev_set_id_vendor(dev.get(), fake.vendor);
  libevdev_set_id_product(dev.get(), fake.product);
  for (unsigned prop : fake.props) libevdev_enable_property(dev.get(), prop);
  for (unsigned key : fake.keys) libevdev_enable_event_code(dev.get(), EV_KEY, key, nullptr);
  for (unsigned rel : fake.rels) libevdev_enable_event_code(dev.get(), EV_REL, rel, nullptr);
  for (const FakeAxis& a : fake.axes) {
    input_absinfo abs{};
    abs.minimum = a.minimum;
    abs.maximum = a.maximum;
    abs.resolution = a.resolution;
    abs.fuzz = a.fuzz;
    abs.flat = a.flat;
    libevdev_enable_event_code(dev.get(), EV_ABS, a.code, &abs);
  }
  return dev;
}

// The description SlotStateMachine gets for the table.
inline TouchDeviceInfo info_of(const FakeDevice& fake) {
  const auto info = describe_device(make_libevdev(fake).get(), "");
  if (!info) throw std::logic_error("fake device is not multi-touch");
  return *info;
}

}  // namespace depict::touch::testing
