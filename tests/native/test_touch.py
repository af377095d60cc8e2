"""Tests of the depict_native.touch bindings (native/python/bind_touch.cpp).

Run by CTest as ``python.bindings`` with PYTHONPATH=build/python. Event
streams are written as (type, code, value, time_s) tuples; the reader tests
send them through a pipe as struct input_event records (encode_events), so
they need no /dev/uinput. The native GoogleTests cover the uinput path.
"""
import math
import os
import threading
import time

import pytest

import depict_native as dn

touch = dn.touch

# A 200 x 100 mm touchscreen with pressure (the table kTouchscreen of
# native/tests/touch/fake_devices.h).
SCREEN = {
    "slots": 10,
    "x": {"min": 0, "max": 4000, "resolution": 20},
    "y": {"min": 0, "max": 2000, "resolution": 20},
    "pressure": {"min": 0, "max": 255},
}
# No pressure, axes given as (min, max) pairs.
PRESSURELESS = {"slots": 2, "x": (0, 1000), "y": (0, 1000)}


class Script:
    """Fingers down / move / up as protocol-B events, litest style: only
    changed values are sent, a slot is selected only when needed."""

    def __init__(self, start=1.0, period=0.008, first_tracking_id=100):
        self.events = []
        self.now = start
        self.period = period
        self.next_id = first_tracking_id
        self.slots = {}
        self.current = 0

    def _mt(self, slot, code, value):
        values = self.slots.setdefault(slot, {})
        if values.get(code) == value:
            return
        values[code] = value
        if slot != self.current:
            self.events.append((touch.EV_ABS, touch.ABS_MT_SLOT, slot, self.now))
            self.current = slot
        self.events.append((touch.EV_ABS, code, value, self.now))

    def down(self, slot, x, y, pressure=None):
        self._mt(slot, touch.ABS_MT_TRACKING_ID, self.next_id)
        self.next_id += 1
        return self.move(slot, x, y, pressure)

    def move(self, slot, x, y, pressure=None):
        self._mt(slot, touch.ABS_MT_POSITION_X, x)
        self._mt(slot, touch.ABS_MT_POSITION_Y, y)
        if pressure is not None:
            self._mt(slot, touch.ABS_MT_PRESSURE, pressure)
        return self

    def up(self, slot):
        self._mt(slot, touch.ABS_MT_TRACKING_ID, -1)
        return self

    def frame(self):
        self.events.append((touch.EV_SYN, touch.SYN_REPORT, 0, self.now))
        self.now += self.period
        return self

    def take(self):
        out, self.events = self.events, []
        return out


def summary(frame):
    """(sequence, [(id, phase, x, y, pressure)]) for exact comparisons."""
    return frame.sequence, [(c.id, c.phase, c.x, c.y, c.pressure) for c in frame.contacts]


# --- device listing -------------------------------------------------------------

def test_missing_input_directory_gives_no_devices_and_says_why(tmp_path):
    missing = str(tmp_path / "nope")
    assert touch.list_devices(missing) == []
    scan = touch.scan_devices(missing)
    assert scan["devices"] == []
    assert "cannot list" in scan["message"] and missing in scan["message"]


def test_unopenable_nodes_are_listed_in_event_order(tmp_path):
    for name in ("event10", "event2", "mouse0"):
        path = tmp_path / name
        os.symlink(path, path)  # a loop: open() fails with ELOOP, even for root
    devices = touch.list_devices(str(tmp_path))
    assert [os.path.basename(d["path"]) for d in devices] == ["event2", "event10"]
    for d in devices:
        assert d["status"] == "error"
        assert d["error_code"] > 0 and d["message"]
        assert "name" not in d


def test_non_evdev_files_are_left_out(tmp_path):
    (tmp_path / "event0").write_text("not a device")
    scan = touch.scan_devices(str(tmp_path))
    assert scan["devices"] == []
    assert "No multi-touch device" in scan["message"]


# --- slot state machine ---------------------------------------------------------

def test_down_move_up_frames_are_exact():
    m = touch.SlotStateMachine(SCREEN)
    s = Script()
    s.down(0, 1000, 500, 51).down(1, 3000, 1500, 102).frame()
    s.move(1, 3000, 1000).frame().up(0).frame().up(1).frame()
    frames = m.feed_events(s.take())
    assert [summary(f) for f in frames] == [
        (0, [(1, "down", 0.25, 0.25, 0.2), (2, "down", 0.75, 0.75, 0.4)]),
        (1, [(1, "stationary", 0.25, 0.25, 0.2), (2, "move", 0.75, 0.5, 0.4)]),
        (2, [(1, "up", 0.25, 0.25, 0.2), (2, "stationary", 0.75, 0.5, 0.4)]),
        (3, [(2, "up", 0.75, 0.5, 0.4)]),
    ]
    assert frames[0].time == pytest.approx(1.0) and frames[0].time_us == 1_000_000
    assert frames[3].contacts[0].tracking_id == 101
    assert frames[0].to_dict()["contacts"][1]["raw_x"] == 3000
    assert m.live_contacts == 0 and m.slots == 10


