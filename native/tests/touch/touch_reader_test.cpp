// Tests for include/depict/touch/touch_reader.h and the raw event source:
// the reader thread on a pipe carrying struct input_event records, so the
// whole thread / queue / shutdown path runs without /dev/uinput.
#include "depict/touch/touch_reader.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <linux/input.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <fstream>
#include <thread>

#include "touch/fake_devices.h"
#include "touch/touch_script.h"

namespace depict::touch {
namespace {

using namespace std::chrono_literals;
using testing::contact;
using testing::frame;
using testing::info_of;
using testing::kTouchscreen;
using testing::TouchScript;

constexpr TouchPhase kDown = TouchPhase::down;
constexpr TouchPhase kMove = TouchPhase::move;
constexpr TouchPhase kUp = TouchPhase::up;

class PipeReader : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(::pipe2(fds_, O_CLOEXEC), 0);
    reader_ = std::make_unique<TouchReader>(std::make_unique<RawEventSource>(fds_[0]),
                                            info_of(kTouchscreen), capacity());
    ::close(fds_[0]);  // the source holds its own duplicate
    fds_[0] = -1;
  }
  void TearDown() override {
    reader_.reset();
    close_writer();
  }
  virtual std::size_t capacity() const { return TouchReader::kDefaultQueueCapacity; }

  void write_bytes(const std::vector<unsigned char>& bytes) {
    ASSERT_EQ(::write(fds_[1], bytes.data(), bytes.size()), static_cast<ssize_t>(bytes.size()));
  }
  void write_events(const std::vector<InputEvent>& events) { write_bytes(encode_kernel_events(events)); }
  void close_writer() {
    if (fds_[1] >= 0) ::close(fds_[1]);
    fds_[1] = -1;
  }
  // Polls until n frames arrived (or 5 s passed).
  std::vector<TouchFrame> collect(std::size_t n) {
    std::vector<TouchFrame> all;
    const auto deadline = std::chrono::steady_clock::now() + 5s;
    while (all.size() < n && std::chrono::steady_clock::now() < deadline) {
      reader_->wait_for_frames(50ms);
      for (TouchFrame& f : reader_->poll_frames()) all.push_back(std::move(f));
    }
    return all;
  }

  int fds_[2] = {-1, -1};
  std::unique_ptr<TouchReader> reader_;
};

TEST_F(PipeReader, FramesReachTheQueueInOrder) {
  EXPECT_EQ(reader_->status().state, ReaderState::idle);
  EXPECT_TRUE(reader_->poll_frames().empty());
  ASSERT_EQ(reader_->start().state, ReaderState::running);
  TouchScript s;
  s.down(0, 1000, 500, 51).frame().move(0, 2000, 500).frame().up(0).frame();
  write_events(s.events());
  const std::vector<TouchFrame> expected = {
      frame(TouchScript::kStartUs, 0, {contact(1, 0, 100, kDown, 0.25, 0.25, 1000, 500, 0.2)}),
      frame(TouchScript::kStartUs + 8000, 1,
            {contact(1, 0, 100, kMove, 0.5, 0.25, 2000, 500, 0.2)}),
      frame(TouchScript::kStartUs + 16000, 2,
            {contact(1, 0, 100, kUp, 0.5, 0.25, 2000, 500, 0.2)}),
  };
  EXPECT_EQ(collect(3), expected);
  const ReaderStatus st = reader_->status();
  EXPECT_EQ(st.state, ReaderState::running);
  EXPECT_EQ(st.events_read, s.events().size());
  EXPECT_EQ(st.frames_published, 3u);
  EXPECT_EQ(st.frames_dropped, 0u);
}

TEST_F(PipeReader, RecordsSplitAcrossWritesAreReassembled) {
  ASSERT_EQ(reader_->start().state, ReaderState::running);
  TouchScript s;
  s.down(0, 1000, 500).frame();
  const std::vector<unsigned char> bytes = encode_kernel_events(s.events());
  const std::size_t cut = sizeof(input_event) + 5;
  write_bytes({bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(cut)});
  std::this_thread::sleep_for(20ms);
  EXPECT_TRUE(reader_->poll_frames().empty());
  write_bytes({bytes.begin() + static_cast<std::ptrdiff_t>(cut), bytes.end()});
  const auto frames = collect(1);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].contacts,
            std::vector<TouchContact>({contact(1, 0, 100, kDown, 0.25, 0.25, 1000, 500, 0.0)}));
}

TEST_F(PipeReader, StopIsPromptAndLiftsFingersStillDown) {
  ASSERT_EQ(reader_->start().state, ReaderState::running);
  TouchScript s;
  s.down(0, 1000, 500).down(1, 3000, 1500).frame();
  write_events(s.events());
  ASSERT_EQ(collect(1).size(), 1u);
  const auto before = std::chrono::steady_clock::now();
  reader_->stop();
  const auto took = std::chrono::steady_clock::now() - before;
  EXPECT_LT(took, 200ms);
  const ReaderStatus st = reader_->status();
  EXPECT_EQ(st.state, ReaderState::stopped);
  const auto frames = reader_->poll_frames();
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_TRUE(frames[0].final);
  EXPECT_EQ(frames[0].contacts,
            std::vector<TouchContact>({contact(1, 0, 100, kUp, 0.25, 0.25, 1000, 500, 0.0),
                                       contact(2, 1, 101, kUp, 0.75, 0.75, 3000, 1500, 0.0)}));
  reader_->stop();  // idempotent
  EXPECT_EQ(reader_->start().state, ReaderState::stopped);  // one run per reader
}

