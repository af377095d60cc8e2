# SPDX-License-Identifier: GPL-3.0-or-later
"""GUI test: the live preview shows on a coarse sphere, and the default ambient leaves no half black.

Run through tests/gui/run_gui_test.sh (Xvfb, simulated events; see
test_shading_stroke.py for the harness's pattern); the scene and the stroke
drag are shading_scene.py's, shared with test_shading_stroke.py.

Scenario, on a 48 x 24 UV sphere (edges about 40 pixels long at this zoom,
longer than the 16-pixel brush: the preview must refine, as the apply does):
  1. Lighting: the tutorial's Direction light (-0.25, 0.8, 0.55), front
     view, Shading Edit display on. With the default Ambient (a fill light
     from the view), no pixel of the sphere's disc is black and its unlit
     half shows its shape; with Ambient 0 (rho itself) a large part is black
     (the check can fail).
  2. Preview: headlight, the Shading Stroke tool's modal brush started from
     a spare key; a darkening stroke (multiply 0.5) is dragged over a lit
     part and held: before the release, the screenshot is darker along the
     line than before the drag, and the mesh itself is unchanged. After the
     release the stroke is applied, refined as its preview was.

Screenshots in --out: shading_light_ambient.png, shading_light_rho.png,
shading_preview_before.png, shading_preview_drag.png.
"""

import os
import sys

import bpy
import numpy as np
from bpy_extras import view3d_utils
from mathutils import Vector

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from gui_harness import Mouse, check, largest_view3d, phase, run, screenshot  # noqa: E402
from shading_scene import START_KEY, draw_stroke, grey_at, positions  # noqa: E402
from shading_scene import setup_scene as setup_shading_scene  # noqa: E402

SETTLE = 0.5
WATCHDOG_SECONDS = 200
TUTORIAL_LIGHT = (-0.25, 0.8, 0.55)


def setup_scene():
    def add_sphere():
        bpy.ops.mesh.primitive_uv_sphere_add(segments=48, ring_count=24, radius=1.0)
        bpy.ops.object.shade_smooth()

    return setup_shading_scene(add_sphere, 'FRONT', kind='SHADING', mode='MULTIPLY', value=0.5, width=16.0,
                               softness=0.5)


def region_point(x, y, z):
    _, region, rv3d = largest_view3d()
    p = view3d_utils.location_3d_to_region_2d(region, rv3d, Vector((x, y, z)))
    return Vector((round(p.x), round(p.y)))


def disc_pixels(shrink=0.9):
    """Window pixels of the sphere's image disc (front view), shrunk to stay off its outline."""
    _, region, _ = largest_view3d()
    centre, rim = region_point(0.0, 0.0, 0.0), region_point(1.0, 0.0, 0.0)
    radius = shrink * (rim - centre).length
    xs, ys = np.meshgrid(np.arange(-radius, radius, 3.0), np.arange(-radius, radius, 3.0))
    inside = xs ** 2 + ys ** 2 < radius ** 2
    return [(region.x + centre.x + x, region.y + centre.y + y) for x, y in zip(xs[inside], ys[inside])]


def scenario():
    phase("setting up")
    obj = setup_scene()
    settings = bpy.context.scene.depict_shading
    yield SETTLE

    phase("lighting: the tutorial's Direction light")
    settings.light_source = 'DIRECTION'
    settings.light_direction = TUTORIAL_LIGHT
    check(settings.ambient > 0.0, f"the default Ambient lifts the display ({settings.ambient})")
    disc = disc_pixels()
    yield SETTLE
    lit = screenshot("shading_light_ambient.png")
    grey = grey_at(lit, disc)
    black = float(np.mean(grey < 0.05))
    check(black == 0.0, f"with the default Ambient no part of the sphere is black ({100 * black:.1f}% black, "
                        f"darkest {grey.min():.3f})")
    # Ambient is a fill light from the view: the unlit half shows its shape (brighter facing the viewer).
    centre = grey_at(lit, disc_pixels(0.1)).mean()
    rim = np.sort(grey)[:len(grey) // 10].mean()
    check(centre > rim + 0.05, f"the unlit half shows its shape (centre {centre:.3f}, darkest tenth {rim:.3f})")
    ambient = settings.ambient
    settings.ambient = 0.0
    yield SETTLE
    grey = grey_at(screenshot("shading_light_rho.png"), disc)
    check(np.mean(grey < 0.05) > 0.3, f"with Ambient 0 (rho itself) much of it is ({100 * np.mean(grey < 0.05):.0f}%)")
    settings.ambient = ambient

    phase("live preview on the coarse sphere")
    settings.light_source = 'VIEW'
    # Few mouse moves: under Xvfb every redraw of the window is drawn in software (about a second).
    line = [region_point(0.55, -0.7, z) for z in np.linspace(-0.45, 0.45, 7)]
    _, region, _ = largest_view3d()
    on_line = [(region.x + p.x, region.y + p.y) for p in line[2:-2]]
    yield SETTLE
    grey0 = grey_at(screenshot("shading_preview_before.png"), on_line)
    V0 = positions(obj.data)
    mouse = Mouse()
    yield from mouse.move_to(line[0])
    yield from mouse.press(START_KEY)
    yield from draw_stroke(mouse, line, release=False)
    yield 1.0  # past the preview interval: the last points are previewed too
    yield from mouse.move_to(line[-1] + Vector((0.0, 1.0)), steps=1)
    yield SETTLE
    grey1 = grey_at(screenshot("shading_preview_drag.png"), on_line)
    check(np.array_equal(positions(obj.data), V0) and len(obj.depict_shading.strokes) == 0,
          "while the stroke is held the mesh is not changed yet")
    check(np.all(grey1 < grey0 - 0.1),
          f"the previewed surface is darker along the held stroke ({np.round(grey0, 2)} -> {np.round(grey1, 2)})")
    yield from mouse.event('LEFTMOUSE', 'RELEASE')
    yield SETTLE
    yield from mouse.press('RET')
    yield SETTLE
    check(len(obj.depict_shading.strokes) == 1, "released, the stroke is applied")
    check(len(obj.data.vertices) > len(V0), "refined under the stroke, as its preview was")


run(scenario(), "shading preview", WATCHDOG_SECONDS)
