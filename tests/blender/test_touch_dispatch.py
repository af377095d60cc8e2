"""Multi-touch texture tools (thesis §1.2, §1.3, Fig. 1.3) without a device:
frames come from the native SlotStateMachine fed with scripted protocol-B
event streams (a fake device table, as in tests/native/test_touch.py), or
from a TouchReader on a pipe, and go into the add-on's TouchDispatcher,
the object depict.touch_texture feeds from its timer."""

import importlib
import os

import bpy
import numpy as np
import pytest

from test_texture_support import layer_state, loop_uvs, point_above, shown_alpha, textured_grid

# A touchscreen with pressure: 10 slots, x 0..4000, y 0..2000 (tests/native/test_touch.py SCREEN).
SCREEN = {
    "slots": 10,
    "x": {"min": 0, "max": 4000, "resolution": 20},
    "y": {"min": 0, "max": 2000, "resolution": 20},
    "pressure": {"min": 0, "max": 255},
}
PRESSURELESS = {"slots": 10, "x": (0, 4000), "y": (0, 2000)}


class Script:
    """Fingers down / move / up as protocol-B events (only changed values sent)."""

    def __init__(self, touch, start=1.0, period=0.008):
        self.t = touch
        self.events, self.now, self.period = [], start, period
        self.next_id, self.slots, self.current = 100, {}, 0

    def _mt(self, slot, code, value):
        values = self.slots.setdefault(slot, {})
        if values.get(code) == value:
            return
        values[code] = value
        if slot != self.current:
            self.events.append((self.t.EV_ABS, self.t.ABS_MT_SLOT, slot, self.now))
            self.current = slot
        self.events.append((self.t.EV_ABS, code, value, self.now))

    def down(self, slot, raw, pressure=None):
        self._mt(slot, self.t.ABS_MT_TRACKING_ID, self.next_id)
        self.next_id += 1
        return self.move(slot, raw, pressure)

    def move(self, slot, raw, pressure=None):
        self._mt(slot, self.t.ABS_MT_POSITION_X, raw[0])
        self._mt(slot, self.t.ABS_MT_POSITION_Y, raw[1])
        if pressure is not None:
            self._mt(slot, self.t.ABS_MT_PRESSURE, pressure)
        return self

    def up(self, slot):
        self._mt(slot, self.t.ABS_MT_TRACKING_ID, -1)
        return self

    def frame(self):
        self.events.append((self.t.EV_SYN, self.t.SYN_REPORT, 0, self.now))
        self.now += self.period
        return self

    def take(self):
        out, self.events = self.events, []
        return out


class Rig:
    """The add-on's modules, the view, a mapper (the touchscreen covers the
    viewport region exactly) and helpers to put fingers on surface points."""

    def __init__(self, addon):
        self.addon = addon
        self.core = addon.native.load()
        self.touch = self.core.touch
        mod = lambda name: importlib.import_module(addon.__name__ + name)  # noqa: E731
        self.ts = mod(".texture.api")
        self.arrays = mod(".texture.arrays")
        self.SurfacePoint = mod(".texture.picking").SurfacePoint
        self.dispatch = mod(".touch.dispatch")
        self.mapping = mod(".touch.mapping")
        self.gestures = mod(".touch.gestures")
        self.devices = mod(".touch.devices")
        common = mod(".texture.operators.common")
        self.region, self.rv3d = common.find_view(bpy.context)
        w, h = self.region.width, self.region.height
        self.mapper = self.mapping.Mapper(True, self.mapping.Rect(0, 0, w, h), [self.mapping.Rect(0, 0, w, h)],
                                          screen_mode=self.mapping.WINDOW)

    def dispatcher(self, obj, **kw):
        return self.dispatch.TouchDispatcher(self.core, obj, self.mapper, [(self.region, self.rv3d)], **kw)

    def raw_at(self, obj, x, y):
        """Device coordinates of the pixel showing the mesh above (x, y)."""
        s = self.ts.get_session(obj)
        face, bary = point_above(obj, x, y)
        px = s.project(self.region, self.rv3d, s.geometry.positions([self.SurfacePoint.of(face, bary)]))[0]
        return (int(round(px[0] / self.region.width * 4000)), int(round((1 - px[1] / self.region.height) * 2000)))

    def pixel(self, contact):
        return self.mapper(contact.x, contact.y)[1]

    def pick(self, obj, xy):
        return self.ts.get_session(obj).pick(self.region, self.rv3d, xy)


