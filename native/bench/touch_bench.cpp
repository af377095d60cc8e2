// Multi-touch latency (include/depict/touch): how long from an event being
// read (or written, for the end-to-end cases) to its touch frame being in
// the consumer's hands. The target is "well under one display frame"
// (16.7 ms at 60 Hz).
//
//   build/native/depict_bench --benchmark_filter=Touch
//
//   BM_TouchSlotStateMachine/<fingers>   feed one frame of <fingers> moving
//                                        contacts (no fd): the pure cost
//   BM_TouchReaderPipeLatency/<wait>     write one frame's records to a pipe ->
//                                        reader thread (poll, read, state
//                                        machine, queue) -> consumer; wait 0:
//                                        consumer spins on poll_frames(),
//                                        1: blocks in wait_for_frames()
//   BM_TouchReaderUinputLatency          the same through the kernel: uinput ->
//                                        evdev -> libevdev; skipped without a
//                                        writable /dev/uinput
//   BM_TouchLiveConstraints, BM_TouchSimilarity   the per-frame gesture maths
//
// Latency benchmarks use manual time (one iteration = one frame's trip) and
// report p50_us, p99_us and max_us counters over all iterations.
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <libevdev/libevdev-uinput.h>
#include <libevdev/libevdev.h>
#include <linux/input.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <ctime>
#include <vector>

#include "depict/touch/live_constraint_tracker.h"
#include "depict/touch/slot_state_machine.h"
#include "depict/touch/touch_reader.h"
#include "depict/touch/two_finger_similarity.h"
#include "touch/fake_devices.h"