// The pipe's writer going away stands for the device being unplugged
// mid-gesture: a final frame lifts every finger, the status says why.
TEST_F(PipeReader, EndOfStreamMidGestureIsADisconnection) {
  ASSERT_EQ(reader_->start().state, ReaderState::running);
  TouchScript s;
  s.down(0, 1000, 500).frame().move(0, 1200, 500);  // the last frame is cut short
  write_events(s.events());
  close_writer();
  const auto frames = collect(2);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_FALSE(frames[0].final);
  EXPECT_TRUE(frames[1].final);
  EXPECT_EQ(frames[1].contacts,
            std::vector<TouchContact>({contact(1, 0, 100, kUp, 0.3, 0.25, 1200, 500, 0.0)}));
  const ReaderStatus st = reader_->status();
  EXPECT_EQ(st.state, ReaderState::disconnected);
  EXPECT_NE(st.message.find("disconnected"), std::string::npos) << st.message;
  EXPECT_FALSE(reader_->wait_for_frames(1s));  // returns at once: the reader ended
}

TEST_F(PipeReader, SynDroppedInTheStreamIsCounted) {
  ASSERT_EQ(reader_->start().state, ReaderState::running);
  TouchScript s;
  s.down(0, 1000, 500).frame().raw(EV_SYN, SYN_DROPPED, 0).move(0, 3000, 500).frame()
   .move(0, 2000, 500).frame();
  write_events(s.events());
  const auto frames = collect(2);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[1].contacts,
            std::vector<TouchContact>({contact(1, 0, 100, kMove, 0.5, 0.25, 2000, 500, 0.0)}));
  EXPECT_EQ(reader_->status().syn_dropped, 1u);
}

class SmallQueueReader : public PipeReader {
 protected:
  std::size_t capacity() const override { return 2; }
};

TEST_F(SmallQueueReader, FullQueueDropsTheOldestFrames) {
  ASSERT_EQ(reader_->start().state, ReaderState::running);
  TouchScript s;
  s.down(0, 0, 0).frame();
  for (int i = 1; i <= 4; ++i) s.move(0, 100 * i, 0).frame();
  write_events(s.events());
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while (reader_->status().frames_published < 5 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(1ms);
  }
  const auto frames = reader_->poll_frames();
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0].sequence, 3u);
  EXPECT_EQ(frames[1].sequence, 4u);
  EXPECT_EQ(reader_->status().frames_dropped, 3u);
}

TEST(TouchReader, MissingNodeIsNotFound) {
  TouchReader reader("/nonexistent/event0");
  const ReaderStatus st = reader.start();
  EXPECT_EQ(st.state, ReaderState::not_found);
  EXPECT_EQ(st.error_code, ENOENT);
  EXPECT_FALSE(st.message.empty());
  EXPECT_TRUE(reader.poll_frames().empty());
}

TEST(TouchReader, FileThatIsNotAnInputDeviceIsAnError) {
  char path[] = "/tmp/depict_touch_not_evdev_XXXXXX";
  const int fd = ::mkstemp(path);
  ASSERT_GE(fd, 0);
  ::close(fd);
  TouchReader reader(path);
  const ReaderStatus st = reader.start();
  EXPECT_EQ(st.state, ReaderState::error);
  EXPECT_NE(st.message.find("not an evdev input device"), std::string::npos) << st.message;
  ::unlink(path);
}

// encode_kernel_events is the inverse of reading: every field, times before
// the origin included (seconds rounded down, microseconds in [0, 1e6)).
TEST(EncodeKernelEvents, RawEventSourceReadsBackWhatWasEncoded) {
  const std::vector<InputEvent> events = {
      {0, EV_ABS, ABS_MT_SLOT, 1},
      {1'500'000, EV_ABS, ABS_MT_POSITION_X, -7},
      {-1, EV_KEY, BTN_TOUCH, 1},
      {-2'000'001, EV_SYN, SYN_REPORT, 0},
  };
  const std::vector<unsigned char> bytes = encode_kernel_events(events);
  ASSERT_EQ(bytes.size(), events.size() * sizeof(input_event));
  input_event last{};
  std::memcpy(&last, bytes.data() + 3 * sizeof last, sizeof last);
  EXPECT_EQ(last.input_event_sec, -3);
  EXPECT_EQ(last.input_event_usec, 999'999);

  int fds[2];
  ASSERT_EQ(::pipe2(fds, O_CLOEXEC), 0);
  ASSERT_EQ(::write(fds[1], bytes.data(), bytes.size()), static_cast<ssize_t>(bytes.size()));
  RawEventSource source(fds[0]);
  std::vector<SourceEvent> read;
  EXPECT_EQ(source.read_available(read).outcome, ReadOutcome::ok);
  ::close(fds[0]);
  ::close(fds[1]);
  ASSERT_EQ(read.size(), events.size());
  for (std::size_t i = 0; i < events.size(); ++i) {
    EXPECT_EQ(read[i].event.time_us, events[i].time_us) << i;
    EXPECT_EQ(read[i].event.type, events[i].type) << i;
    EXPECT_EQ(read[i].event.code, events[i].code) << i;
    EXPECT_EQ(read[i].event.value, events[i].value) << i;
  }
}

}  // namespace
}  // namespace depict::touch
