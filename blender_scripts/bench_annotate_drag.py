"""Benchmark: regenerating the model on a handle drag, from Python end to end (thesis ch.3, target 16 ms),
and the model's operators on a 17-part character (--model17).

    blender --background --factory-startup --python blender_scripts/bench_annotate_drag.py -- [--steps 60]
    blender --background --factory-startup --python blender_scripts/bench_annotate_drag.py -- --model17

--model17 loads a 17-part character (11 primitives, 5 mirrors; written as a
JSON file in pixels) and times, as a user meets them: depict.load_annotations,
depict.rebuild_model cold (a fresh ModelBuilder: every primitive meshed, the
parts as they were, so none is written back), after every primitive moved
(every part meshed and written back) and warm after one primitive changed,
one depict.drag_handle, depict.make_armature and depict.export_model (a 512²
bake), each the median of --repeat runs.

Builds a 10-primitive model through the scripted operators (a body
ellipsoid, a head, six limb cylinders, two ears; every part connected, so a
drag moves its attached parts too), then replays a tilt-handle drag on one
arm and a spine peel on one leg the way the Annotate tool does on every mouse
move: handles.drag() from the spec at drag start, write it into the scene
data, annotate.api.rebuild() (native ModelBuilder: only the dragged primitive is
re-meshed, the others translated) and the Blender mesh update of every part.
Prints min / median / max per mouse move (wall clock), the median process
CPU time (all threads; less sensitive to other jobs on the machine) and the
native share.
"""

import argparse
import importlib
import math
import os
import statistics
import sys
import time

import addon_utils
import bpy
import numpy as np


def arguments():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    parser = argparse.ArgumentParser(prog="bench_annotate_drag.py")
    parser.add_argument("--steps", type=int, default=60, help="mouse moves per drag")
    parser.add_argument("--model17", action="store_true", help="time the operators on a 17-part character")
    parser.add_argument("--repeat", type=int, default=5, help="runs per operator (--model17)")
    return parser.parse_args(argv)


CHARACTER = {  # pixels of a 1000 x 1000 drawing: 11 primitives and 5 mirrors (one with its chain), 17 parts
    "format": "depict-annotations", "version": 1, "units": "pixels",
    "drawing": {"image": "", "width": 1000, "height": 1000, "pixel_size": 0.004},
    "primitives": [
        {"id": 1, "name": "body", "type": "ellipsoid", "center": [500, 600], "major": 240, "minor": 170,
         "angle": 1.5708, "sheet": "long_axis"},
        {"id": 2, "name": "head", "type": "ellipsoid", "center": [500, 280], "major": 130, "minor": 115,
         "angle": 1.5708, "sheet": "long_axis"},
        {"id": 3, "name": "beak", "type": "cylinder", "stroke": [[500, 300], [500, 340], [505, 380]], "scale": 22},
        {"id": 4, "name": "eye", "type": "ellipsoid", "center": [455, 250], "major": 22, "minor": 16, "angle": 1.5708},
        {"id": 5, "name": "wing", "type": "cylinder", "stroke": [[360, 480], [300, 580], [280, 700]], "scale": 40},
        {"id": 6, "name": "leg", "type": "cylinder", "stroke": [[440, 800], [430, 880]], "scale": 30},
        {"id": 7, "name": "foot", "type": "ellipsoid", "center": [420, 900], "major": 60, "minor": 25, "angle": 0.2},
        {"id": 8, "name": "tuft", "type": "cylinder", "stroke": [[470, 160], [450, 110], [420, 80]], "scale": 12},
        {"id": 9, "name": "cheek", "type": "ellipsoid", "center": [430, 310], "major": 30, "minor": 22, "angle": 0},
        {"id": 10, "name": "belly", "type": "ellipsoid", "center": [500, 640], "major": 170, "minor": 120,
         "angle": 1.5708},
        {"id": 11, "name": "tail", "type": "cylinder", "stroke": [[520, 820], [560, 870], [600, 900]], "scale": 25}
    ],
    "annotations": [
        {"type": "connection", "first": 1, "second": 2, "curve": [[440, 380], [500, 390], [560, 380]]},
        {"type": "connection", "first": 2, "second": 3, "curve": [[500, 320]]},
        {"type": "connection", "first": 2, "second": 4, "curve": [[455, 250]], "second_side": "back"},
        {"type": "connection", "first": 1, "second": 5, "curve": [[350, 500]]},
        {"type": "connection", "first": 1, "second": 6, "curve": [[440, 805]]},
        {"type": "connection", "first": 6, "second": 7, "curve": [[430, 885]]},
        {"type": "connection", "first": 2, "second": 8, "curve": [[468, 162]]},
        {"type": "connection", "first": 2, "second": 9, "curve": [[430, 310]], "second_side": "back"},
        {"type": "connection", "first": 1, "second": 10, "curve": [[500, 640]], "second_side": "back"},
        {"type": "connection", "first": 1, "second": 11, "curve": [[522, 818]]},
        {"type": "mirror", "sheet_owner": 2, "primitive": 4},
        {"type": "mirror", "sheet_owner": 1, "primitive": 5},
        {"type": "mirror", "sheet_owner": 1, "primitive": 6},
        {"type": "mirror", "sheet_owner": 2, "primitive": 8},
        {"type": "mirror", "sheet_owner": 2, "primitive": 9}
    ]
}


