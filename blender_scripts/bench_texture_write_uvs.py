"""Benchmark: what a Deform drag pays per mouse move on a real mesh, the
native solve (move_live_constraint) against showing it in Blender's UV map
(write_uvs), through the Python API (texture/api.py).

    BLENDER_USER_SCRIPTS=<staged scripts> blender --background --factory-startup \
        --python blender_scripts/bench_texture_write_uvs.py -- [--mesh bunny] [--moves 50] [--repeat 5]

The mesh is one of tests/real_data.py's (bunny: 37,706 vertices, 75,408
triangles, from libcgal-demo's data). A texture of 0.3 of the bounding
diagonal is added at the vertex nearest to the mesh's centroid; one live
constraint is then dragged over ``--moves`` surface points, and each move is
timed: the solve, then write_uvs. Prints a Markdown table of the median and
minimum per move (wall and CPU ms) over --repeat drags.
"""

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

import bpy
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_support import ensure_addon, real_data, real_object  # noqa: E402


def parse_arguments():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    parser = argparse.ArgumentParser(prog="bench_texture_write_uvs.py", description=__doc__.splitlines()[0])
    parser.add_argument("--mesh", default="bunny", choices=sorted(real_data.CGAL_MESHES))
    parser.add_argument("--moves", type=int, default=50)
    parser.add_argument("--repeat", type=int, default=5)
    return parser.parse_args(argv)


def picture(folder):
    image = bpy.data.images.new("bench_picture", 512, 512)
    path = str(Path(folder) / "bench_picture.png")
    image.filepath_raw = path
    image.file_format = 'PNG'
    image.save()
    bpy.data.images.remove(image)
    return path


def main():
    args = parse_arguments()
    name = ensure_addon("bench_texture_write_uvs")
    session = sys.modules[name + ".texture.api"]
    bpy.ops.wm.read_homefile(use_factory_startup=True)
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    obj = real_object(args.mesh)
    V = np.array([v.co for v in obj.data.vertices])
    centre = session.surface_point_near(obj, V.mean(axis=0))
    path = picture(tempfile.mkdtemp(prefix="depict-bench-"))
    result = bpy.ops.depict.add_texture(filepath=path, face=centre.face, barycentric=centre.barycentric)
    if result != {'FINISHED'}:
        sys.exit("bench_texture_write_uvs: Add Texture failed")
    live = session.get_session(obj)
    patch_vertices = live.patch.num_vertices
    start = live.geometry.positions([centre])[0]
    extent = np.ptp(live.geometry.V[live.patch_vertices], axis=0)
    path_points = [session.surface_point_near(obj, start + 0.15 * extent * t * np.array([1.0, 0.5, 0.0]))
                   for t in np.linspace(0.0, 1.0, args.moves)]
    solve_wall, solve_cpu, write_wall, write_cpu = [], [], [], []
    for _ in range(args.repeat):
        handle = live.begin_live_constraint(centre)
        for point in path_points:
            w0, c0 = time.perf_counter(), time.process_time()
            live.move_live_constraint(handle, point)
            w1, c1 = time.perf_counter(), time.process_time()
            live.write_uvs()
            w2, c2 = time.perf_counter(), time.process_time()
            solve_wall.append(w1 - w0)
            solve_cpu.append(c1 - c0)
            write_wall.append(w2 - w1)
            write_cpu.append(c2 - c1)
        live.cancel_live_constraint(handle)
    live.revert()

    def ms(values):
        return f"{1e3 * statistics.median(values):.2f} / {1e3 * min(values):.2f}"

    loops = len(obj.data.loops)
    print()
    print(f"{args.mesh}: {len(obj.data.vertices):,} vertices, {loops:,} loops, patch {patch_vertices:,} vertices; "
          f"{args.moves} moves x {args.repeat} drags")
    print("| per move | wall ms (median / min) | CPU ms (median / min) |")
    print("|---|---|---|")
    print(f"| move_live_constraint (solve) | {ms(solve_wall)} | {ms(solve_cpu)} |")
    print(f"| write_uvs | {ms(write_wall)} | {ms(write_cpu)} |")


main()
