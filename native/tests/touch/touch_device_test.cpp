// Tests for include/depict/touch/touch_device.h: device descriptions from
// the fake-device tables, and scanning a directory of event nodes.
#include "depict/touch/touch_device.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <string>

#include "touch/fake_devices.h"

namespace depict::touch {
namespace {

using testing::info_of;
using testing::kMouse;
using testing::kPressurelessScreen;
using testing::kSingleTouchScreen;
using testing::kTouchpad;
using testing::kTouchscreen;
using testing::make_libevdev;

TEST(TouchDevice, DescribesATouchscreen) {
  const auto info = describe_device(make_libevdev(kTouchscreen).get(), "/dev/input/event7");
  ASSERT_TRUE(info);
  EXPECT_EQ(info->path, "/dev/input/event7");
  EXPECT_EQ(info->name, "Depict fake touchscreen");
  EXPECT_EQ(info->bustype, BUS_USB);
  EXPECT_EQ(info->vendor, 0x1d6b);
  EXPECT_EQ(info->product, 0x0104);
  EXPECT_EQ(info->kind, TouchDeviceKind::touchscreen);
  EXPECT_FALSE(info->buttonpad);
  EXPECT_EQ(info->slots, 10);
  EXPECT_EQ(info->x.minimum, 0);
  EXPECT_EQ(info->x.maximum, 4000);
  EXPECT_EQ(info->x.resolution, 20);
  EXPECT_EQ(info->y.maximum, 2000);
  EXPECT_EQ(info->x.length_mm(), 200.0);
  EXPECT_EQ(info->y.length_mm(), 100.0);
  ASSERT_TRUE(info->pressure);
  EXPECT_EQ(info->pressure->maximum, 255);
  EXPECT_FALSE(info->touch_major);
}

TEST(TouchDevice, DescribesATouchpad) {
  const TouchDeviceInfo info = info_of(kTouchpad);
  EXPECT_EQ(info.kind, TouchDeviceKind::touchpad);
  EXPECT_TRUE(info.buttonpad);
  EXPECT_EQ(info.slots, 5);
  EXPECT_EQ(info.x.minimum, -2000);
  EXPECT_EQ(info.x.fuzz, 8);
  EXPECT_EQ(info.x.length_mm(), 100.0);
  EXPECT_FALSE(info.pressure);
  ASSERT_TRUE(info.touch_major);
  EXPECT_EQ(info.touch_major->maximum, 255);
}

TEST(TouchDevice, UnknownResolutionHasNoLength) {
  const TouchDeviceInfo info = info_of(kPressurelessScreen);
  EXPECT_FALSE(info.x.length_mm());
  EXPECT_FALSE(info.pressure);
  EXPECT_FALSE(info.touch_major);
  EXPECT_EQ(info.slots, 2);
}

TEST(TouchDevice, SingleTouchAndMiceAreNotMultitouch) {
  EXPECT_FALSE(is_multitouch(make_libevdev(kSingleTouchScreen).get()));
  EXPECT_FALSE(describe_device(make_libevdev(kSingleTouchScreen).get()));
  EXPECT_FALSE(describe_device(make_libevdev(kMouse).get()));
  EXPECT_FALSE(describe_device(nullptr));
}

TEST(TouchDevice, AxisNormalizeClampsAndHandlesEmptyRanges) {
  const AxisInfo axis{-100, 300, 0, 0, 0};
  EXPECT_EQ(axis.normalize(-100), 0.0);
  EXPECT_EQ(axis.normalize(0), 0.25);
  EXPECT_EQ(axis.normalize(300), 1.0);
  EXPECT_EQ(axis.normalize(-500), 0.0);
  EXPECT_EQ(axis.normalize(900), 1.0);
  EXPECT_EQ((AxisInfo{5, 5, 0, 0, 0}.normalize(5)), 0.0);
}

TEST(TouchDevice, PermissionMessageSaysHowToFixIt) {
  const std::string m = open_error_message("/dev/input/event3", EACCES);
  EXPECT_NE(m.find("Permission denied"), std::string::npos) << m;
  EXPECT_NE(m.find("/dev/input/event3"), std::string::npos) << m;
  EXPECT_NE(m.find("usermod -aG input"), std::string::npos) << m;
  EXPECT_NE(m.find("log out"), std::string::npos) << m;
  EXPECT_NE(open_error_message("/x", ENOENT).find("unplugged"), std::string::npos);
}

class ScanDirectory : public ::testing::Test {
 protected:
  void SetUp() override {
    char pattern[] = "/tmp/depict_touch_scan_XXXXXX";
    ASSERT_NE(::mkdtemp(pattern), nullptr);
    dir_ = pattern;
  }
  void TearDown() override {
    for (const std::string& p : created_) ::unlink(p.c_str());
    ::rmdir(dir_.c_str());
  }
  std::string file(const std::string& name) {
    const std::string path = dir_ + "/" + name;
    std::ofstream(path) << "not an input device";
    created_.push_back(path);
    return path;
  }
  std::string symlink_loop(const std::string& name) {
    const std::string path = dir_ + "/" + name;
    EXPECT_EQ(::symlink(path.c_str(), path.c_str()), 0);
    created_.push_back(path);
    return path;
  }
  std::string dir_;
  std::vector<std::string> created_;
};

TEST_F(ScanDirectory, MissingDirectorySaysSo) {
  const DeviceScan scan = scan_touch_devices(dir_ + "/nonexistent");
  EXPECT_TRUE(scan.devices.empty());
  EXPECT_NE(scan.message.find("nonexistent"), std::string::npos) << scan.message;
}

TEST_F(ScanDirectory, FilesThatAreNotEvdevNodesAreLeftOut) {
  file("event0");
  file("event12");
  file("mouse0");
  const DeviceScan scan = scan_touch_devices(dir_);
  EXPECT_TRUE(scan.devices.empty());
  EXPECT_NE(scan.message.find("No multi-touch device"), std::string::npos) << scan.message;
}

TEST_F(ScanDirectory, UnopenableNodesAreListedInEventOrder) {
  // A symlink loop fails to open with ELOOP, even for root.
  const std::string ten = symlink_loop("event10");
  const std::string two = symlink_loop("event2");
  symlink_loop("js0");
  const DeviceScan scan = scan_touch_devices(dir_);
  ASSERT_EQ(scan.devices.size(), 2u);
  EXPECT_EQ(scan.devices[0].path, two);
  EXPECT_EQ(scan.devices[1].path, ten);
  for (const DeviceProbe& p : scan.devices) {
    EXPECT_EQ(p.status, ProbeStatus::error);
    EXPECT_EQ(p.error_code, ELOOP);
    EXPECT_FALSE(p.info);
  }
  EXPECT_EQ(scan.message, scan.devices[0].message);
}

TEST_F(ScanDirectory, UnreadableNodeIsPermissionDeniedWithTheFix) {
  if (::geteuid() == 0) GTEST_SKIP() << "running as root: file permissions do not deny root";
  const std::string path = file("event4");
  ASSERT_EQ(::chmod(path.c_str(), 0), 0);
  const DeviceScan scan = scan_touch_devices(dir_);
  ASSERT_EQ(scan.devices.size(), 1u);
  EXPECT_EQ(scan.devices[0].status, ProbeStatus::permission_denied);
  EXPECT_EQ(scan.devices[0].error_code, EACCES);
  EXPECT_NE(scan.message.find("usermod -aG"), std::string::npos) << scan.message;
}

}  // namespace
}  // namespace depict::touch
