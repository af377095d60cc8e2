"""texture.tools.motion, the viewport tools' pure logic: the Place tool's
G/R/S mapping from mouse motion to a texture motion (the feature under
the mouse follows it; rotations and scales about the texture centre follow
the mouse even where the texture is seen mirrored), typed numbers, the
radius control (F) and the screen-space glue brush."""

import importlib
import math

import numpy as np
import pytest


@pytest.fixture
def motion(addon_name):
    return importlib.import_module(addon_name + ".texture.tools.motion")


@pytest.fixture
def arrays(addon_name):
    return importlib.import_module(addon_name + ".texture.arrays")


def rotation(angle):
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s], [s, c]])


class LinearView:
    """A flat texture seen on the screen: uv(xy) = uv0 + J (xy - xy0), with J
    a similarity of image units (possibly mirrored), as a locally flat,
    conformally placed texture is."""

    def __init__(self, aspect, scale, angle, mirrored):
        M = np.diag([1.0, -1.0]) if mirrored else np.eye(2)
        self.aspect = aspect
        self.J = np.diag([1.0 / aspect, 1.0]) @ (scale * rotation(angle) @ M)
        self.xy0 = np.array([400.0, 300.0])
        self.uv0 = np.array([0.5, 0.5])

    def uv(self, xy):
        return self.uv0 + self.J @ (np.asarray(xy, dtype=np.float64) - self.xy0)

    def moved_uv(self, arrays, S, xy):
        """The UV the surface point under xy shows after the coordinate change S."""
        X = arrays.to_image_units(self.uv(xy)[None, :], self.aspect)
        return arrays.from_image_units(S.apply(X), self.aspect)[0]

    def screen_triangle(self):
        S = self.xy0 + np.array([[0.0, 0.0], [30.0, 0.0], [0.0, 20.0]])
        return S, np.array([self.uv(p) for p in S])


VIEWS = [(1.0, 0.002, 0.0, False), (2.0, 0.0015, 0.7, False), (1.5, 0.003, -2.0, True)]


def test_jacobian_of_a_screen_triangle_is_exact(motion):
    view = LinearView(2.0, 0.002, 0.4, True)
    J = motion.screen_to_uv_jacobian(*view.screen_triangle())
    np.testing.assert_allclose(J, view.J, atol=1e-15)
    with pytest.raises(ValueError, match="edge-on"):
        motion.screen_to_uv_jacobian(np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]), np.eye(3)[:, :2])


@pytest.mark.parametrize("aspect, scale, angle, mirrored", VIEWS)
def test_translate_the_grabbed_feature_follows_the_mouse(motion, arrays, aspect, scale, angle, mirrored):
    view = LinearView(aspect, scale, angle, mirrored)
    start, now = np.array([420.0, 310.0]), np.array([470.0, 280.0])
    # With the UVs picked under both pixels ...
    m = motion.PlaceMotion('TRANSLATE', start, view.xy0, view.uv0, view.J)
    m.move(now, view.uv(start), view.uv(now))
    np.testing.assert_allclose(view.moved_uv(arrays, m.motion(aspect), now), view.uv(start), atol=1e-12)
    # ... and from the Jacobian alone (the mouse off the texture): the same motion here.
    m2 = motion.PlaceMotion('TRANSLATE', start, view.xy0, view.uv0, view.J)
    m2.move(now)
    np.testing.assert_allclose(view.moved_uv(arrays, m2.motion(aspect), now), view.uv(start), atol=1e-12)
    # The translation is the image's own displacement: nothing else about the map changes.
    S = m.motion(aspect)
    assert S.scale == pytest.approx(1.0, abs=1e-12) and S.rotation == pytest.approx(0.0, abs=1e-12)


def test_translate_axis_constraint_and_typed_value(motion, arrays):
    view = LinearView(1.0, 0.002, 0.0, False)
    m = motion.PlaceMotion('TRANSLATE', view.xy0, view.xy0, view.uv0, view.J)
    m.move(view.xy0 + (50.0, 25.0))
    m.toggle_axis('X')
    S = m.motion(1.0)
    np.testing.assert_allclose(S.apply(np.array([0.5, 0.5])), [0.5 - 0.1, 0.5], atol=1e-12)
    assert m.describe() == "Move (+0.1000, +0.0000) UV"  # the header shows the constrained move
    m.toggle_axis('X')
    assert m.axis is None
    m.toggle_axis('Y')
    m.set_typed(0.25)
    np.testing.assert_allclose(m.motion(1.0).apply(np.array([0.5, 0.5])), [0.5, 0.25], atol=1e-12)
    assert m.describe().startswith("Move (+0.0000, ")


