"""Benchmark: Depict's initial texture placement against Blender's own UV
Unwrap (Conformal) on the same faces, in the same Blender run.

    BLENDER_USER_SCRIPTS=<staged scripts> blender --background --factory-startup \
        --python blender_scripts/bench_texture_placement.py -- [--sizes 44 99 315] [--repeat 3]

For each size n, a curved height-field grid of n x n quads, triangulated
((n + 1)^2 vertices: 2,025, 10,000 and 99,856 by default), is the patch:

  * native LSCM: depict_native.texture.free_boundary_parameterization on the
    whole grid as the patch (the free-boundary map Add Texture computes);
  * native place_texture: patch growth around the centre until a texture
    of half the grid's size fits, the LSCM map and the placement, as Add
    Texture calls it;
  * depict.add_texture: the whole operator (mesh arrays, placement, UV map,
    mask, material);
  * Blender: bpy.ops.uv.unwrap(method='CONFORMAL') with every face selected,
    timed around the operator alone (already in Edit Mode; entering Edit
    Mode is not counted).

Prints a Markdown table of the minimum wall and CPU (process) time over
--repeat runs. The Depict add-on must be installed or on BLENDER_USER_SCRIPTS.
"""

import argparse
import sys
import tempfile
import time
from pathlib import Path

import addon_utils
import bpy
import numpy as np


def parse_arguments():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    parser = argparse.ArgumentParser(prog="bench_texture_placement.py", description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[44, 99, 315], help="grid cells per side")
    parser.add_argument("--repeat", type=int, default=3)
    return parser.parse_args(argv)


def ensure_addon():
    for name in ("depict", "bl_ext.user_default.depict"):
        if name in bpy.context.preferences.addons:
            return name
    errors = []
    addon_utils.enable("depict", default_set=True, handle_error=errors.append)
    if "depict" not in bpy.context.preferences.addons:
        sys.exit(f"bench_texture_placement: the Depict add-on is not installed: {errors}")
    return "depict"


def grid(n):
    xs = np.linspace(-1.0, 1.0, n + 1)
    X, Y = np.meshgrid(xs, xs)
    V = np.column_stack([X.ravel(), Y.ravel(), 0.35 * (X.ravel() ** 2 + Y.ravel() ** 2)
                         + 0.25 * np.exp(-4.0 * ((X.ravel() - 0.3) ** 2 + Y.ravel() ** 2))])
    j, i = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    a = (j * (n + 1) + i).ravel()
    F = np.concatenate([np.column_stack([a, a + 1, a + n + 2]), np.column_stack([a, a + n + 2, a + n + 1])])
    mesh = bpy.data.meshes.new(f"grid{n}")
    mesh.vertices.add(V.shape[0])
    mesh.vertices.foreach_set("co", V.astype(np.float32).ravel())
    mesh.loops.add(F.size)
    mesh.loops.foreach_set("vertex_index", F.astype(np.int32).ravel())
    mesh.polygons.add(F.shape[0])
    mesh.polygons.foreach_set("loop_start", np.arange(0, F.size, 3, dtype=np.int32))
    mesh.polygons.foreach_set("loop_total", np.full(F.shape[0], 3, dtype=np.int32))
    mesh.update(calc_edges=True)
    obj = bpy.data.objects.new(mesh.name, mesh)
    bpy.context.collection.objects.link(obj)
    for other in bpy.context.view_layer.objects:
        other.select_set(False)
    obj.select_set(True)
    bpy.context.view_layer.objects.active = obj
    return obj


def timed(fn, repeat):
    wall, cpu = [], []
    result = None
    for _ in range(repeat):
        w0, c0 = time.perf_counter(), time.process_time()
        result = fn()
        wall.append(time.perf_counter() - w0)
        cpu.append(time.process_time() - c0)
    return min(wall) * 1e3, min(cpu) * 1e3, result


def picture(folder):
    image = bpy.data.images.new("bench_picture", 256, 128)
    path = str(Path(folder) / "bench_picture.png")
    image.filepath_raw = path
    image.file_format = 'PNG'
    image.save()
    bpy.data.images.remove(image)
    return path


def main():
    args = parse_arguments()
    name = ensure_addon()
    addon = sys.modules[name]
    core = addon.native.load()
    if core is None:
        sys.exit(addon.native.problem())
    session = sys.modules[name + ".texture.session"]
    tx = core.texture
    folder = tempfile.mkdtemp(prefix="depict-bench-")
    image_path = picture(folder)
    rows = []
    for n in args.sizes:
        bpy.ops.wm.read_homefile(use_factory_startup=True)
        obj = grid(n)
        geo = session.geometry(core, obj.data)
        faces = list(range(geo.F.shape[0]))
        centre_face = int(np.argmin(np.linalg.norm(geo.V[geo.F].mean(axis=1)[:, :2], axis=1)))
        third = np.full(3, 1.0 / 3.0)

        patch = tx.extract_patch(geo.mesh, faces)
        boundary = patch.boundary.tolist()
        lscm_wall, lscm_cpu, param = timed(lambda: tx.free_boundary_parameterization(patch.V, patch.F, boundary),
                                           args.repeat)
        place_wall, place_cpu, placement = timed(
            lambda: tx.place_texture(geo.mesh, centre_face, third, height=0.7, aspect=2.0), args.repeat)

        def add_texture():
            for layer in list(obj.data.depict_texture.layers):
                session.remove_texture(obj, layer)
            return bpy.ops.depict.add_texture(filepath=image_path, face=centre_face, barycentric=third,
                                              height=0.7, up=(0.0, 1.0, 0.0))

        add_wall, add_cpu, _ = timed(add_texture, args.repeat)

        bpy.ops.object.mode_set(mode='EDIT')
        bpy.ops.mesh.select_all(action='SELECT')
        unwrap_wall, unwrap_cpu, _ = timed(lambda: bpy.ops.uv.unwrap(method='CONFORMAL', margin=0.0),
                                          args.repeat)
        bpy.ops.object.mode_set(mode='OBJECT')
        flipped = tx.count_flipped_triangles(np.ascontiguousarray(geo.F), np.ascontiguousarray(param))
        rows.append((geo.V.shape[0], geo.F.shape[0], lscm_wall, lscm_cpu, place_wall, place_cpu,
                     placement.patch.num_vertices, add_wall, add_cpu, unwrap_wall, unwrap_cpu, flipped))
        print(f"n={n}: done", flush=True)

    print()
    print("| vertices | triangles | native LSCM (wall / CPU ms) | native place_texture (wall / CPU ms, patch "
          "vertices) | depict.add_texture (wall / CPU ms) | Blender Unwrap Conformal (wall / CPU ms) | "
          "Unwrap / LSCM (wall) |")
    print("|---|---|---|---|---|---|---|")
    for (v, f, lw, lc, pw, pc, pv, aw, ac, uw, uc, flipped) in rows:
        print(f"| {v:,} | {f:,} | {lw:.1f} / {lc:.1f} | {pw:.1f} / {pc:.1f} ({pv:,}) | {aw:.1f} / {ac:.1f} | "
              f"{uw:.1f} / {uc:.1f} | {uw / lw:.1f}x |")
        if flipped:
            print(f"  (LSCM flipped {flipped} triangles)")


main()