@pytest.fixture
def rig(addon):
    return Rig(addon)


def textured(tmp_path, name="Curved", n=16):
    return textured_grid(tmp_path, n, name)


def layer(obj):
    return obj.data.depict_texture.layers[0]


def map_uv_at(obj, point):
    """The UV map (what Blender shows) at a surface point."""
    mesh = obj.data
    mesh.calc_loop_triangles()
    L = np.empty(len(mesh.loop_triangles) * 3, dtype=np.int64)
    mesh.loop_triangles.foreach_get("loops", L)
    return point.weights @ loop_uvs(mesh, layer(obj).uv_map)[L.reshape(-1, 3)[point.face]]


def replay(rig, dispatcher, script_events, device=SCREEN):
    machine = rig.touch.SlotStateMachine(device)
    frames = machine.feed_events(script_events)
    for f in frames:
        dispatcher.feed(f)
    return frames, machine


# ---------------------------------------------------------------- two-finger placement (Fig. 1.3)


def test_two_fingers_place_the_texture_and_its_points_stay_under_the_fingers(rig, tmp_path):
    obj = textured(tmp_path)
    d = rig.dispatcher(obj, mode='AUTO')
    before = rig.ts.get_session(obj).uv.copy()
    sc = Script(rig.touch)
    a0, b0 = rig.raw_at(obj, -0.2, 0.0), rig.raw_at(obj, 0.2, 0.05)
    sc.down(0, a0).down(1, b0).frame()
    frames, machine = replay(rig, d, sc.take())
    landing = [rig.pick(obj, rig.pixel(c)) for c in frames[0].contacts]
    held = [rig.ts.get_session(obj).uv_at(p) for p in landing]  # texture points under the fingers
    # Rotate, scale and translate: the fingers move apart and turn.
    path = [((-0.22, 0.02), (0.22, 0.1)), ((-0.25, 0.05), (0.25, 0.2)), ((-0.2, 0.1), (0.3, 0.25))]
    for a, b in path:
        sc.move(0, rig.raw_at(obj, *a)).move(1, rig.raw_at(obj, *b)).frame()
        for f in machine.feed_events(sc.take()):
            d.feed(f)
            under = [rig.pick(obj, rig.pixel(c)) for c in f.contacts]
            for point, uv in zip(under, held):  # the preview: float32 UV map
                np.testing.assert_allclose(map_uv_at(obj, point), uv, atol=2e-6)
    assert d.commits == 0 and not layer(obj).pins  # only previewed so far
    np.testing.assert_array_equal(rig.ts.get_session(obj).uv, before)
    last = [rig.pick(obj, rig.pixel(c)) for c in f.contacts]
    sc.up(0).up(1).frame()
    replay_frames = machine.feed_events(sc.take())
    for f in replay_frames:
        d.feed(f)
    assert d.commits == 1 and d.messages == []
    s = rig.ts.get_session(obj)
    for point, uv in zip(last, held):  # applied and stored: the session's float64 state
        np.testing.assert_allclose(s.uv_at(point), uv, atol=1e-9)
    assert len(layer(obj).pins) == 0 and not s.live_constraints
    # The whole texture moved by one similarity of image units (placement, not deformation).
    X0 = rig.arrays.to_image_units(before, s.aspect)
    X1 = rig.arrays.to_image_units(s.uv, s.aspect)
    z0, z1 = X0[:, 0] + 1j * X0[:, 1], X1[:, 0] + 1j * X1[:, 1]
    A = np.column_stack([z0, np.ones_like(z0)])
    (a, b), *_ = np.linalg.lstsq(A, z1, rcond=None)
    assert np.abs(A @ np.array([a, b]) - z1).max() < 1e-9
    assert abs(abs(a) - 1.0) > 0.05 and abs(np.angle(a)) > 0.05  # it did scale and rotate
    np.testing.assert_allclose(np.array(layer(obj)["uv"]).reshape(-1, 2), X1, atol=1e-12)


