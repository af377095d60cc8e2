"""Benchmark: one touch frame through the add-on's dispatcher, in Blender.

    blender --background --factory-startup --python blender_scripts/bench_touch_dispatch.py -- \
        [--grid 48] [--frames 60] [--fingers 1 2 10]

What depict.touch_texture does per frame on its timer after poll_frames():
TouchDispatcher.feed maps each finger to region pixels, picks the surface
point under it, moves every live constraint in one solve and writes the UV
map. Frames come from the native SlotStateMachine fed with scripted
protocol-B events (the helpers of tests/blender/test_touch_dispatch.py, so
the benchmark and the tests drive the dispatcher the same way) on a curved
grid with a texture; the fingers land, then move together for --frames
frames. Prints the median and maximum time per feed() for each finger
count (the numbers in docs/performance.md, "Multi-touch").
"""

import argparse
import importlib
import statistics
import sys
import tempfile
import time
from pathlib import Path

import addon_utils
import bpy

TESTS = Path(__file__).resolve().parent.parent / "tests" / "blender"
sys.path.insert(0, str(TESTS))
from test_texture_support import curved_grid, point_above, write_image  # noqa: E402
from test_touch_dispatch import SCREEN, Rig, Script  # noqa: E402


def arguments():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grid", type=int, default=48, help="quads per side of the curved grid")
    parser.add_argument("--frames", type=int, default=60, help="frames of moving fingers per run")
    parser.add_argument("--fingers", type=int, nargs="+", default=(1, 2, 10))
    return parser.parse_args(argv)


def textured_grid(n, folder):
    obj = curved_grid(n, name="Bench")
    face, bary = point_above(obj, 0.0, 0.0)
    picture = write_image(Path(folder) / "bench.png", 64, 32)
    result = bpy.ops.depict.add_texture(filepath=picture, face=face, barycentric=bary, height=1.2,
                                        up=(0.0, 1.0, 0.0))
    if result != {'FINISHED'}:
        sys.exit(f"bench_touch_dispatch: add_texture returned {result}")
    return obj


def run(rig, obj, fingers, frames):
    """Median and maximum seconds per feed() while ``fingers`` fingers move together."""
    bpy.ops.ed.undo_push(message="before the run")
    dispatcher = rig.dispatcher(obj, mode='DEFORM')
    machine = rig.touch.SlotStateMachine(SCREEN)
    script = Script(rig.touch)
    starts = [(-0.35 + 0.7 * k / max(fingers - 1, 1), 0.05 * (k % 3)) for k in range(fingers)]
    for k, (x, y) in enumerate(starts):
        script.down(k, rig.raw_at(obj, x, y))
    script.frame()
    for f in machine.feed_events(script.take()):
        dispatcher.feed(f)
    times = []
    for step in range(1, frames + 1):
        for k, (x, y) in enumerate(starts):
            script.move(k, rig.raw_at(obj, x + 0.002 * step, y + 0.001 * step))
        script.frame()
        for f in machine.feed_events(script.take()):
            start = time.perf_counter()
            dispatcher.feed(f)
            times.append(time.perf_counter() - start)
    for k in range(fingers):
        script.up(k)
    script.frame()
    for f in machine.feed_events(script.take()):
        dispatcher.feed(f)
    return statistics.median(times), max(times)


def main():
    args = arguments()
    addon_utils.enable("depict", default_set=True)
    addon = importlib.import_module("depict")
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    bpy.context.view_layer.update()
    with tempfile.TemporaryDirectory() as folder:
        obj = textured_grid(args.grid, folder)
        rig = Rig(addon)
        patch = len(rig.ts.get_session(obj).patch_vertices)
        print(f"bench_touch_dispatch: {args.grid} x {args.grid} grid ({len(obj.data.loops)} loops), "
              f"texture patch of {patch} vertices, {args.frames} frames per run")
        for fingers in args.fingers:
            median, worst = run(rig, obj, fingers, args.frames)
            print(f"  {fingers:2d} finger(s) moving: median {median * 1e3:.2f} ms, max {worst * 1e3:.2f} ms per frame")


main()