def test_feed_one_event_at_a_time():
    m = touch.SlotStateMachine(SCREEN)
    assert m.feed(touch.EV_ABS, touch.ABS_MT_TRACKING_ID, 5, 2.0) is None
    assert m.feed(touch.EV_ABS, touch.ABS_MT_POSITION_X, 2000, 2.0) is None
    f = m.feed(touch.EV_SYN, touch.SYN_REPORT, 0, 2.0)
    assert summary(f) == (0, [(1, "down", 0.5, 0.0, 0.0)])


def test_slot_reuse_keeps_values_the_kernel_did_not_resend():
    m = touch.SlotStateMachine(SCREEN)
    s = Script()
    s.down(0, 1000, 500).frame().up(0).frame()
    m.feed_events(s.take())
    s.down(0, 1000, 1500).frame()  # same x: not sent
    events = s.take()
    assert all(code != touch.ABS_MT_POSITION_X for _, code, _, _ in events)
    [f] = m.feed_events(events)
    assert summary(f) == (2, [(2, "down", 0.25, 0.75, 0.0)])


def test_missing_pressure_axis_gives_none():
    m = touch.SlotStateMachine(PRESSURELESS)
    s = Script()
    s.down(0, 250, 750).frame()
    [f] = m.feed_events(s.take())
    assert summary(f) == (0, [(1, "down", 0.25, 0.75, None)])
    assert f.contacts[0].touch_major is None


def test_syn_dropped_then_libevdev_resync():
    m = touch.SlotStateMachine(SCREEN)
    s = Script()
    s.down(0, 1000, 500).down(1, 3000, 1500).frame()
    m.feed_events(s.take())
    ev, syn = touch.EV_ABS, touch.EV_SYN
    assert m.feed_events([(syn, touch.SYN_DROPPED, 0, 1.5)]) == []
    assert m.discarding
    first = m.feed_events([(ev, touch.ABS_MT_SLOT, 0), (ev, touch.ABS_MT_TRACKING_ID, -1),
                           (syn, touch.SYN_REPORT, 0)], sync=True)
    second = m.feed_events([(ev, touch.ABS_MT_SLOT, 0), (ev, touch.ABS_MT_TRACKING_ID, 7),
                            (ev, touch.ABS_MT_POSITION_X, 400), (syn, touch.SYN_REPORT, 0)],
                           sync=True)
    assert [summary(f) for f in first + second] == [
        (1, [(1, "up", 0.25, 0.25, 0.0), (2, "stationary", 0.75, 0.75, 0.0)]),
        (2, [(3, "down", 0.1, 0.25, 0.0), (2, "stationary", 0.75, 0.75, 0.0)]),
    ]
    assert all(f.resynced for f in first + second)
    assert m.stats["drops"] == 1


def test_lift_all_is_a_final_frame():
    m = touch.SlotStateMachine(SCREEN)
    s = Script()
    s.down(0, 1000, 500).frame()
    m.feed_events(s.take())
    f = m.lift_all(3.0)
    assert f.final and summary(f) == (1, [(1, "up", 0.25, 0.25, 0.0)])


@pytest.mark.parametrize("device, message", [
    ({"x": (0, 1), "y": (0, 1)}, "missing 'slots'"),
    ({"slots": 2, "y": (0, 1)}, "missing axis 'x'"),
    ({"slots": 2, "x": {"max": 5}, "y": (0, 1)}, "axis 'x': missing 'min'"),
    ({"slots": 2, "x": "wide", "y": (0, 1)}, "axis 'x' must be a dict"),
    ({"slots": "two", "x": (0, 1), "y": (0, 1)}, "'slots' must be an int"),
])
def test_bad_device_dicts_raise_value_error(device, message):
    with pytest.raises(ValueError, match=message):
        touch.SlotStateMachine(device)


def test_empty_ranges_are_refused():
    with pytest.raises(ValueError, match="empty position range"):
        touch.SlotStateMachine({"slots": 2, "x": (0, 0), "y": (0, 1)})
    with pytest.raises(ValueError, match="at least one slot"):
        touch.SlotStateMachine({"slots": 0, "x": (0, 1), "y": (0, 1)})


def test_bad_events_raise_value_error():
    m = touch.SlotStateMachine(SCREEN)
    with pytest.raises(ValueError, match="an event is"):
        m.feed_events([(touch.EV_SYN, touch.SYN_REPORT)])


# --- reader thread on a pipe ----------------------------------------------------

@pytest.fixture
def pipe_reader():
    r, w = os.pipe()
    reader = touch.TouchReader.from_fd(r, SCREEN)
    os.close(r)  # the reader keeps its own duplicate
    state = {"w": w}

    def write(events):
        os.write(state["w"], touch.encode_events(events))

    def close():
        if state["w"] is not None:
            os.close(state["w"])
            state["w"] = None

    yield reader, write, close
    reader.stop()
    close()


def collect(reader, n, timeout=5.0):
    frames, deadline = [], time.monotonic() + timeout
    while len(frames) < n and time.monotonic() < deadline:
        reader.wait_for_frames(0.05)
        frames += reader.poll_frames()
    return frames


