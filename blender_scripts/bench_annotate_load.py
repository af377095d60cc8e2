"""Benchmark: depict.load_annotations of a very large annotated drawing (thesis ch.3 format).

    blender --background --factory-startup --python blender_scripts/bench_annotate_load.py -- [--primitives 60000]

Writes a JSON file of --primitives small ellipsoids on a grid (every tenth a
two-point cylinder, no annotations), loads it once through the operator and
prints the wall-clock and process CPU seconds of the load, and of each stage
of it (schema, scene data, native build, the part objects), with the part
count and the vertex count of the model.
"""

import argparse
import cProfile
import json
import os
import pstats
import sys
import tempfile
import time
from pathlib import Path

import bpy

sys.path.insert(0, str(Path(__file__).resolve().parent))
import bench_support  # noqa: E402


def arguments():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    parser = argparse.ArgumentParser(prog="bench_annotate_load.py")
    parser.add_argument("--primitives", type=int, default=60000)
    parser.add_argument("--profile", action="store_true", help="print the 25 costliest Python functions")
    return parser.parse_args(argv)


def drawing(count):
    side = int(count ** 0.5) + 1
    primitives = []
    for i in range(count):
        x, y = 10.0 + 20.0 * (i % side), 10.0 + 20.0 * (i // side)
        if i % 10 == 9:
            p = {"type": "cylinder", "stroke": [[x - 6.0, y], [x + 6.0, y]], "scale": 3.0}
        else:
            p = {"type": "ellipsoid", "center": [x, y], "major": 7.0, "minor": 5.0, "angle": 0.3}
        primitives.append({"id": i + 1, "name": f"p{i + 1}", **p})
    size = 20 * side
    return {"format": "depict-annotations", "version": 1, "units": "pixels",
            "drawing": {"image": "", "width": size, "height": size, "pixel_size": 0.002},
            "primitives": primitives, "annotations": []}


def main():
    args = arguments()
    addon = bench_support.ensure_addon("bench_annotate_load.py")
    model = sys.modules[addon + ".annotate.model"]
    path = os.path.join(tempfile.mkdtemp(), "large.json")
    with open(path, "w") as f:
        json.dump(drawing(args.primitives), f)
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    profile = cProfile.Profile(time.process_time) if args.profile else None  # CPU time: steadier under load
    t0, c0 = time.perf_counter(), time.process_time()
    if profile:
        profile.enable()
    result = bpy.ops.depict.load_annotations(filepath=path, setup_drawing=False)
    if profile:
        profile.disable()
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    assert result == {'FINISHED'}, result
    scene = bpy.context.scene
    objects = list(model.part_objects(scene).values()) + [o for o in (model.merged_object(scene),) if o]
    vertices = sum(len(o.data.vertices) for o in objects)
    print(f"load_annotations: {args.primitives} primitives ({os.path.getsize(path) / 1e6:.1f} MB) -> "
          f"{len(objects)} object(s), {vertices} vertices: {wall:.2f} s wall, {cpu:.2f} s CPU; "
          f"load average {os.getloadavg()[0]:.2f}")
    if profile:
        pstats.Stats(profile).sort_stats("cumulative").print_stats(25)


main()
