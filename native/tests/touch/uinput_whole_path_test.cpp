// The whole path on a real kernel device: a virtual multi-touch screen made
// with libevdev-uinput from the kTouchscreen table, found by
// scan_touch_devices, read by TouchReader through libevdev. Skips, saying
// why, where /dev/uinput is missing or not writable (containers, CI
// without the uinput module).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <libevdev/libevdev-uinput.h>
#include <libevdev/libevdev.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <string>
#include <thread>

#include "depict/touch/event_source.h"
#include "depict/touch/touch_device.h"
#include "depict/touch/touch_reader.h"
#include "touch/fake_devices.h"
#include "touch/touch_script.h"

namespace depict::touch {
namespace {

using namespace std::chrono_literals;
using testing::contact;
using testing::kTouchscreen;
using testing::make_libevdev;
using testing::TouchScript;

// Why the uinput tests cannot run here, or empty when they can.
std::string uinput_unavailable_reason() {
  if (::access("/dev/uinput", F_OK) != 0) {
    return "/dev/uinput does not exist (the uinput kernel module is not loaded: `modprobe "
           "uinput`; containers usually lack it), so no virtual touch device can be made";
  }
  if (::access("/dev/uinput", W_OK) != 0) {
    return "/dev/uinput exists but is not writable by this user (" +
           std::string(std::strerror(errno)) + ")";
  }
  return {};
}

// A virtual device built from a fake-device table; destroyed with the object.
class VirtualDevice {
 public:
  explicit VirtualDevice(const testing::FakeDevice& table) : dev_(make_libevdev(table)) {
    error_ = -libevdev_uinput_create_from_device(dev_.get(), LIBEVDEV_UINPUT_OPEN_MANAGED, &ui_);
    if (error_ != 0) ui_ = nullptr;
  }
  ~VirtualDevice() { destroy(); }
  VirtualDevice(const VirtualDevice&) = delete;
  VirtualDevice& operator=(const VirtualDevice&) = delete;

  bool ok() const { return ui_ != nullptr; }
  int error() const { return error_; }
  // The /dev/input/eventN node, once devtmpfs or udev made it (or empty).
  std::string node() const {
    if (ui_ == nullptr) return {};
    const char* path = libevdev_uinput_get_devnode(ui_);
    if (path == nullptr) return {};
    for (int i = 0; i < 300 && ::access(path, R_OK) != 0; ++i) std::this_thread::sleep_for(10ms);
    return ::access(path, R_OK) == 0 ? path : std::string();
  }
  void write(const std::vector<InputEvent>& events) const {
    for (const InputEvent& e : events) {
      ASSERT_EQ(libevdev_uinput_write_event(ui_, e.type, e.code, e.value), 0);
    }
  }
  void destroy() {
    if (ui_ != nullptr) libevdev_uinput_destroy(ui_);
    ui_ = nullptr;
  }