def timed(run, repeat):
    """Median and minimum wall-clock ms of `repeat` calls of run(), and the median process CPU ms (all
    threads: steadier than the wall clock when other jobs hold the cores)."""
    ms, cpu = [], []
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        run()
        ms.append(1000 * (time.perf_counter() - t0))
        cpu.append(1000 * (time.process_time() - c0))
    return statistics.median(ms), min(ms), statistics.median(cpu)


def model17(addon, an, repeat):
    import json
    import tempfile
    model = importlib.import_module(addon + ".annotate.model")
    folder = tempfile.mkdtemp()
    path = os.path.join(folder, "character17.json")
    with open(path, "w") as f:
        json.dump(CHARACTER, f)
    scene = bpy.context.scene
    ok = {'FINISHED'}

    def load():
        for obj in list(bpy.data.objects):
            bpy.data.objects.remove(obj)
        assert bpy.ops.depict.load_annotations(filepath=path) == ok

    rows = [("load_annotations", timed(load, repeat))]
    parts = len(model.part_objects(scene))
    triangles = sum(len(o.data.polygons) for o in model.part_objects(scene).values())

    def cold():
        model.builder(an, scene).clear()
        assert bpy.ops.depict.rebuild_model() == ok

    rows.append(("rebuild_model, cold (every primitive meshed, no part changed)", timed(cold, repeat)))
    step = [0.0]

    def every():  # every primitive moved: each one meshed again and every part written back
        step[0] = 0.002 - step[0]
        for item in model.settings(scene).primitives:
            d = model.primitive_dict(item)
            model.set_primitive(item, model.shifted(d, (0.002 if step[0] else -0.002, 0.0)))
        assert bpy.ops.depict.rebuild_model() == ok

    rows.append(("rebuild_model, every primitive moved (every part written)", timed(every, repeat)))
    tilt = [0.0]

    def warm():  # one primitive changed: the wing's tilt
        tilt[0] = 0.3 - tilt[0]
        _i, item = model.find_primitive(scene, 5)
        item["tilt_handles"] = [0.0, tilt[0], 1.0, tilt[0]]
        assert bpy.ops.depict.rebuild_model() == ok

    rows.append(("rebuild_model, one primitive changed", timed(warm, repeat)))
    centre = [model.primitive_dict(model.find_primitive(scene, 9)[1])["center"]]

    def drag():
        centre[0] = [centre[0][0] + 0.002, centre[0][1]]
        assert bpy.ops.depict.drag_handle(primitive_id=9, handle='MOVE', target=tuple(centre[0])) == ok

    rows.append(("drag_handle (cheek centre)", timed(drag, repeat)))
    rows.append(("make_armature", timed(lambda: bpy.ops.depict.make_armature(), repeat)))
    glb = os.path.join(folder, "character17.glb")
    rows.append(("export_model (512² bake)",
                 timed(lambda: bpy.ops.depict.export_model(filepath=glb, resolution=512), repeat)))
    print(f"model17: {len(CHARACTER['primitives'])} primitives -> {parts} parts, {triangles} triangles; "
          f"load average {os.getloadavg()[0]:.2f}; wall median / min, CPU median of {repeat} runs")
    for label, (median, low, cpu) in rows:
        print(f"  {label}: {median:.1f} / {low:.1f} ms (CPU {cpu:.1f} ms)")


def pts(P):
    return [{"name": "", "co": (float(x), float(y))} for x, y in np.asarray(P, dtype=np.float64)]


def refs(ids):
    return [{"name": "", "primitive": i, "t": 0.0} for i in ids]


def line(a, b, n=30):
    t = np.linspace(0.0, 1.0, n)[:, None]
    return (1 - t) * np.asarray(a, float) + t * np.asarray(b, float)


def ellipse(c, a, b, n=48):
    s = np.linspace(0.0, 2 * math.pi, n, endpoint=False)
    return np.stack([c[0] + a * np.cos(s), c[1] + b * np.sin(s)], axis=1)


