# SPDX-License-Identifier: GPL-3.0-or-later
"""GUI test of depict.surface_probe in a real Blender 3.4 window.

Run through tests/gui/run_gui_test.sh (fresh, empty user resources, the
staged add-on as user scripts, Xvfb), or by hand:

    BLENDER_USER_RESOURCES=$(mktemp -d) BLENDER_USER_SCRIPTS=build/blender_user/scripts \
    xvfb-run -a -s "-screen 0 1280x800x24" blender --factory-startup \
        --enable-event-simulate --python-exit-code 1 \
        --python tests/gui/test_surface_probe.py -- --out build/gui

With --enable-event-simulate Blender ignores the real (Xvfb) input; every
event comes from Window.event_simulate. A timer steps a generator: each
yield hands control back to Blender's event loop for that many seconds, so
the simulated events are handled, the viewport redraws, and then the next
step checks the scene.

The probe is started as a user would: a spare key (F19) is bound to it in
the add-on keymap and that key is pressed over the viewport.

Scenario:
  1. Suzanne (subdivided, smooth, moved/rotated/scaled so that world space
     matters) in a maximised front view.
  2. Start the probe, hover in several steps, click twice on the mesh, once
     off it, press Enter: exactly two probes, on the surface, their stored
     face and barycentric coordinates reproducing their location, placed
     where Blender's own ray cast through the clicked pixel lands.
  3. Save a copy, press Ctrl+Z: the probes are gone.
  4. Start again, click twice, press Esc: nothing added. Start again, click,
     right click: nothing added.
  5. Open the saved copy: the probes and their properties are back.

Screenshots go to --out (default build/gui): probe_hover.png and
probe_miss.png while the tool runs, then probe_confirmed.png,
probe_undone.png, probe_cancelled.png and probe_reloaded.png.

The process exits 0 on success and 1 on the first failed check (os._exit:
an exception inside a timer does not end Blender); a watchdog ends it with
2 if the scenario stalls.
"""

import os
import sys
import tempfile

import bpy
from bpy_extras import view3d_utils
from mathutils import Vector
from mathutils.bvhtree import BVHTree

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from gui_harness import (SETTLE, Mouse, bind_key, check, enable_addon, largest_view3d, override, phase, run,  # noqa: E402
                         screenshot)

START_KEY = 'F19'          # unbound in Blender's default keymap
TOLERANCE = 1e-4           # metres: probe vs surface, probe vs stored face/barycentric
WATCHDOG_SECONDS = 280     # below the CTest timeout (300 s), so a stall reports itself

MESH_NAME = "Suzanne"
PROBE_COLLECTION = "Depict Probes"


view3d = largest_view3d


def probes():
    """Every object carrying probe data, wherever it is linked."""
    return sorted((o for o in bpy.data.objects if "depict_face" in o), key=lambda o: o.name)


def ray_under(co):
    """World origin and direction of the view ray through region pixel co."""
    _, region, rv3d = view3d()
    return (view3d_utils.region_2d_to_origin_3d(region, rv3d, co),
            view3d_utils.region_2d_to_vector_3d(region, rv3d, co))


def blender_ray_cast(co):
    """Blender's own scene ray cast through region pixel co: (object, location, normal) or None."""
    origin, direction = ray_under(co)
    depsgraph = bpy.context.evaluated_depsgraph_get()
    hit, location, normal, _index, obj, _matrix = bpy.context.scene.ray_cast(depsgraph, origin, direction)
    return (obj, location, normal) if hit else None


# --- scenario ---------------------------------------------------------------------

def setup_scene():
    native = enable_addon()
    check(hasattr(native.load(), "TriangleBvh"), "the native core binds TriangleBvh (the probe's picking)")

    bind_key("depict.surface_probe", START_KEY)

    for obj in list(bpy.data.objects):
        if obj.type == 'MESH':
            bpy.data.objects.remove(obj)
    with override():
        bpy.ops.mesh.primitive_monkey_add(size=2.0)
        bpy.ops.object.shade_smooth()
    obj = bpy.context.active_object
    obj.name = MESH_NAME
    obj.modifiers.new("Subdivision", 'SUBSURF').levels = 1
    obj.location = (0.3, -0.2, 0.4)
    obj.rotation_euler = (0.0, 0.0, 0.35)
    obj.scale = (1.2, 1.1, 1.2)

    with override():
        bpy.ops.screen.screen_full_area()
    with override():
        bpy.ops.view3d.view_axis(type='FRONT')
        bpy.ops.view3d.view_selected()
        # Undo of the probe must go back to this scene, not to the factory file.
        bpy.ops.ed.undo_push(message="GUI test scene")