def test_encode_events_packs_input_event_records():
    data = touch.encode_events([(touch.EV_SYN, touch.SYN_REPORT, 0, 1.5), (1, 2, 3)])
    assert len(data) == 2 * touch.INPUT_EVENT_SIZE


def test_reader_publishes_frames_and_lifts_fingers_on_disconnect(pipe_reader):
    reader, write, close = pipe_reader
    assert reader.status()["state"] == "idle"
    assert reader.start()["state"] == "running"
    assert reader.poll_frames() == []  # nothing yet, and no blocking
    s = Script()
    s.down(0, 1000, 500, 51).frame().move(0, 2000, 500).frame()
    write(s.take())
    frames = collect(reader, 2)
    assert [summary(f) for f in frames] == [
        (0, [(1, "down", 0.25, 0.25, 0.2)]),
        (1, [(1, "move", 0.5, 0.25, 0.2)]),
    ]
    close()  # the device goes away mid-gesture
    [last] = collect(reader, 1)
    assert last.final and summary(last) == (2, [(1, "up", 0.5, 0.25, 0.2)])
    status = reader.status()
    assert status["state"] == "disconnected"
    assert "disconnected" in status["message"]
    assert status["frames_published"] == 3


def test_stop_is_prompt_and_final(pipe_reader):
    reader, write, _ = pipe_reader
    with reader:
        s = Script()
        s.down(0, 1000, 500).frame()
        write(s.take())
        assert len(collect(reader, 1)) == 1
        t0 = time.monotonic()
    assert time.monotonic() - t0 < 0.2
    assert reader.status()["state"] == "stopped"
    [last] = reader.poll_frames()
    assert last.final and last.contacts[0].phase == "up"


def test_wait_for_frames_releases_the_gil(pipe_reader):
    reader, write, _ = pipe_reader
    reader.start()
    s = Script()
    s.down(0, 1000, 500).frame()
    writer = threading.Timer(0.05, write, args=(s.take(),))  # Python runs while we wait
    writer.start()
    assert reader.wait_for_frames(5.0)
    writer.join()
    assert len(reader.poll_frames()) == 1


def test_reader_on_a_missing_node_is_not_found():
    reader = touch.TouchReader("/nonexistent/event0")
    status = reader.start()
    assert status["state"] == "not_found"
    assert status["message"]
    assert reader.poll_frames() == []
    reader.stop()


# --- gestures -------------------------------------------------------------------

def test_similarity_keeps_texture_points_under_the_fingers():
    placement = touch.Similarity2D.from_parts(1.3, 0.4, 0.2, -0.1)  # texture -> screen
    p0, p1, q0, q1 = (0.2, 0.3), (1.1, 0.8), (0.5, 0.1), (0.9, 1.4)
    s = touch.similarity_from_two_fingers(p0, p1, q0, q1)
    moved = placement.then(s)
    for p, q in ((p0, q0), (p1, q1)):
        u = placement.inverse().apply(p)
        x, y = moved.apply(u)
        assert abs(x - q[0]) < 1e-12 and abs(y - q[1]) < 1e-12
    assert s.scale == pytest.approx(math.dist(q0, q1) / math.dist(p0, p1), abs=1e-12)
    [[a, b, tx], [c, d, ty]] = s.matrix()
    assert (a, -b, tx, c, d, ty) == (s.a_re, s.a_im, s.tx, s.a_im, s.a_re, s.ty)


def test_similarity_of_coincident_start_points_is_none():
    assert touch.similarity_from_two_fingers((1, 1), (1, 1), (0, 0), (1, 1)) is None


def test_two_finger_placement_over_replayed_frames():
    m = touch.SlotStateMachine(SCREEN)
    s = Script()
    s.down(0, 1000, 500).down(1, 3000, 1500).frame().move(1, 1000, 1900).frame().up(0).up(1).frame()
    placement = touch.TwoFingerPlacement(200.0, 100.0)  # normalized -> mm
    updates = [placement.update(f) for f in m.feed_events(s.take())]
    assert updates[0]["began"] and updates[0]["fingers"] == 2
    x, y = updates[1]["transform"].apply((3000 / 20, 1500 / 20))
    assert abs(x - 1000 / 20) < 1e-12 and abs(y - 1900 / 20) < 1e-12
    assert updates[2]["ended"] and not placement.active


def test_live_constraints_add_move_pin():
    m = touch.SlotStateMachine(SCREEN)
    s = Script()
    s.down(0, 1000, 500).down(1, 3000, 500).frame().move(0, 2000, 500).frame().up(0).frame()
    tracker = touch.LiveConstraintTracker(max_live=10, first_id=5)
    events = tracker.apply_all(m.feed_events(s.take()))
    assert [(e.kind, e.constraint_id, e.contact_id, e.x) for e in events] == [
        ("add", 5, 1, 0.25), ("add", 6, 2, 0.75), ("move", 5, 1, 0.5), ("pin", 5, 1, 0.5),
    ]
    assert tracker.live_count == 1 and tracker.constraint_of(2) == 6
    assert tracker.constraint_of(1) is None
    assert events[0].to_dict()["kind"] == "add"
