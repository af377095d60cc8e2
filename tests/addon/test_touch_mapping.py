"""touch/mapping.py and touch/gestures.py (no bpy): device points to region
pixels, pressure rules, the radius widget. Exact values: every number
below is a binary fraction or a small integer ratio."""

import pytest

from conftest import load

mapping = load("touch/mapping.py")
gestures = load("touch/gestures.py")
Rect = mapping.Rect

# A 1000 x 800 window whose bottom-left corner is at (200, 100) on a 1920 x 1080 screen,
# with two viewports: left (x 0..600, y 0..800 minus a 40 px header) and right.
WINDOW = Rect(200, 100, 1000, 800)
LEFT = Rect(0, 0, 600, 760)
RIGHT = Rect(600, 0, 400, 760)
SCREEN = (1920, 1080)


def test_touchscreen_point_goes_through_the_screen_then_the_window():
    # Device (0.5, 0.25) -> screen (960, 810) (y up) -> window (760, 710) -> right region (160, 710).
    assert mapping.device_to_screen(0.5, 0.25, SCREEN) == (960.0, 810.0)
    assert mapping.touchscreen_to_window(0.5, 0.25, WINDOW, SCREEN) == (760.0, 710.0)
    m = mapping.Mapper(True, WINDOW, [LEFT, RIGHT], screen_size=SCREEN)
    assert m(0.5, 0.25) == (1, (160.0, 710.0))
    # The screen's top-left corner (device 0, 0) is outside the window: no region.
    assert m(0.0, 0.0) is None
    # One pixel inside the window's bottom-left corner: device (201/1920, 1 - 101/1080).
    index, xy = m(201 / 1920, 1 - 101 / 1080)
    assert index == 0 and xy == pytest.approx((1.0, 1.0), abs=1e-9)


def test_moving_the_window_moves_the_mapping_by_the_same_amount():
    moved = Rect(WINDOW.x + 64, WINDOW.y - 32, WINDOW.width, WINDOW.height)
    a = mapping.touchscreen_to_window(0.5, 0.5, WINDOW, SCREEN)
    b = mapping.touchscreen_to_window(0.5, 0.5, moved, SCREEN)
    assert (a[0] - b[0], a[1] - b[1]) == (64.0, -32.0)


def test_a_touchscreen_that_covers_the_window():
    # No screen size (or WINDOW mode): the device spans the window itself.
    for m in (mapping.Mapper(True, WINDOW, [LEFT, RIGHT]),
              mapping.Mapper(True, WINDOW, [LEFT, RIGHT], screen_size=SCREEN, screen_mode=mapping.WINDOW),
              mapping.Mapper(True, WINDOW, [LEFT, RIGHT], screen_size=(0, 0))):
        assert m(0.25, 0.5) == (0, (250.0, 400.0))
        assert m(0.75, 0.5) == (1, (150.0, 400.0))
        assert m(0.25, 0.0) is None  # the header strip above the regions
        assert m.isotropic_size() == (1000.0, 800.0)


def test_region_edges_are_half_open():
    assert mapping.region_at((600.0, 10.0), [LEFT, RIGHT]) == (1, (0.0, 10.0))
    assert mapping.region_at((599.5, 10.0), [LEFT, RIGHT]) == (0, (599.5, 10.0))
    assert mapping.region_at((1000.0, 10.0), [LEFT, RIGHT]) is None


def test_touchpad_maps_absolutely_onto_the_region_under_the_mouse():
    m = mapping.Mapper(False, WINDOW, [LEFT, RIGHT], active=1)
    assert m(0.0, 0.0) == (1, (0.0, 760.0))      # top-left of the pad -> top-left of the region
    assert m(1.0, 1.0) == (1, (400.0, 0.0))
    assert m(0.25, 0.75) == (1, (100.0, 190.0))
    assert m.isotropic_size() == (400.0, 760.0)
    assert mapping.Mapper(False, WINDOW, [LEFT, RIGHT], active=5)(0.5, 0.5) is None


def test_touchpad_keeping_its_aspect_is_centred_in_the_region():
    # A 100 x 50 mm pad in a 600 x 760 region: scale 6 px/mm, 600 x 300 px, 230 px above and below.
    m = mapping.Mapper(False, WINDOW, [LEFT], pad_mode=mapping.ASPECT, pad_size=(100.0, 50.0))
    assert m(0.0, 0.0) == (0, (0.0, 530.0))
    assert m(1.0, 1.0) == (0, (600.0, 230.0))
    assert m(0.5, 0.5) == (0, (300.0, 380.0))
    assert m.isotropic_size() == (600.0, 300.0)
    # Without the pad's size it stretches.
    assert mapping.touchpad_to_region(1.0, 1.0, LEFT, mapping.ASPECT, None) == (600.0, 0.0)


def test_rect_of_reads_blender_like_objects():
    class Win:
        x, y, width, height = 3, 4, 5, 6
    assert Rect.of(Win()) == Rect(3.0, 4.0, 5.0, 6.0)


def test_pressure_scales_radius_and_flow():
    assert gestures.pressure_radius(40, None) == 40.0
    assert gestures.pressure_radius(40, 0.0) == 20.0
    assert gestures.pressure_radius(40, 0.5) == 40.0
    assert gestures.pressure_radius(40, 1.0) == 60.0
    assert gestures.pressure_radius(40, 7.0) == 60.0  # clamped
    assert gestures.pressure_flow(0.5, None) == 0.5
    assert gestures.pressure_flow(0.5, 0.25) == 0.125
    assert gestures.pressure_flow(0.5, -1.0) == 0.0


def test_two_fingers_on_the_radius_widget_pick_it_up_and_resize_it():
    w = gestures.RadiusWidget((100.0, 100.0), 50.0)
    assert not w.try_pick_up(1, (100.0, 100.0), 2, (200.0, 100.0))  # one finger outside
    assert w.held is None
    assert w.try_pick_up(1, (80.0, 100.0), 2, (120.0, 100.0))  # d0 = 40
    assert w.holds(1) and w.holds(2) and not w.holds(3)
    assert not w.try_pick_up(3, (100.0, 100.0), 4, (110.0, 100.0))  # already held
    w.move((60.0, 110.0), (140.0, 110.0))  # d = 80: twice the radius; midpoint up by 10
    assert w.radius == 100.0 and w.centre == (100.0, 110.0)
    w.move((99.0, 110.0), (101.0, 110.0))  # clamped at min_radius
    assert w.radius == 4.0
    w.drop()
    assert w.held is None and w.radius == 4.0
    assert not w.try_pick_up(1, (100.0, 110.0), 2, (100.0, 110.0))  # coincident fingers define nothing
