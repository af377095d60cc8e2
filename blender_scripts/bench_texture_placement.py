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

A second table gives what a modal tool pays per mouse move through the
Python API (texture/api.py): one live-constraint move (the native solve
with its bookkeeping), write_uvs (showing it in the UV map), one airbrush
dab without the image upload, and flush_mask (the upload).

Prints Markdown tables of the minimum wall and CPU (process) time over
--repeat runs. The Depict add-on must be installed or on BLENDER_USER_SCRIPTS.
"""

import argparse
import sys
import tempfile
import time
from pathlib import Path

import bpy
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_support import ensure_addon  # noqa: E402


def parse_arguments():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    parser = argparse.ArgumentParser(prog="bench_texture_placement.py", description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[44, 99, 315], help="grid cells per side")
    parser.add_argument("--repeat", type=int, default=3)
    return parser.parse_args(argv)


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
    image = bpy.data.images.new("bench_picture", 2048, 1024)
    path = str(Path(folder) / "bench_picture.png")
    image.filepath_raw = path
    image.file_format = 'PNG'
    image.save()
    bpy.data.images.remove(image)
    return path


def main():
    args = parse_arguments()
    name = ensure_addon("bench_texture_placement")
    addon = sys.modules[name]
    core = addon.native.load()
    if core is None:
        sys.exit(addon.native.problem())
    session = sys.modules[name + ".texture.api"]
    images = sys.modules[name + ".texture.images"]
    tx = core.texture
    folder = tempfile.mkdtemp(prefix="depict-bench-")
    image_path = picture(folder)
    rows, api_rows = [], []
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

        # Per mouse move through the Python API (what a Deform tool pays): move one
        # live constraint (native solve + bookkeeping), then show it (write_uvs).
        live = session.get_session(obj)
        centre = live.geometry.positions([session.SurfacePoint.of(centre_face, third)])[0]
        targets = [session.surface_point_near(obj, centre + (0.02 * k, 0.01 * k, 0.0)) for k in range(1, 11)]
        handle = live.begin_live_constraint(session.SurfacePoint.of(centre_face, third))
        move_wall, move_cpu, _ = timed(lambda: [live.move_live_constraint(handle, t) for t in targets], args.repeat)
        write_wall, write_cpu, _ = timed(live.write_uvs, args.repeat)
        live.cancel_live_constraint(handle)
        dab = session.SurfacePoint.of(centre_face, third)
        dab_wall, dab_cpu, _ = timed(lambda: live.airbrush_dab(dab, 0.05, 0.01, write=False), args.repeat)
        pixels = live.mask_pixels()
        flush_wall, flush_cpu, _ = timed(lambda: images.write_pixels(live.layer.mask, pixels), args.repeat)
        mask_size = tuple(live.layer.mask.size)
        live.revert()
        api_rows.append((geo.V.shape[0], live.patch.num_vertices, move_wall / 10, move_cpu / 10, write_wall,
                         write_cpu, dab_wall, dab_cpu, flush_wall, flush_cpu, mask_size))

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
    print()
    print("| mesh vertices | patch vertices | move_live_constraint (wall / CPU ms) | write_uvs (wall / CPU ms) | "
          "airbrush_dab, no upload (wall / CPU ms) | flush_mask (wall / CPU ms; mask size) |")
    print("|---|---|---|---|---|---|")
    for (v, pv, mw, mc, ww, wc, dw, dc, fw, fc, size) in api_rows:
        print(f"| {v:,} | {pv:,} | {mw:.2f} / {mc:.2f} | {ww:.2f} / {wc:.2f} | {dw:.2f} / {dc:.2f} | "
              f"{fw:.2f} / {fc:.2f}; {size[0]} x {size[1]} |")


main()