def build_model():
    ops = bpy.ops.depict
    ops.add_ellipsoid(points=pts(ellipse((500, 560), 150, 200)), name="body")             # 1
    ops.add_ellipsoid(points=pts(ellipse((500, 290), 110, 95)), name="head")              # 2
    ops.add_cylinder(points=pts(line((400, 450), (220, 600))), name="arm_l")              # 3
    ops.add_cylinder(points=pts(line((220, 600), (170, 760))), name="forearm_l")          # 4
    ops.add_cylinder(points=pts(line((600, 450), (780, 600))), name="arm_r")              # 5
    ops.add_cylinder(points=pts(line((780, 600), (830, 760))), name="forearm_r")          # 6
    ops.add_cylinder(points=pts(line((440, 700), (420, 930))), name="leg_l")              # 7
    ops.add_cylinder(points=pts(line((560, 700), (580, 930))), name="leg_r")              # 8
    ops.add_ellipsoid(points=pts(ellipse((430, 215), 40, 32)), name="ear_l")              # 9
    ops.add_ellipsoid(points=pts(ellipse((570, 215), 40, 32)), name="ear_r")              # 10
    for a, b, at in ((1, 2, (500, 372)), (1, 3, (390, 460)), (3, 4, (225, 600)), (1, 5, (610, 460)),
                     (5, 6, (775, 600)), (1, 7, (440, 710)), (1, 8, (560, 710)), (2, 9, (440, 225)),
                     (2, 10, (560, 225))):
        ops.add_annotation(kind='CONNECTION', refs=refs([a, b]), curve=pts([at]))
    assert len(bpy.context.scene.depict_annotate.primitives) == 10


def drag(addon, an, pid, kind, targets):
    model = importlib.import_module(addon + ".annotate.model")
    handles = importlib.import_module(addon + ".annotate.handles")
    api = importlib.import_module(addon + ".annotate.api")
    scene = bpy.context.scene
    index, item = model.find_primitive(scene, pid)
    start = model.primitive_dict(item)
    builder = model.builder(an, scene)
    times, cpu, natives = [], [], []
    for target in targets:
        t0, c0 = time.perf_counter(), time.process_time()
        q = handles.drag(an, start, kind, 0, 0, 0.5, target)
        model.set_primitive(model.settings(scene).primitives[index], q)
        result, _ = api.rebuild(an, scene)
        times.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)  # the whole process: Blender's and the surface threads
        natives.append(builder.surfaces_generated)
    return times, cpu, natives


def main():
    args = arguments()
    name = "depict"
    if name not in bpy.context.preferences.addons:
        addon_utils.enable(name, default_set=True, handle_error=None)
    addon = importlib.import_module(name)
    an = addon.native.load().annotate
    if args.model17:
        model17(name, an, args.repeat)
        return
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    build_model()
    model = importlib.import_module(name + ".annotate.model")
    s = bpy.context.scene.depict_annotate
    result, _ = importlib.import_module(name + ".annotate.api").rebuild(an, bpy.context.scene)
    faces = sum(len(p.F) for p in result.parts)
    print(f"model: {len(s.primitives)} primitives, {len(result.parts)} parts, {faces} triangles; "
          f"surface threads {model.builder(an, bpy.context.scene).options.threads}; "
          f"load average {os.getloadavg()[0]:.2f}")

    arm = model.primitive_dict(model.find_primitive(bpy.context.scene, 3)[1])
    a0, a1 = np.array(arm["spine"][0]), np.array(arm["spine"][1])
    T = (a1 - a0) / np.linalg.norm(a1 - a0)
    s0 = arm["scale_handles"][0]["scale"]
    tilt_targets = [a0 - T * s0 * 0.9 * k / args.steps for k in range(1, args.steps + 1)]
    leg = model.primitive_dict(model.find_primitive(bpy.context.scene, 7)[1])
    mid = np.array(leg["spine"][len(leg["spine"]) // 2])
    peel_targets = [mid + np.array([0.15, 0.0]) * k / args.steps for k in range(1, args.steps + 1)]

    # Native share: the ModelBuilder alone on the same edits.
    for label, pid, kind, targets in (("tilt handle (arm)", 3, "TILT", tilt_targets),
                                      ("spine peel (leg)", 7, "SPINE", peel_targets)):
        times, cpu, generated = drag(name, an, pid, kind, targets)
        native_times = []
        handles = importlib.import_module(name + ".annotate.handles")
        schema = importlib.import_module(name + ".annotate.schema")
        data = model.read(bpy.context.scene)
        builder = an.ModelBuilder()
        builder.build(schema.to_native(an, data))
        index = [p["id"] for p in data["primitives"]].index(pid)
        start = data["primitives"][index]
        for target in targets:
            data["primitives"][index] = handles.drag(an, start, kind, 0, 0, 0.5, target)
            t0 = time.perf_counter()
            builder.build(schema.to_native(an, data))
            native_times.append(time.perf_counter() - t0)
        ms = [1000 * t for t in times]
        nms = [1000 * t for t in native_times]
        print(f"{label}: {len(ms)} moves, end to end min {min(ms):.2f} / median {statistics.median(ms):.2f} / "
              f"max {max(ms):.2f} ms (process CPU median {1000 * statistics.median(cpu):.2f} ms); "
              f"native ModelBuilder.build median {statistics.median(nms):.2f} ms; "
              f"surfaces re-meshed per move: {generated[-1]}")


main()
