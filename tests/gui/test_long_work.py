# SPDX-License-Identifier: GPL-3.0-or-later
"""GUI test: Make One Surface shows its progress, Esc cancels it, and the scene is as it was.

Run through tests/gui/run_gui_test.sh (fresh user resources, the staged add-on, Xvfb). On the
bundled teddy bear at a fine voxel size (seconds of work):

  1. The spare key F17 invokes depict.make_surface: it runs modal, the header and the status
     bar say "Making one surface… n%, .... Esc to cancel" (utils/long_work.py), the sidebar
     still redraws.
  2. Esc: the operator ends CANCELLED, the header text is gone, every object and mesh is as
     it was (names, vertices, faces hashed), there is no surface object, and Ctrl+Z undoes the
     step before it (a cube moved for the test): the cancelled run left no undo step.
  3. F17 again, left to finish: the surface object exists, closed, the parts hidden; the
     result is the EXEC call's (vertices equal); Ctrl+Z removes it and gives the scene back.

Screenshots in --out: long_work_running.png, long_work_cancelled.png, long_work_done.png.
Exit 0 on success, 1 on the first failed check, 2 from the watchdog.
"""

import hashlib
import os
import sys
import time
from pathlib import Path

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import gui_harness as harness  # noqa: E402
from gui_harness import Mouse, check, last_operator, phase, run, screenshot  # noqa: E402

KEY = 'F17'
WATCHDOG_SECONDS = 280
DRAWINGS = Path(__file__).resolve().parents[2] / "blender_scripts" / "data" / "drawings"
VOXELS_ACROSS = 600   # a voxel of 1/600 of the drawing's width: seconds of remeshing and blending
SURFACE_NAME = "Depict Surface"


def long_work():
    import depict.utils.long_work
    return depict.utils.long_work


def positions(mesh):
    co = np.empty(3 * len(mesh.vertices))
    mesh.vertices.foreach_get("co", co)
    return co


def loops(mesh):
    indices = np.empty(len(mesh.loops), dtype=np.int32)
    mesh.loops.foreach_get("vertex_index", indices)
    return indices


def digest(mesh):
    return hashlib.sha1(positions(mesh).tobytes() + loops(mesh).tobytes()).hexdigest()


def scene_state():
    """Every object's name, type, visibility and mesh digest, and the data-block counts."""
    objects = {o.name: (o.type, o.hide_get(), digest(o.data) if o.type == 'MESH' else None)
               for o in bpy.data.objects}
    return objects, len(bpy.data.meshes), len(bpy.data.materials), len(bpy.data.images)


def surface():
    return bpy.data.objects.get(SURFACE_NAME)


def wait_until_done(limit):
    start = time.monotonic()
    while long_work().shown() and time.monotonic() - start < limit:
        yield 0.2
    check(not long_work().shown(), f"the work ended within {limit} s")


def scenario():
    phase("set up: the teddy bear at a fine voxel size")
    harness.enable_addon()
    harness.bind_key("depict.make_surface", KEY)
    with harness.override():
        check(bpy.ops.depict.load_annotations(filepath=str(DRAWINGS / "teddy_bear.json"),
                                              setup_drawing=False) == {'FINISHED'},
              "Load Annotations: the teddy bear's model")
    scene = bpy.context.scene
    s = scene.depict_annotate
    extent = max(s.width, s.height) * s.pixel_size
    s.voxel_size = extent / VOXELS_ACROSS
    s.blend_radius = 40 * s.voxel_size  # the most blend iterations
    cube = bpy.data.objects["Cube"]
    with harness.override():
        bpy.ops.ed.undo_push(message="GUI test scene")
        cube.location.x += 5.0
        bpy.ops.ed.undo_push(message="cube moved")
    yield harness.SETTLE
    before = scene_state()
    area, region, _ = harness.largest_view3d()
    mouse = Mouse(start=(region.width / 2, region.height / 2))
    yield from mouse.move_to((region.width / 2, region.height / 2))

    phase("F17: Make One Surface runs with its progress shown")
    yield from mouse.press(KEY)
    start = time.monotonic()
    while time.monotonic() - start < 20 and not long_work().shown():
        yield 0.1
    yield 0.5
    shown = long_work().shown()
    check(shown.startswith("Making one surface… ") and shown.endswith("Esc to cancel"),
          f"the header and the status bar say what runs: {shown!r}")
    screenshot("long_work_running.png")
    check(long_work().shown(), "still running after the screenshot")

    phase("Esc cancels it")
    yield from mouse.press('ESC')
    yield harness.SETTLE
    check(not long_work().shown(), "the header and status text are gone")
    check(surface() is None, "no surface object")
    check(scene_state() == before, "every object and mesh is as it was")
    check(last_operator() != "DEPICT_OT_make_surface", f"no Make One Surface registered ({last_operator()})")
    screenshot("long_work_cancelled.png")
    yield from mouse.press('Z', ctrl=True)
    yield harness.SETTLE
    check(bpy.data.objects["Cube"].location.x == 0.0, "Ctrl+Z undoes the step before: the cube moves back")
    yield from mouse.press('Z', ctrl=True, shift=True)
    yield harness.SETTLE
    check(bpy.data.objects["Cube"].location.x == 5.0 and scene_state() == before, "Ctrl+Shift+Z redoes it")

    phase("F17 again, to the end")
    yield from mouse.press(KEY)
    yield 0.5
    yield from wait_until_done(200)
    obj = surface()
    check(obj is not None and len(obj.data.polygons) > 0,
          f"the one surface is made ({len(obj.data.vertices) if obj else 0} vertices)")
    check(last_operator() == "DEPICT_OT_make_surface", "Make One Surface is the last operator")
    s = bpy.context.scene.depict_annotate  # (undo and redo replaced the scene's data)
    parts = [o for o in s.collection.objects if o.type == 'MESH' and o != obj]
    check(parts and all(o.hide_get() for o in parts), "the parts are hidden")
    made = positions(obj.data), loops(obj.data)
    screenshot("long_work_done.png")

    phase("Ctrl+Z gives the scene back; EXEC makes the same surface")
    yield from mouse.press('Z', ctrl=True)
    yield harness.SETTLE
    check(surface() is None and scene_state() == before, "Ctrl+Z removes the surface and shows the parts")
    s = bpy.context.scene.depict_annotate
    with harness.override():
        check(bpy.ops.depict.make_surface('EXEC_DEFAULT', blend_radius=s.blend_radius,
                                          voxel_size=s.voxel_size) == {'FINISHED'}, "EXEC Make One Surface")
    exec_positions = positions(surface().data)
    # Equal up to float32 rounding: Blender's voxel remesh runs on several threads.
    check(np.array_equal(loops(surface().data), made[1]) and exec_positions.shape == made[0].shape
          and np.abs(exec_positions - made[0]).max() <= 1e-6,
          "the EXEC surface is the modal one, vertex for vertex")


run(scenario(), "long_work", WATCHDOG_SECONDS)
