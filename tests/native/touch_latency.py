"""Latency from a touch event being written to its frame reaching Python.

Not a pytest module (no test_ prefix): a measurement for docs/performance.md.

    PYTHONPATH=build/python .venv/bin/python tests/native/touch_latency.py

A pipe stands for the device: each frame's struct input_event records are
stamped with time.monotonic() and written; the native reader thread reads,
runs the slot state machine and queues the frame; Python takes it with
poll_frames() (spinning, or blocking in wait_for_frames with the GIL
released) and computes time.monotonic() - frame.time. With a real device
the kernel stamps the events (CLOCK_MONOTONIC) and the same subtraction
gives the latency from the kernel to Python.

--timer-hz N polls instead on a fixed period, as a Blender timer would: the
latency then adds up to one period of waiting, which dominates.
"""
import argparse
import os
import statistics
import time

import depict_native as dn

touch = dn.touch
SCREEN = {"slots": 10, "x": (0, 4000), "y": (0, 2000), "pressure": (0, 255)}


def frame_events(step, t):
    ev = []
    for slot in (0, 1):
        ev += [(touch.EV_ABS, touch.ABS_MT_SLOT, slot, t),
               (touch.EV_ABS, touch.ABS_MT_POSITION_X, 100 * slot + step % 50, t),
               (touch.EV_ABS, touch.ABS_MT_POSITION_Y, 50 * slot + step % 50, t)]
    return ev + [(touch.EV_SYN, touch.SYN_REPORT, 0, t)]


def measure(frames, mode, timer_hz):
    r, w = os.pipe()
    reader = touch.TouchReader.from_fd(r, SCREEN)
    os.close(r)
    reader.start()
    t = time.monotonic()
    os.write(w, touch.encode_events(
        [(touch.EV_ABS, touch.ABS_MT_SLOT, 0, t), (touch.EV_ABS, touch.ABS_MT_TRACKING_ID, 1, t),
         (touch.EV_ABS, touch.ABS_MT_SLOT, 1, t), (touch.EV_ABS, touch.ABS_MT_TRACKING_ID, 2, t),
         (touch.EV_SYN, touch.SYN_REPORT, 0, t)]))
    reader.wait_for_frames(1.0)
    reader.poll_frames()
    latencies = []
    for step in range(frames):
        os.write(w, touch.encode_events(frame_events(step, time.monotonic())))
        got = []
        while not got:
            if mode == "wait":
                reader.wait_for_frames(1.0)
            elif mode == "timer":
                time.sleep(1.0 / timer_hz)
            got = reader.poll_frames()
        now = time.monotonic()
        latencies += [now - f.time for f in got]
    reader.stop()
    os.close(w)
    return latencies


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=5000)
    parser.add_argument("--timer-hz", type=float, default=0.0)
    args = parser.parse_args()
    modes = ["spin", "wait"] + (["timer"] if args.timer_hz > 0 else [])
    for mode in modes:
        n = args.frames if mode != "timer" else min(args.frames, 500)
        lat = sorted(x * 1e6 for x in measure(n, mode, args.timer_hz))
        p = lambda q: lat[min(len(lat) - 1, int(q * len(lat)))]  # noqa: E731
        label = mode if mode != "timer" else f"timer {args.timer_hz:g} Hz"
        print(f"{label:>14}: n={len(lat)}  median {statistics.median(lat):7.1f} us  "
              f"p99 {p(0.99):7.1f} us  max {lat[-1]:8.1f} us")


if __name__ == "__main__":
    main()