@pytest.mark.parametrize("aspect, scale, angle, mirrored", VIEWS)
def test_rotate_turns_the_texture_with_the_mouse(motion, arrays, aspect, scale, angle, mirrored):
    view = LinearView(aspect, scale, angle, mirrored)
    pivot = view.xy0
    m = motion.PlaceMotion('ROTATE', pivot + (80.0, 0.0), pivot, view.uv0, view.J)
    # The mouse goes a quarter turn and a bit counter-clockwise, in steps (angles accumulate).
    turned = 0.6 * math.pi
    for t in np.linspace(0.0, turned, 7)[1:]:
        m.move(pivot + 80.0 * np.array([math.cos(t), math.sin(t)]))
    assert m.angle == pytest.approx(turned, abs=1e-12)
    assert m.mirrored == mirrored
    S = m.motion(aspect)
    for p in (pivot + (40.0, 10.0), pivot + (-25.0, 60.0)):
        q = pivot + rotation(turned) @ (p - pivot)
        # What showed at p now shows where p turned to, on the screen.
        np.testing.assert_allclose(view.moved_uv(arrays, S, q), view.uv(p), atol=1e-12)
    np.testing.assert_allclose(view.moved_uv(arrays, S, pivot), view.uv0, atol=1e-12)  # the pivot stays


def test_rotate_ignores_the_mouse_on_the_pivot(motion):
    m = motion.PlaceMotion('ROTATE', (110.0, 100.0), (100.0, 100.0), (0.5, 0.5), np.eye(2))
    m.move((101.0, 100.5))
    m.move((100.0, 120.0))
    assert m.angle == 0.0


@pytest.mark.parametrize("aspect, scale, angle, mirrored", VIEWS)
def test_scale_grows_the_texture_by_the_distance_ratio(motion, arrays, aspect, scale, angle, mirrored):
    view = LinearView(aspect, scale, angle, mirrored)
    pivot = view.xy0
    m = motion.PlaceMotion('SCALE', pivot + (0.0, 50.0), pivot, view.uv0, view.J)
    m.move(pivot + (60.0, 80.0))  # distance 100: twice as far
    assert m.factor == pytest.approx(2.0, abs=1e-12)
    S = m.motion(aspect)
    p = pivot + (30.0, -12.0)
    np.testing.assert_allclose(view.moved_uv(arrays, S, pivot + 2.0 * (p - pivot)), view.uv(p), atol=1e-12)
    m.set_typed(0.5)
    assert m.factor == 0.5
    m.set_typed(-1.0)  # not a scale: ignored
    assert m.factor == 0.5


def test_number_input(motion):
    n = motion.NumberInput()
    assert n.value is None
    for key in ('ONE', 'PERIOD', 'FIVE', 'PERIOD', 'NUMPAD_2', 'MINUS'):
        assert n.key(key)
    assert n.text == "-1.52" and n.value == -1.52
    assert n.key('BACK_SPACE') and n.value == -1.5
    assert n.key('MINUS') and n.value == 1.5
    assert not n.key('G')


def test_radius_control_like_blenders_radial_control(motion):
    r = motion.RadiusControl((300.0, 200.0), 40.0, minimum=5.0)
    np.testing.assert_array_equal(r.centre, [260.0, 200.0])  # the circle passes through the cursor: no jump
    assert r.move((300.0, 200.0)) == 40.0
    assert r.move((260.0, 290.0)) == pytest.approx(90.0)
    assert r.move((261.0, 201.0)) == 5.0                      # clamped
    assert r.initial == 40.0                                  # what Esc restores


def test_screen_brush_faces_front_facing_near_the_stroke(motion):
    # A 5 x 5 vertex grid on the screen (10 px spacing), two triangles per cell,
    # counter-clockwise; the last cell's pair is wound clockwise (seen from behind).
    xs, ys = np.meshgrid(np.arange(5) * 10.0, np.arange(5) * 10.0)
    screen = np.column_stack([xs.ravel(), ys.ravel()])
    F = []
    for j in range(4):
        for i in range(4):
            a, b, c, d = j * 5 + i, j * 5 + i + 1, (j + 1) * 5 + i + 1, (j + 1) * 5 + i
            F += [(a, b, c), (a, c, d)]
    F = np.array(F, dtype=np.int32)
    F[-2:] = F[-2:, ::-1]
    everything = np.arange(len(F))
    # A stroke along y = 8, x in [0, 12], radius 3: the corners within 3 px are (0, 10) and (10, 10)
    # (vertices 5 and 6), so the triangles that have one of them as a corner.
    faces = motion.brush_faces(screen, F, everything, np.array([[0.0, 8.0], [12.0, 8.0]]), 3.0)
    np.testing.assert_array_equal(faces, [0, 1, 3, 8, 9, 10, 11])
    assert motion.brush_faces(screen, F, everything[-2:], np.array([[40.0, 40.0]]), 30.0).size == 0
    # Hidden vertices (NaN: behind the viewer) never count.
    hidden = screen.copy()
    hidden[:] = np.nan
    assert motion.brush_faces(hidden, F, everything, np.array([[5.0, 5.0]]), 100.0).size == 0


def test_nearest_pin_and_dab_spacing(motion):
    pins = np.array([[10.0, 10.0], [np.nan, np.nan], [50.0, 52.0]])
    assert motion.nearest_index(pins, (48.0, 50.0), 5.0) == 2
    assert motion.nearest_index(pins, (30.0, 30.0), 5.0) is None
    assert motion.nearest_index(np.zeros((0, 2)), (0.0, 0.0), 5.0) is None
    assert motion.dab_spacing_ok(None, (0.0, 0.0), 40.0)
    assert not motion.dab_spacing_ok((0.0, 0.0), (9.0, 0.0), 40.0)
    assert motion.dab_spacing_ok((0.0, 0.0), (10.0, 0.0), 40.0)