def test_the_second_finger_soon_after_the_first_turns_its_grab_into_a_placement(rig, tmp_path):
    obj = textured(tmp_path)
    d = rig.dispatcher(obj, mode='AUTO')
    sc = Script(rig.touch, period=0.05)
    a = rig.raw_at(obj, -0.2, 0.0)
    sc.down(0, a).frame()
    frames, machine = replay(rig, d, sc.take())
    first = rig.pick(obj, rig.pixel(frames[0].contacts[0]))
    held0 = rig.ts.get_session(obj).uv_at(first)
    assert len(rig.ts.get_session(obj).live_constraints) == 1  # a grab, for now
    sc.move(0, rig.raw_at(obj, -0.21, 0.01)).frame().down(1, rig.raw_at(obj, 0.2, 0.0)).frame()
    for f in machine.feed_events(sc.take()):
        d.feed(f)
    assert not rig.ts.get_session(obj).live_constraints  # the grab was cancelled: a placement
    sc.move(0, rig.raw_at(obj, -0.1, 0.1)).frame().up(0).up(1).frame()
    fs = machine.feed_events(sc.take())
    under = rig.pick(obj, rig.pixel(fs[0].contacts[0]))
    for f in fs:
        d.feed(f)
    assert d.commits == 1 and not layer(obj).pins
    np.testing.assert_allclose(rig.ts.get_session(obj).uv_at(under), held0, atol=1e-9)


# ---------------------------------------------------------------- deformation: live constraints, pins


def finger_script(rig, obj):
    """Three fingers: land, move together (one stays still a frame), one lifts, the others move on, all lift.
    Returns (events, per-frame plan) where plan lists (kind, finger, (x, y)) steps."""
    sc = Script(rig.touch)
    plan = [
        [("down", 0, (-0.3, 0.0)), ("down", 1, (0.0, 0.1)), ("down", 2, (0.3, -0.1))],
        [("move", 0, (-0.33, 0.02)), ("move", 1, (0.02, 0.14)), ("move", 2, (0.32, -0.12))],
        [("move", 0, (-0.36, 0.04)), ("move", 2, (0.34, -0.15))],
        [("up", 1, None), ("move", 0, (-0.38, 0.05))],
        [("move", 2, (0.36, -0.17))],
        [("up", 0, None), ("up", 2, None)],
    ]
    for steps in plan:
        for kind, finger, at in steps:
            if kind == "down":
                sc.down(finger, rig.raw_at(obj, *at))
            elif kind == "move":
                sc.move(finger, rig.raw_at(obj, *at))
            else:
                sc.up(finger)
        sc.frame()
    return sc.take()


def scripted_equivalent(rig, obj, frames):
    """The same gesture as explicit API calls, one frame at a time: a new finger begins a live
    constraint where it lands, moved fingers move together (one solve), a lifted finger (its last
    position is where it last moved) is released to a pin; the state is stored when no live
    constraint is left."""
    s = rig.ts.get_session(obj)
    handles, commits = {}, 0
    for f in frames:
        moves, pins = [], []
        for c in f.contacts:
            point = rig.pick(obj, rig.pixel(c))
            if c.phase == 'down':
                handles[c.slot] = s.begin_live_constraint(point)
            elif c.phase == 'move':
                moves.append((handles[c.slot], point))
            if c.phase == 'up':
                pins.append(handles.pop(c.slot))
        if moves:
            s.move_live_constraints([h for h, _ in moves], [p for _, p in moves])
        for h in pins:
            s.release_to_pin(h)
        if pins and not handles:
            s.commit()
            commits += 1
    return commits