 private:
  testing::LibevdevPtr dev_;
  libevdev_uinput* ui_ = nullptr;
  int error_ = 0;
};

std::vector<TouchFrame> collect(TouchReader& reader, std::size_t n) {
  std::vector<TouchFrame> all;
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while (all.size() < n && std::chrono::steady_clock::now() < deadline) {
    reader.wait_for_frames(50ms);
    for (TouchFrame& f : reader.poll_frames()) all.push_back(std::move(f));
  }
  return all;
}

#define REQUIRE_UINPUT()                                                                \
  do {                                                                                  \
    if (const std::string why = uinput_unavailable_reason(); !why.empty())              \
      GTEST_SKIP() << why;                                                              \
  } while (0)

TEST(UinputWholePath, ScanFindsTheVirtualTouchscreen) {
  REQUIRE_UINPUT();
  VirtualDevice device(kTouchscreen);
  if (!device.ok()) GTEST_SKIP() << "libevdev_uinput_create_from_device: " << std::strerror(device.error());
  const std::string node = device.node();
  if (node.empty()) GTEST_SKIP() << "no /dev/input node appeared for the virtual device (no devtmpfs/udev)";
  const DeviceScan scan = scan_touch_devices("/dev/input");
  const auto it = std::find_if(scan.devices.begin(), scan.devices.end(),
                               [&](const DeviceProbe& p) { return p.path == node; });
  ASSERT_NE(it, scan.devices.end()) << node << " not listed";
  ASSERT_EQ(it->status, ProbeStatus::ok) << it->message;
  ASSERT_TRUE(it->info);
  EXPECT_EQ(it->info->name, kTouchscreen.name);
  EXPECT_EQ(it->info->kind, TouchDeviceKind::touchscreen);
  EXPECT_EQ(it->info->slots, 10);
  EXPECT_EQ(it->info->x.maximum, 4000);
  EXPECT_TRUE(it->info->pressure);
}

TEST(UinputWholePath, FingersDownMoveUpAndUnplugMidGesture) {
  REQUIRE_UINPUT();
  VirtualDevice device(kTouchscreen);
  if (!device.ok()) GTEST_SKIP() << "libevdev_uinput_create_from_device: " << std::strerror(device.error());
  const std::string node = device.node();
  if (node.empty()) GTEST_SKIP() << "no /dev/input node appeared for the virtual device (no devtmpfs/udev)";

  // A finger is already down when the reader starts: its first frame
  // comes from libevdev's initial state.
  TouchScript s;
  s.down(0, 1000, 500, 51).frame();
  device.write(s.take());
  TouchReader reader(node);
  const ReaderStatus started = reader.start();
  ASSERT_EQ(started.state, ReaderState::running) << started.message;
  EXPECT_EQ(reader.device().name, kTouchscreen.name);

  s.move(0, 2000, 500).down(1, 3000, 1500, 102).frame().up(0).frame();
  device.write(s.take());
  auto frames = collect(reader, 3);
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_TRUE(frames[0].resynced);
  EXPECT_EQ(frames[0].contacts, std::vector<TouchContact>({contact(
                                    1, 0, 100, TouchPhase::down, 0.25, 0.25, 1000, 500, 0.2)}));
  EXPECT_EQ(frames[1].contacts,
            std::vector<TouchContact>(
                {contact(1, 0, 100, TouchPhase::move, 0.5, 0.25, 2000, 500, 0.2),
                 contact(2, 1, 101, TouchPhase::down, 0.75, 0.75, 3000, 1500, 0.4)}));
  EXPECT_EQ(frames[2].contacts,
            std::vector<TouchContact>(
                {contact(1, 0, 100, TouchPhase::up, 0.5, 0.25, 2000, 500, 0.2),
                 contact(2, 1, 101, TouchPhase::stationary, 0.75, 0.75, 3000, 1500, 0.4)}));
  // Kernel times are CLOCK_MONOTONIC, like steady_clock on Linux.
  const auto now_us = std::chrono::duration_cast<std::chrono::microseconds>(
                          std::chrono::steady_clock::now().time_since_epoch())
                          .count();
  EXPECT_LE(frames[2].time_us, now_us);
  EXPECT_GT(frames[2].time_us, now_us - 5000000);

  // Unplugged with finger 2 still down.
  device.destroy();
  frames = collect(reader, 1);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_TRUE(frames[0].final);
  EXPECT_EQ(frames[0].contacts,
            std::vector<TouchContact>(
                {contact(2, 1, 101, TouchPhase::up, 0.75, 0.75, 3000, 1500, 0.4)}));
  const ReaderStatus st = reader.status();
  EXPECT_EQ(st.state, ReaderState::disconnected);
  EXPECT_NE(st.message.find("disconnected"), std::string::npos) << st.message;
}

// Overrun the kernel's client buffer so that it sends SYN_DROPPED, then let
// the source read: libevdev's sync brings the state machine to the
// device's last state.
TEST(UinputWholePath, SynDroppedIsResyncedThroughLibevdev) {
  REQUIRE_UINPUT();
  VirtualDevice device(kTouchscreen);
  if (!device.ok()) GTEST_SKIP() << "libevdev_uinput_create_from_device: " << std::strerror(device.error());
  const std::string node = device.node();
  if (node.empty()) GTEST_SKIP() << "no /dev/input node appeared for the virtual device (no devtmpfs/udev)";
  LibevdevSource::Opened opened = LibevdevSource::open(node);
  ASSERT_TRUE(opened.source) << opened.message;
  SlotStateMachine machine(opened.source->info());

  TouchScript s;
  s.down(0, 0, 0).down(1, 4000, 2000).frame();
  for (int i = 1; i <= 3000; ++i) s.move(0, i % 4000, (i * 7) % 2000).frame();
  s.up(1).frame();
  device.write(s.take());

  std::vector<SourceEvent> events;
  ASSERT_EQ(opened.source->read_available(events).outcome, ReadOutcome::ok);
  std::vector<TouchFrame> frames;
  for (const SourceEvent& e : events) {
    auto f = e.sync ? machine.feed_sync(e.event) : machine.feed(e.event);
    if (f) frames.push_back(std::move(*f));
  }
  EXPECT_GE(machine.stats().drops, 1u) << "the kernel buffer did not overflow";
  ASSERT_FALSE(frames.empty());
  EXPECT_TRUE(std::any_of(frames.begin(), frames.end(), [](const TouchFrame& f) { return f.resynced; }));
  // Whatever was lost, the end state is the device's: slot 0 at its last
  // position, slot 1 lifted.
  ASSERT_EQ(machine.live_contacts(), 1u);
  const TouchFrame& last = frames.back();
  const auto live = std::find_if(last.contacts.begin(), last.contacts.end(),
                                 [](const TouchContact& c) { return c.phase != TouchPhase::up; });
  ASSERT_NE(live, last.contacts.end());
  EXPECT_EQ(live->slot, 0);
  EXPECT_EQ(live->raw_x, 3000);
  EXPECT_EQ(live->raw_y, (3000 * 7) % 2000);
}

}  // namespace
}  // namespace depict::touch
