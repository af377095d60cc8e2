"""Every Depict operator, called with NaN, inf, huge, and out-of-range numbers (floats,
integers at the int32 extremes, every item of each enum) and with empty or unwritable
paths, answers with one report, never a raw traceback, a freeze or a bake larger than
memory, and either changes nothing or leaves finite data.

The scene: a curved grid with one Depict texture, active, under the scene
camera, so that the texture, shading and mesh operators get past poll();
an operator whose poll() fails here is skipped for that value. One test
per operator, each property poked alone, the others at their defaults.
"""

import json
import math

import bpy
import numpy as np
import pytest

from mesh_state import assert_unchanged, snapshot
from test_texture_support import curved_grid, point_above, write_image

FLOATS = [math.nan, math.inf]
# Blender clamps an integer to its property's hard range: these become the
# range's ends (an index past every element, a largest texture or bake).
INTS = [-(2 ** 31), 2 ** 31 - 1]
# Every value of a range this small (a margin in pixels, bones per spine)
# is legitimate work, not bad input.
SMALL_RANGE = 64
# Free memory the bakes are measured against here, so that the largest
# bake is refused at once rather than run for a quarter of an hour.
FREE_MEMORY = 2 ** 30
PATHS = ["", "/proc/depict/unwritable/x.glb"]
# Interactive tools (modal, invoke only) and ones that open windows or menus.
SKIPPED = {"texture_blend", "texture_deform", "texture_glue", "texture_place", "texture_radius",
           "texture_brush_modifier", "touch_texture", "touch_refresh_devices", "annotate_stroke", "annotate_context_menu",
           "shading_draw", "shading_second_view", "pick_sections"}


# Raw tracebacks still to be turned into reports.
KNOWN = {}


def depict_operators():
    import addon_utils
    addon_utils.enable("depict", default_set=True)
    return [pytest.param(name, marks=pytest.mark.xfail(reason=KNOWN[name], strict=False)) if name in KNOWN else name
            for name in sorted(dir(bpy.ops.depict)) if name not in SKIPPED]


def pokes(operator):
    """(property, value) pairs: each number property and each path with every bad value."""
    rna = getattr(bpy.ops.depict, operator).get_rna_type()
    for p in rna.properties:
        if p.identifier == "rna_type" or p.is_readonly:
            continue
        length = getattr(p, "array_length", 0)
        if p.type == 'FLOAT':
            for x in FLOATS:
                yield p.identifier, (x,) * length if length else x
        elif p.type == 'INT' and p.hard_max - p.hard_min > SMALL_RANGE:
            for x in INTS:
                if min(max(x, p.hard_min), p.hard_max) != p.default:
                    yield p.identifier, (x,) * length if length else x
        elif p.type == 'ENUM' and not p.is_enum_flag:
            for item in p.enum_items:
                if item.identifier != p.default:
                    yield p.identifier, item.identifier
        elif p.type == 'STRING' and p.subtype in ('FILE_PATH', 'DIR_PATH') or p.identifier == "filepath":
            for x in PATHS:
                yield p.identifier, x


# Two ellipsoids (ids 1 and 2), so that the operators on one part reach
# their deeper checks: each operator with a primitive_id runs on part 1
# unless that is the property poked. (The others run without a model:
# Make One Surface on one is seconds of legitimate work per value.)
MODEL = {"format": "depict-annotations", "version": 1,
         "drawing": {"image": "", "width": 200, "height": 100, "pixel_size": 0.01},
         "primitives": [{"id": 1, "type": "ellipsoid", "center": [0.0, 0.0], "major": 0.6, "minor": 0.3},
                        {"id": 2, "type": "ellipsoid", "center": [0.5, 0.2], "major": 0.25, "minor": 0.2}],
         "annotations": []}
BASELINE = {"primitive_id": 1}


def scene(tmp_path, with_model=False):
    if with_model:
        model = tmp_path / "model.json"
        model.write_text(json.dumps(MODEL), encoding="utf-8")
        assert bpy.ops.depict.load_annotations(filepath=str(model), setup_drawing=False) == {'FINISHED'}
    obj = curved_grid(8)
    face, bary = point_above(obj, 0.0, 0.0)
    picture = write_image(tmp_path / "picture.png", 16, 16)
    assert bpy.ops.depict.add_texture(filepath=str(picture), face=face, barycentric=bary, height=0.8) == {'FINISHED'}
    scene = bpy.context.scene
    scene.camera.location = (0.0, 0.0, 5.0)
    scene.camera.rotation_euler = (0.0, 0.0, 0.0)
    return obj


def meshes():
    return {o.name: snapshot(o.data) for o in bpy.data.objects if o.type == 'MESH'}


def finite(states):
    for state in states.values():
        arrays = [state["positions"]] + list(state["uv"].values())
        arrays += [v[2] for v in state["attributes"].values() if v[2].dtype.kind == "f"]
        if not all(np.isfinite(a).all() for a in arrays):
            return False
    return True


@pytest.mark.parametrize("operator", depict_operators())
def test_bad_numbers_get_one_report(addon, tmp_path, monkeypatch, operator):
    monkeypatch.setattr(addon.texture.bake, "available_memory", lambda: FREE_MEMORY)
    call = getattr(bpy.ops.depict, operator)
    baseline = {key: v for key, v in BASELINE.items() if key in call.get_rna_type().properties.keys()}
    failures = []
    for prop, value in pokes(operator):
        bpy.ops.wm.read_homefile(use_factory_startup=True)
        scene(tmp_path, with_model=bool(baseline))
        if not call.poll():
            continue
        before = meshes()
        arguments = dict(baseline, **{prop: value})
        try:
            result = call('EXEC_DEFAULT', **arguments)
        except RuntimeError as error:
            message = str(error)
            if "Traceback" in message:
                cause = [line for line in message.strip().splitlines() if not line.startswith("Location:")][-1]
                failures.append(f"{prop}={value!r}: {cause.strip()}")
            result = {'CANCELLED'}
        except (TypeError, ValueError, OverflowError):
            continue  # Blender refused the value itself, before the operator ran
        if result == {'CANCELLED'}:
            after = meshes()
            try:
                assert before.keys() == after.keys(), f"objects {sorted(before)} became {sorted(after)}"
                for name, state in before.items():
                    assert_unchanged(state, after[name])
            except AssertionError as error:
                failures.append(f"{prop}={value!r}: refused but changed the scene ({error})")
        elif not finite(meshes()):
            failures.append(f"{prop}={value!r}: {result} with non-finite data on the mesh")
    assert not failures, "\n".join(failures)


def test_a_bake_larger_than_free_memory_is_refused_before_it_starts(addon, tmp_path, monkeypatch):
    monkeypatch.setattr(addon.texture.bake, "available_memory", lambda: FREE_MEMORY)
    obj = scene(tmp_path)
    images = len(bpy.data.images)
    before = snapshot(obj.data)
    with pytest.raises(RuntimeError, match=r"8192×8192 bake needs about 12.5 GB .* 1.0 GB is free: "
                                           r"choose a resolution of 2048 or less"):
        bpy.ops.depict.bake_textures(resolution=8192)
    assert_unchanged(before, snapshot(obj.data))
    assert len(bpy.data.images) == images
    assert addon.texture.bake.MAX_RESOLUTION ** 2 * addon.texture.bake.BAKE_BYTES_PER_PIXEL < 16 * 2 ** 30