def test_replayed_fingers_give_the_same_constraints_and_uvs_as_the_api_calls(rig, tmp_path):
    touched = textured(tmp_path, "Touched")
    scripted = textured(tmp_path, "Scripted")  # the same mesh and texture, in the same place
    rest = rig.ts.get_session(touched).uv.copy()
    d = rig.dispatcher(touched, mode='DEFORM')
    events = finger_script(rig, touched)
    frames, _ = replay(rig, d, events)
    assert len(frames) == 6 and d.messages == []
    commits = scripted_equivalent(rig, scripted, frames)
    assert d.commits == commits == 1
    a, b = rig.ts.get_session(touched), rig.ts.get_session(scripted)
    assert np.abs(a.uv - rest).max() > 1e-3  # the fingers did deform the texture
    np.testing.assert_allclose(a.uv, b.uv, rtol=0, atol=1e-9)
    assert len(a.pins) == len(b.pins) == 3
    for p, q in zip(a.pins, b.pins):
        assert p.point.face == q.point.face
        np.testing.assert_allclose(p.point.barycentric, q.point.barycentric, atol=1e-12)
        np.testing.assert_allclose(p.texture_point, q.texture_point, atol=1e-9)
    sa, sb = layer_state(touched), layer_state(scripted)
    np.testing.assert_allclose(sa["uv"], sb["uv"], atol=1e-9)
    np.testing.assert_allclose(sa["rest"], sb["rest"], atol=0)
    assert [p[0] for p in sa["pins"]] == [p[0] for p in sb["pins"]]


def test_a_lifted_finger_is_a_pushpin_holding_its_texture_point(rig, tmp_path):
    obj = textured(tmp_path)
    d = rig.dispatcher(obj, mode='DEFORM')
    sc = Script(rig.touch)
    sc.down(0, rig.raw_at(obj, 0.1, 0.0)).frame()
    frames, machine = replay(rig, d, sc.take())
    grabbed = rig.ts.get_session(obj).uv_at(rig.pick(obj, rig.pixel(frames[0].contacts[0])))
    sc.move(0, rig.raw_at(obj, 0.2, 0.1)).frame().up(0).frame()
    fs = machine.feed_events(sc.take())
    for f in fs:
        d.feed(f)
    end = rig.pick(obj, rig.pixel(fs[-1].contacts[0]))
    pins = layer(obj).pins
    assert len(pins) == 1 and d.commits == 1
    np.testing.assert_allclose(pins[0]["texture_point"], grabbed, atol=1e-9)
    np.testing.assert_allclose(map_uv_at(obj, end), grabbed, atol=2e-6)


def test_one_finger_replay_equals_the_drag_texture_operator(rig, tmp_path):
    touched = textured(tmp_path, "Touched")
    dragged = textured(tmp_path, "Dragged")
    d = rig.dispatcher(touched, mode='DEFORM')
    sc = Script(rig.touch)
    sc.down(0, rig.raw_at(touched, -0.1, 0.05)).frame().move(0, rig.raw_at(touched, 0.05, 0.15)).frame()
    sc.up(0).frame()
    frames, _ = replay(rig, d, sc.take())
    start, end = (rig.pick(touched, rig.pixel(frames[i].contacts[0])) for i in (0, 2))
    bpy.context.view_layer.objects.active = dragged
    assert bpy.ops.depict.drag_texture(face=start.face, barycentric=start.barycentric, face_to=end.face,
                                       barycentric_to=end.barycentric) == {'FINISHED'}
    a, b = rig.ts.get_session(touched), rig.ts.get_session(dragged)
    # The operator's barycentric properties are float32 (6e-8 relative): ~1e-9 in UV. The API path
    # (previous test) has no such rounding and agrees to 1e-9.
    np.testing.assert_allclose(a.uv, b.uv, rtol=0, atol=1e-8)
    np.testing.assert_allclose(a.pins[0].texture_point, b.pins[0].texture_point, atol=1e-8)
    assert np.abs(a.uv - a.rest_uv).max() > 1e-3