def pick_targets():
    """Region pixels: two on the mesh, one for hovering, one off it."""
    _, region, rv3d = view3d()
    obj = bpy.data.objects[MESH_NAME]
    corners = [obj.matrix_world @ Vector(c) for c in obj.bound_box]
    pixels = [view3d_utils.location_3d_to_region_2d(region, rv3d, c) for c in corners]
    lo = Vector((min(p.x for p in pixels), min(p.y for p in pixels)))
    hi = Vector((max(p.x for p in pixels), max(p.y for p in pixels)))

    def at(u, v):  # whole pixels: events carry integer coordinates
        return Vector((round(lo.x + u * (hi.x - lo.x)), round(lo.y + v * (hi.y - lo.y))))

    targets = {"first": at(0.32, 0.62), "second": at(0.62, 0.30), "hover": at(0.50, 0.55),
               "off": Vector((round(0.5 * lo.x), round(0.5 * region.height)))}
    for name in ("first", "second", "hover"):
        hit = blender_ray_cast(targets[name])
        check(hit is not None and hit[0].name == MESH_NAME, f"target '{name}' {tuple(targets[name])} is on {MESH_NAME}")
    check(blender_ray_cast(targets["off"]) is None, f"target 'off' {tuple(targets['off'])} misses every mesh")
    return targets


def surface_distance(obj, point):
    depsgraph = bpy.context.evaluated_depsgraph_get()
    tree = BVHTree.FromObject(obj, depsgraph)
    local = obj.matrix_world.inverted() @ point
    nearest, _normal, _index, _distance = tree.find_nearest(local)
    return (obj.matrix_world @ nearest - point).length


def stored_location(probe):
    """Re-evaluate a probe's stored face/barycentric on its target, in world space."""
    from depict.bridge import mesh as bridge_mesh
    target = probe["depict_target"]
    obj_eval = target.evaluated_get(bpy.context.evaluated_depsgraph_get())
    tri = bridge_mesh.triangulate(obj_eval.to_mesh())
    try:
        face = probe["depict_face"]
        vertices = tuple(tri.F[face])
        w = list(probe["depict_barycentric"])
        local = sum((Vector(tri.V[i]) * wk for i, wk in zip(vertices, w)), Vector())
        return obj_eval.matrix_world @ local, vertices, tri.triangle_polygons[face]
    finally:
        obj_eval.to_mesh_clear()


def check_probe(probe, clicked_pixel):
    name = probe.name
    target = probe["depict_target"]
    check(target is not None and target.name == MESH_NAME, f"{name}: depict_target is {MESH_NAME}")
    location = probe.matrix_world.translation
    w = list(probe["depict_barycentric"])
    check(abs(sum(w) - 1.0) < 1e-9 and min(w) >= 0.0, f"{name}: barycentric {w} is convex")
    distance = surface_distance(target, location)
    check(distance < TOLERANCE, f"{name}: {distance:.2e} from the surface")
    reproduced, vertices, polygon = stored_location(probe)
    check(tuple(probe["depict_vertices"]) == vertices, f"{name}: depict_vertices match the triangulation")
    check(probe["depict_polygon"] == polygon, f"{name}: depict_polygon matches the triangle's polygon")
    error = (reproduced - location).length
    check(error < TOLERANCE, f"{name}: stored face/barycentric reproduce its location ({error:.2e})")
    hit = blender_ray_cast(clicked_pixel)
    check(hit is not None and (hit[1] - location).length < TOLERANCE,
          f"{name}: lies where Blender's ray cast through the clicked pixel {tuple(clicked_pixel)} lands "
          f"({tuple(location)} vs {hit and tuple(hit[1])})")
    # The operator is thin over surface_probe's Python API: picking the same
    # ray through that API gives the same triangle and coordinates.
    from depict import native
    from depict.operators import surface_probe
    api_hit = surface_probe.build_target(native.load(), target, bpy.context.evaluated_depsgraph_get()).pick(
        *ray_under(clicked_pixel))
    check(api_hit is not None and api_hit.face == probe["depict_face"]
          and max(abs(a - b) for a, b in zip(api_hit.barycentric, w)) < 1e-9,
          f"{name}: surface_probe.build_target(...).pick() agrees with the operator")
    axis = (probe.matrix_world.to_3x3() @ Vector((0, 0, 1))).normalized()
    check(axis.dot(hit[2]) > 0.8, f"{name}: +Z follows the surface normal (dot {axis.dot(hit[2]):.3f})")


