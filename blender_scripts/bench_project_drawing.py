"""Benchmark: Colours from Drawing (depict.project_drawing) on the main job's teddy bear, in Blender.

    blender --background --factory-startup --python blender_scripts/bench_project_drawing.py -- [--repeat 5]

Loads blender_scripts/data/drawings/teddy_bear.json (377 x 432 drawing, 20
parts) once, then runs the operator --repeat times (each run replaces the
last one's layers) and prints the median and minimum wall time of the whole
operator (the number in docs/performance.md, "Structured annotations").
"""

import argparse
import statistics
import sys
import time
from pathlib import Path

import addon_utils
import bpy

TEDDY = Path(__file__).resolve().parent / "data" / "drawings" / "teddy_bear.json"


def arguments():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5, help="runs of the operator")
    return parser.parse_args(argv)


def main():
    args = arguments()
    addon_utils.enable("depict", default_set=True)
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    if bpy.ops.depict.load_annotations(filepath=str(TEDDY)) != {'FINISHED'}:
        sys.exit("bench_project_drawing: the teddy bear did not load")
    parts = len([o for o in bpy.context.scene.depict_annotate.collection.objects if o.type == 'MESH'])
    times = []
    for _ in range(args.repeat):
        start = time.perf_counter()
        if bpy.ops.depict.project_drawing() != {'FINISHED'}:
            sys.exit("bench_project_drawing: depict.project_drawing failed")
        times.append(time.perf_counter() - start)
    print(f"bench_project_drawing: {parts} parts, {args.repeat} runs: median {statistics.median(times) * 1e3:.0f} ms, "
          f"min {min(times) * 1e3:.0f} ms", flush=True)


main()