def test_pressure_sets_the_radius_of_influence_ring(rig, tmp_path):
    obj = textured(tmp_path, n=24)
    a, b = rig.raw_at(obj, -0.47, 0.03), rig.raw_at(obj, 0.47, 0.03)
    s = rig.ts.get_session(obj)
    pa, pb = (np.array(rig.mapper(x / 4000, y / 2000)[1]) for x, y in (a, b))
    radius = float(np.linalg.norm(pa - pb)) / 3.5  # medium: ~radius, firm: 1.5 radius; the rings stay apart
    d = rig.dispatcher(obj, mode='DEFORM', use_rings=True, radius=radius)
    sc = Script(rig.touch)
    sc.down(0, a, pressure=128).down(1, b, pressure=255).frame()
    frames, _ = replay(rig, d, sc.take())
    assert [c.pressure for c in frames[0].contacts] == [128 / 255, 1.0]
    s = rig.ts.get_session(obj)
    rings = [g for g in s.glues if g.kind == 'RING']
    assert len(rings) == 2, d.messages
    screen = s.vertex_screen(rig.region, rig.rv3d)
    for ring, contact, scale in zip(rings, frames[0].contacts, (0.5 + 128 / 255, 1.5)):
        expected = s.ring_faces_view(screen, rig.pixel(contact), radius * scale)
        np.testing.assert_array_equal(np.sort(ring.faces), np.sort(expected))
    assert len(rings[1].faces) > len(rings[0].faces)


# ---------------------------------------------------------------- airbrush, radius widget


def test_blend_fingers_airbrush_harder_with_more_pressure(rig, tmp_path):
    masks = []
    for name, pressure in (("Light", 60), ("Firm", 240)):
        obj = textured(tmp_path, name)
        a, b = (np.array(rig.mapper(x / 4000, y / 2000)[1]) for x, y in (rig.raw_at(obj, -0.1, 0.0),
                                                                          rig.raw_at(obj, 0.1, 0.0)))
        d = rig.dispatcher(obj, mode='BLEND', radius=float(np.linalg.norm(a - b)), flow=0.8)
        sc = Script(rig.touch)
        sc.down(0, rig.raw_at(obj, 0.0, 0.0), pressure=pressure).frame().up(0).frame()
        replay(rig, d, sc.take())
        assert d.commits == 1 and d.messages == []
        assert layer(obj).mask.packed_file is not None  # stored
        masks.append(rig.ts.get_session(obj).mask_pixels()[..., 3].copy())
        bpy.data.objects.remove(obj)
    light, firm = masks
    assert light.min() < 1.0  # both dabbed
    assert np.all(firm <= light) and firm.min() < light.min()  # the firmer one more
    assert (firm < 1.0).sum() > (light < 1.0).sum()  # and wider


def test_touch_airbrush_throttles_mask_uploads_like_the_mouse_and_shows_all_on_lift(rig, tmp_path):
    obj = textured(tmp_path)
    mask = layer(obj).mask

    d = rig.dispatcher(obj, mode='BLEND', radius=30.0, flow=0.8, use_pressure=False)
    machine = rig.touch.SlotStateMachine(SCREEN)
    sc = Script(rig.touch)
    sc.down(0, rig.raw_at(obj, -0.15, 0.0)).frame()
    buffers = []
    for x in np.linspace(-0.1, 0.15, rig.ts.FLUSH_EVERY + 1):
        sc.move(0, rig.raw_at(obj, x, 0.0)).frame()
    for f in machine.feed_events(sc.take()):
        d.feed(f)
        buffers.append(rig.ts.get_session(obj).mask_pixels()[..., 3].ravel().copy())
    n = rig.ts.FLUSH_EVERY
    assert d._stroke.dabs == n + 2 and d._stroke.uploads == 1 and d.commits == 0
    # Blender's image was written once, after the FLUSH_EVERY-th frame's dab, not on every frame.
    np.testing.assert_array_equal(shown_alpha(mask), buffers[n - 1])
    assert np.any(buffers[-1] != buffers[n - 1])
    sc.up(0).frame()
    for f in machine.feed_events(sc.take()):
        d.feed(f)
    assert d.commits == 1 and d.messages == [] and not d.busy
    np.testing.assert_array_equal(shown_alpha(mask), buffers[-1])  # the last dabs shown and stored on lift


