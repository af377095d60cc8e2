"""Benchmark: regenerating the model on a handle drag, from Python end to end (thesis ch.3, issue target 16 ms).

    blender --background --factory-startup --python blender_scripts/bench_annotate_drag.py -- [--steps 60]

Builds a 10-primitive model through the scripted operators (a body
ellipsoid, a head, six limb cylinders, two ears; every part connected, so a
drag moves its attached parts too), then replays a tilt-handle drag on one
arm and a spine peel on one leg the way the Annotate tool does on every mouse
move: handles.drag() from the spec at drag start, write it into the scene
data, model.rebuild() (native ModelBuilder: only the dragged primitive is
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
    return parser.parse_args(argv)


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
    scene = bpy.context.scene
    index, item = model.find_primitive(scene, pid)
    start = model.primitive_dict(item)
    builder = model.builder(an, scene)
    times, cpu, natives = [], [], []
    for target in targets:
        t0, c0 = time.perf_counter(), time.process_time()
        q = handles.drag(an, start, kind, 0, 0, 0.5, target)
        model.set_primitive(model.settings(scene).primitives[index], q)
        result, _ = model.rebuild(an, scene)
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
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    build_model()
    model = importlib.import_module(name + ".annotate.model")
    s = bpy.context.scene.depict_annotate
    result, _ = model.rebuild(an, bpy.context.scene)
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