def scenario():
    phase("Blender is up: setting up the scene")
    setup_scene()
    yield SETTLE
    targets = pick_targets()
    mouse = Mouse()
    objects_before = {o.name for o in bpy.data.objects}
    suzanne_matrix = bpy.data.objects[MESH_NAME].matrix_world.copy()

    phase("run 1: two clicks on the mesh, one off it, Enter")
    yield from mouse.move_to(targets["hover"])
    yield from mouse.press(START_KEY)
    yield from mouse.move_to(targets["first"])
    yield from mouse.press('LEFTMOUSE')
    check(len(probes()) == 1, "first click on the mesh drops a probe")
    yield from mouse.move_to(targets["second"])
    yield from mouse.press('LEFTMOUSE')
    check(len(probes()) == 2, "second click on the mesh drops a second probe")
    yield from mouse.move_to(targets["hover"])
    yield SETTLE
    screenshot("probe_hover.png")
    yield from mouse.move_to(targets["off"])
    yield from mouse.press('LEFTMOUSE')
    check(len(probes()) == 2, "a click off the mesh drops nothing")
    yield SETTLE
    screenshot("probe_miss.png")
    yield from mouse.press('RET')
    yield SETTLE

    found = probes()
    check(len(found) == 2, f"exactly two probes after Enter (found {len(found)})")
    collection = bpy.data.collections.get(PROBE_COLLECTION)
    check(collection is not None and set(collection.objects) == set(found),
          f"both probes, and nothing else, are in '{PROBE_COLLECTION}'")
    check(collection.name in bpy.context.scene.collection.children, f"'{PROBE_COLLECTION}' is in the scene")
    for probe, pixel in zip(found, (targets["first"], targets["second"])):
        check_probe(probe, pixel)
    check({o.name for o in bpy.data.objects} == objects_before | {p.name for p in found},
          "no other object was added or removed")
    check(bpy.data.objects[MESH_NAME].matrix_world == suzanne_matrix, f"{MESH_NAME} did not move")
    screenshot("probe_confirmed.png")

    saved = os.path.join(tempfile.mkdtemp(prefix="depict_gui_"), "probes.blend")
    bpy.ops.wm.save_as_mainfile(filepath=saved, copy=True)

    phase("undo: Ctrl+Z")
    yield from mouse.press('Z', ctrl=True)
    yield SETTLE
    check(probes() == [], "Ctrl+Z removes the probes")
    check(PROBE_COLLECTION not in bpy.data.collections, f"Ctrl+Z removes '{PROBE_COLLECTION}'")
    check({o.name for o in bpy.data.objects} == objects_before, "Ctrl+Z restores the scene as it was")
    screenshot("probe_undone.png")

    phase("run 2: two clicks, Esc")
    yield from mouse.press(START_KEY)
    yield from mouse.move_to(targets["first"])
    yield from mouse.press('LEFTMOUSE')
    yield from mouse.move_to(targets["second"])
    yield from mouse.press('LEFTMOUSE')
    check(len(probes()) == 2, "two probes while the tool runs")
    yield from mouse.press('ESC')
    yield SETTLE
    check(probes() == [], "Esc removes this run's probes")
    check(PROBE_COLLECTION not in bpy.data.collections, f"Esc removes the '{PROBE_COLLECTION}' it created")
    check({o.name for o in bpy.data.objects} == objects_before, "Esc leaves the scene as it was")
    screenshot("probe_cancelled.png")

    phase("run 3: one click, right click")
    yield from mouse.press(START_KEY)
    yield from mouse.move_to(targets["second"])
    yield from mouse.press('LEFTMOUSE')
    check(len(probes()) == 1, "one probe while the tool runs")
    yield from mouse.press('RIGHTMOUSE')
    yield SETTLE
    check(probes() == [] and PROBE_COLLECTION not in bpy.data.collections,
          "right click removes this run's probe and collection")

    phase("reload the copy saved after run 1")
    with override():
        bpy.ops.wm.open_mainfile(filepath=saved, load_ui=False)
    yield SETTLE
    found = probes()
    check(len(found) == 2, "the saved file has both probes")
    for probe in found:
        reproduced, _, _ = stored_location(probe)
        error = (reproduced - probe.matrix_world.translation).length
        check(error < TOLERANCE, f"{probe.name}: after reload, stored face/barycentric reproduce it ({error:.2e})")
    screenshot("probe_reloaded.png")


run(scenario(), "surface probe", WATCHDOG_SECONDS)