def test_two_fingers_on_the_radius_widget_resize_it_and_leave_the_texture(rig, tmp_path):
    obj = textured(tmp_path)
    d = rig.dispatcher(obj, mode='DEFORM', radius=40.0, widget_centre=(100.0, 100.0))
    state = layer_state(obj)
    w, h = rig.region.width, rig.region.height

    def raw(px, py):
        return int(round(px / w * 4000)), int(round((1 - py / h) * 2000))

    sc = Script(rig.touch)
    sc.down(0, raw(90, 100)).frame().down(1, raw(110, 100)).frame()
    frames, machine = replay(rig, d, sc.take())
    assert d.widget.held is not None
    d0 = abs(rig.pixel(frames[1].contacts[1])[0] - rig.pixel(frames[1].contacts[0])[0])
    sc.move(0, raw(70, 100)).move(1, raw(130, 100)).frame()
    f = machine.feed_events(sc.take())[0]
    d.feed(f)
    d1 = abs(rig.pixel(f.contacts[1])[0] - rig.pixel(f.contacts[0])[0])
    assert d.widget.radius == pytest.approx(40.0 * d1 / d0, rel=1e-12)
    sc.up(0).up(1).frame()
    for f in machine.feed_events(sc.take()):
        d.feed(f)
    assert d.widget.held is None and d.widget.radius == pytest.approx(40.0 * d1 / d0, rel=1e-12)
    assert d.commits == 0 and not rig.ts.get_session(obj).live_constraints
    assert layer_state(obj)["token"] == state["token"]


# ---------------------------------------------------------------- unavailable / unplugged / Esc


def test_unplugged_mid_gesture_every_finger_is_lifted(rig, tmp_path):
    obj = textured(tmp_path)
    d = rig.dispatcher(obj, mode='DEFORM')
    sc = Script(rig.touch)
    sc.down(0, rig.raw_at(obj, -0.2, 0.0)).down(1, rig.raw_at(obj, 0.2, 0.0)).frame()
    sc.move(0, rig.raw_at(obj, -0.25, 0.05)).move(1, rig.raw_at(obj, 0.25, 0.05)).frame()
    # Through the real reader thread on a pipe; closing the writer is the device going away.
    r, w = os.pipe()
    reader = rig.touch.TouchReader.from_fd(r, SCREEN)
    os.close(r)
    try:
        assert reader.start()["state"] == 'running'
        os.write(w, rig.touch.encode_events(sc.take()))
        frames = []
        while len(frames) < 2 and reader.wait_for_frames(5.0):
            frames += reader.poll_frames()
        for f in frames:
            d.feed(f)
        assert len(rig.ts.get_session(obj).live_constraints) == 2 and d.commits == 0
        os.close(w)
        w = None
        while not (frames and frames[-1].final) and reader.wait_for_frames(5.0):
            frames += reader.poll_frames()
            for f in frames[2:]:
                d.feed(f)
            frames = frames[:2] + frames[2:]
    finally:
        if w is not None:
            os.close(w)
        reader.stop()
    assert frames[-1].final
    assert reader.status()["state"] == 'disconnected'
    s = rig.ts.get_session(obj)
    assert not s.live_constraints and len(layer(obj).pins) == 2 and d.commits == 1
    assert any("every finger was lifted" in text for _, text in d.messages)