namespace depict::touch {
namespace {

std::int64_t now_us() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
}

std::int64_t now_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

// One frame in which every finger moved: slot, x, y per finger, SYN_REPORT.
std::vector<InputEvent> move_frame(int fingers, int step, std::int64_t time_us) {
  std::vector<InputEvent> events;
  for (int i = 0; i < fingers; ++i) {
    events.push_back({time_us, EV_ABS, ABS_MT_SLOT, i});
    events.push_back({time_us, EV_ABS, ABS_MT_POSITION_X, 100 * i + step % 50});
    events.push_back({time_us, EV_ABS, ABS_MT_POSITION_Y, 50 * i + step % 50});
  }
  events.push_back({time_us, EV_SYN, SYN_REPORT, 0});
  return events;
}

std::vector<InputEvent> down_frame(int fingers, std::int64_t time_us) {
  std::vector<InputEvent> events;
  for (int i = 0; i < fingers; ++i) {
    events.push_back({time_us, EV_ABS, ABS_MT_SLOT, i});
    events.push_back({time_us, EV_ABS, ABS_MT_TRACKING_ID, 100 + i});
  }
  events.push_back({time_us, EV_SYN, SYN_REPORT, 0});
  return events;
}

void report_percentiles(benchmark::State& state, std::vector<double> samples_us) {
  if (samples_us.empty()) return;
  std::sort(samples_us.begin(), samples_us.end());
  auto at = [&](double q) {
    return samples_us[std::min(samples_us.size() - 1,
                               static_cast<std::size_t>(q * static_cast<double>(samples_us.size())))];
  };
  state.counters["p50_us"] = at(0.50);
  state.counters["p99_us"] = at(0.99);
  state.counters["max_us"] = samples_us.back();
}

void BM_TouchSlotStateMachine(benchmark::State& state) {
  const int fingers = static_cast<int>(state.range(0));
  SlotStateMachine machine(testing::info_of(testing::kTouchscreen));
  for (const InputEvent& e : down_frame(fingers, 0)) machine.feed(e);
  std::vector<std::vector<InputEvent>> frames;
  for (int step = 0; step < 64; ++step) frames.push_back(move_frame(fingers, step, step));
  std::size_t k = 0;
  for (auto _ : state) {
    std::optional<TouchFrame> out;
    for (const InputEvent& e : frames[k++ % frames.size()]) {
      if (auto f = machine.feed(e)) out = std::move(f);
    }
    benchmark::DoNotOptimize(out);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_TouchSlotStateMachine)->Arg(1)->Arg(2)->Arg(10);

// One frame's trip: the consumer gets it, latency = now - frame time
// (the frame carries the time stamped just before the write).
template <typename Write>
void measure_trips(benchmark::State& state, TouchReader& reader, bool block, Write&& write) {
  std::vector<double> samples;
  int step = 0;
  for (auto _ : state) {
    const std::int64_t t0 = now_ns();
    write(step++, t0 / 1000);
    std::vector<TouchFrame> got;
    while (got.empty()) {
      if (block) reader.wait_for_frames(std::chrono::milliseconds(100));
      got = reader.poll_frames();
      if (reader.status().state != ReaderState::running) break;
    }
    const std::int64_t t1 = now_ns();
    if (got.empty()) {
      state.SkipWithError("the reader stopped");
      break;
    }
    state.SetIterationTime(static_cast<double>(t1 - t0) * 1e-9);
    samples.push_back(static_cast<double>(now_us() - got.back().time_us));
  }
  report_percentiles(state, std::move(samples));
}

void BM_TouchReaderPipeLatency(benchmark::State& state) {
  const bool block = state.range(0) != 0;
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) {
    state.SkipWithError("pipe2 failed");
    return;
  }
  TouchReader reader(std::make_unique<RawEventSource>(fds[0]),
                     testing::info_of(testing::kTouchscreen));
  ::close(fds[0]);
  reader.start();
  const auto down = encode_kernel_events(down_frame(2, now_us()));
  if (::write(fds[1], down.data(), down.size()) != static_cast<ssize_t>(down.size())) {
    state.SkipWithError("write failed");
  }
  while (reader.poll_frames().empty()) reader.wait_for_frames(std::chrono::milliseconds(10));
  measure_trips(state, reader, block, [&](int step, std::int64_t t_us) {
    const auto bytes = encode_kernel_events(move_frame(2, step, t_us));
    [[maybe_unused]] const ssize_t n = ::write(fds[1], bytes.data(), bytes.size());
  });
  reader.stop();
  ::close(fds[1]);
  state.SetLabel(block ? "wait_for_frames" : "spin poll_frames");
}
BENCHMARK(BM_TouchReaderPipeLatency)->Arg(0)->Arg(1)->UseManualTime()->Iterations(20000);

void BM_TouchReaderUinputLatency(benchmark::State& state) {
  if (::access("/dev/uinput", W_OK) != 0) {
    state.SkipWithError("no writable /dev/uinput (modprobe uinput; not available in containers)");
    return;
  }
  testing::LibevdevPtr dev = testing::make_libevdev(testing::kTouchscreen);
  libevdev_uinput* ui = nullptr;
  if (libevdev_uinput_create_from_device(dev.get(), LIBEVDEV_UINPUT_OPEN_MANAGED, &ui) != 0) {
    state.SkipWithError("libevdev_uinput_create_from_device failed");
    return;
  }
  const char* node = libevdev_uinput_get_devnode(ui);
  for (int i = 0; node != nullptr && i < 300 && ::access(node, R_OK) != 0; ++i) ::usleep(10000);
  TouchReader reader(node != nullptr ? node : "");
  if (reader.start().state != ReaderState::running) {
    libevdev_uinput_destroy(ui);
    state.SkipWithError("cannot read the virtual device");
    return;
  }
  for (const InputEvent& e : down_frame(2, 0)) libevdev_uinput_write_event(ui, e.type, e.code, e.value);
  while (reader.poll_frames().empty()) reader.wait_for_frames(std::chrono::milliseconds(10));
  measure_trips(state, reader, false, [&](int step, std::int64_t) {
    for (const InputEvent& e : move_frame(2, step, 0)) {
      libevdev_uinput_write_event(ui, e.type, e.code, e.value);
    }
  });
  reader.stop();
  libevdev_uinput_destroy(ui);
}
BENCHMARK(BM_TouchReaderUinputLatency)->UseManualTime()->Iterations(20000);

void BM_TouchLiveConstraints(benchmark::State& state) {
  SlotStateMachine machine(testing::info_of(testing::kTouchscreen));
  for (const InputEvent& e : down_frame(10, 0)) machine.feed(e);
  std::vector<TouchFrame> frames;
  for (int step = 0; step < 64; ++step) {
    for (const InputEvent& e : move_frame(10, step, step)) {
      if (auto f = machine.feed(e)) frames.push_back(std::move(*f));
    }
  }
  LiveConstraintTracker tracker;
  std::size_t k = 0;
  for (auto _ : state) benchmark::DoNotOptimize(tracker.apply(frames[k++ % frames.size()]));
}
BENCHMARK(BM_TouchLiveConstraints);

void BM_TouchSimilarity(benchmark::State& state) {
  Point2 q1{3.0, 4.0};
  for (auto _ : state) {
    q1.x += 1e-9;
    benchmark::DoNotOptimize(similarity_from_two_fingers({0, 0}, {1, 0}, {0.5, 0.5}, q1));
  }
}
BENCHMARK(BM_TouchSimilarity);

}  // namespace
}  // namespace depict::touch