def test_esc_mid_gesture_ends_it_as_if_the_fingers_lifted(rig, tmp_path):
    obj = textured(tmp_path)
    d = rig.dispatcher(obj, mode='AUTO')
    sc = Script(rig.touch)
    sc.down(0, rig.raw_at(obj, -0.2, 0.0)).down(1, rig.raw_at(obj, 0.2, 0.0)).frame()
    sc.move(0, rig.raw_at(obj, -0.1, 0.1)).frame()
    frames, _ = replay(rig, d, sc.take())
    held = rig.ts.get_session(obj).uv_at(rig.pick(obj, rig.pixel(frames[0].contacts[0])))
    now = rig.pick(obj, rig.pixel(frames[1].contacts[0]))
    assert d.busy
    d.end_all()
    assert not d.busy and d.commits == 1
    np.testing.assert_allclose(rig.ts.get_session(obj).uv_at(now), held, atol=1e-9)


def test_fingers_off_the_texture_do_nothing_and_raise_nothing(rig, tmp_path):
    obj = textured(tmp_path)
    d = rig.dispatcher(obj, mode='DEFORM')
    state = layer_state(obj)
    sc = Script(rig.touch)
    sc.down(0, (5, 5)).frame().move(0, (40, 40)).frame().up(0).frame()  # a corner of the screen: no mesh
    replay(rig, d, sc.take(), device=PRESSURELESS)
    assert d.commits == 0 and d.messages == []
    assert layer_state(obj)["token"] == state["token"]


def test_a_touchpad_maps_onto_the_active_viewport_like_a_touchscreen_over_it(rig, tmp_path):
    # The rig's touchscreen covers exactly the region; a touchpad stretched onto that same region
    # (the one under the mouse) puts the fingers on the same pixels: same pins, same UVs.
    screen_obj, pad_obj = textured(tmp_path, "Screen"), textured(tmp_path, "Pad")
    w, h = rig.region.width, rig.region.height
    far = rig.mapping.Rect(5000, 5000, 10, 10)  # another viewport, not under the mouse
    pad = rig.mapping.Mapper(False, rig.mapping.Rect(0, 0, w, h), [far, rig.mapping.Rect(0, 0, w, h)], active=1)
    a = rig.dispatcher(screen_obj, mode='DEFORM')
    b = rig.dispatch.TouchDispatcher(rig.core, pad_obj, pad, [(None, None), (rig.region, rig.rv3d)], mode='DEFORM')
    events = finger_script(rig, screen_obj)
    replay(rig, a, events)
    replay(rig, b, events)
    assert a.commits == b.commits == 1 and a.messages == b.messages == []
    sa, sb = rig.ts.get_session(screen_obj), rig.ts.get_session(pad_obj)
    np.testing.assert_allclose(sa.uv, sb.uv, rtol=0, atol=1e-12)
    assert [p.point for p in sa.pins] == [p.point for p in sb.pins]


def test_a_ring_that_absorbs_a_pin_says_so(rig, tmp_path):
    """A finger's radius ring is glue, as the mouse's is: a pin under it is
    absorbed and the dispatcher reports it (the same warning as the tools)."""
    obj = textured(tmp_path, n=24)
    a, b = rig.raw_at(obj, 0.0, 0.0), rig.raw_at(obj, 0.3, 0.0)
    s = rig.ts.get_session(obj)
    pa, pb = (np.array(rig.mapper(x / 4000, y / 2000)[1]) for x, y in (a, b))
    radius = float(np.linalg.norm(pa - pb))
    d = rig.dispatcher(obj, mode='DEFORM', use_rings=True, radius=radius)
    sc = Script(rig.touch)
    sc.down(0, a, pressure=128).frame()
    events = sc.take()
    ring = s.ring_faces_view(s.vertex_screen(rig.region, rig.rv3d), pa, radius * (0.5 + 128 / 255))
    assert len(ring) > 0
    s.add_pin(rig.SurfacePoint.of(int(ring[len(ring) // 2]), np.full(3, 1 / 3)))
    rig.ts.get_session(obj).commit()
    replay(rig, d, events)
    warning = rig.ts.absorbed_warning([None])
    assert ('WARNING', warning) in d.messages, d.messages
    assert not rig.ts.get_session(obj).pins
