"""Benchmark: Depict's mesh and texture operators on a mesh of about a
million triangles, a real scan subdivided at run time.

    BLENDER_USER_SCRIPTS=<staged scripts> blender --background --factory-startup \
        --python blender_scripts/bench_large_mesh.py -- [--mesh human] [--levels 2] [--pins 3] [--height 0.05]

On Blender 4.2+ as PyPI's bpy module, with the extension package:

    DEPICT_EXTENSION_ZIP=build/dist/depict-0.1.0.zip .venv-bpy/5.3/bin/python \
        blender_scripts/run_with_bpy.py blender_scripts/bench_large_mesh.py -- --pins 10

The scan (tests/real_data.py) gets a Simple subdivision of --levels levels,
applied: the human's 35k triangles become 420k quads, 840k loop triangles.
Timed, each operator as a script calls it (wall time):

  * depict.analyze_mesh;
  * depict.add_texture of a 64 x 64 picture, --height of the mesh's height,
    at a surface point near the front of the scan (a thousand pins need a
    picture that covers a thousand front triangles: --height 0.4);
  * depict.add_pin at --pins triangles inside the picture, each with a
    corner of its own (the median per pin over blocks of pins: how the cost grows
    with the pins already there), then depict.move_pin of the last pin to
    another such triangle;
  * depict.glue_texture of an 8-point stroke along the picture's bottom edge,
    brush radius 0.01 of the mesh's height.

Prints a Markdown table. The Depict add-on must be installed or on
BLENDER_USER_SCRIPTS.
"""

import argparse
import importlib
import sys
import tempfile
import time
from pathlib import Path

import bpy
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_support import ensure_addon, real_object  # noqa: E402


def parse_arguments():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    parser = argparse.ArgumentParser(prog="bench_large_mesh.py", description=__doc__.splitlines()[0])
    parser.add_argument("--mesh", default="human")
    parser.add_argument("--levels", type=int, default=2)
    parser.add_argument("--pins", type=int, default=3)
    parser.add_argument("--height", type=float, default=0.05)
    return parser.parse_args(argv)


def subdivided(name, levels):
    obj = real_object(name)
    if levels == 0:
        obj.data.calc_loop_triangles()
        return obj
    modifier = obj.modifiers.new("Subdivide", 'SUBSURF')
    modifier.subdivision_type = 'SIMPLE'
    modifier.levels = modifier.render_levels = levels
    with bpy.context.temp_override(object=obj, active_object=obj):
        bpy.ops.object.modifier_apply(modifier=modifier.name)
    obj.data.calc_loop_triangles()
    return obj


def loop_triangles(mesh):
    F = np.empty(len(mesh.loop_triangles) * 3, np.int32)
    mesh.loop_triangles.foreach_get("vertices", F)
    return F.reshape(-1, 3)


def front_triangle(obj):
    """(the loop triangle nearest the scan's front, its -y side, the mesh's height)."""
    mesh = obj.data
    V = np.empty(len(mesh.vertices) * 3)
    mesh.vertices.foreach_get("co", V)
    V = V.reshape(-1, 3)
    C = V[loop_triangles(mesh)].mean(axis=1)
    centre = V.mean(axis=0)
    front = C[:, 1] - 10.0 * np.hypot(C[:, 0] - centre[0], C[:, 2] - centre[2])
    return int(np.argmin(front)), float(np.ptp(V[:, 2]))


def pin_blocks(count):
    """(first, last) pin numbers of the table's rows: 1, 2, 3, then 4–10, 11–100, 101–500, 501–1000."""
    blocks, first = [], 1
    for last in (1, 2, 3, 10, 100, 500, 1000, 10000):
        if first > count:
            break
        blocks.append((first, min(last, count)))
        first = last + 1
    return blocks


def pin_faces(session, count):
    """``count`` triangles of the texture's patch inside the picture, in random order, each with a
    corner that no triangle before it has and that is off the patch boundary: pins there are
    independent (each constraint row reaches a vertex the rows before it do not)."""
    P, uv = session.patch, session.uv()
    centres = uv[P.F].mean(axis=1)
    inside = np.flatnonzero(np.all((centres > 0.02) & (centres < 0.98), axis=1))
    used = np.zeros(P.num_vertices, bool)
    used[np.asarray(P.boundary)] = True
    chosen = []
    for f in np.random.default_rng(1).permutation(inside):
        if not used[P.F[f]].all():
            used[P.F[f]] = True
            chosen.append(int(P.faces[f]))
            if len(chosen) == count:
                return chosen
    sys.exit(f"bench_large_mesh.py: the picture covers room for {len(chosen)} pins, not {count}: "
             "raise --height or --levels")


def glue_faces(session, count=8):
    """``count`` triangles of the texture's patch along the picture's bottom edge (v = 0.1), left to
    right: a glue brush stroke across the picture that keeps clear of the pins' middle."""
    P, uv = session.patch, session.uv()
    centres = uv[P.F].mean(axis=1)
    faces = []
    for u in np.linspace(0.1, 0.9, count):
        faces.append(int(P.faces[np.argmin(np.hypot(centres[:, 0] - u, centres[:, 1] - 0.1))]))
    return faces


def timed(call):
    start = time.perf_counter()
    result = call()
    return time.perf_counter() - start, result


def picture(folder):
    image = bpy.data.images.new("bench picture", 64, 64, alpha=True)
    pixels = np.ones((64, 64, 4), np.float32)
    pixels[:, :32, 1:3] = 0.0
    image.pixels.foreach_set(pixels.ravel())
    image.filepath_raw = str(Path(folder) / "picture.png")
    image.file_format = 'PNG'
    image.save()
    bpy.data.images.remove(image)
    return str(Path(folder) / "picture.png")


def main():
    args = parse_arguments()
    api = importlib.import_module(ensure_addon("bench_large_mesh.py") + ".texture.api")
    obj = subdivided(args.mesh, args.levels)
    triangles = len(obj.data.loop_triangles)
    rows = [("analyze_mesh", *timed(bpy.ops.depict.analyze_mesh))]
    face, height = front_triangle(obj)
    third = (1 / 3, 1 / 3, 1 / 3)
    with tempfile.TemporaryDirectory() as folder:
        path = picture(folder)
        rows.append(("add_texture 64²", *timed(lambda: bpy.ops.depict.add_texture(
            filepath=path, face=face, barycentric=third, height=args.height * height))))
    session = api.get_session(obj, obj.data.depict_texture.layers[0]).native
    patch = session.patch.num_vertices
    spots = pin_faces(session, args.pins + 1)
    pins = []
    for spot in spots[:args.pins]:
        pins.append(timed(lambda: bpy.ops.depict.add_pin(face=spot, barycentric=third)))
    for first, last in pin_blocks(args.pins):
        seconds = float(np.median([t for t, _ in pins[first - 1:last]]))
        rows.append((f"add_pin {first}" + (f"–{last} (median)" if last > first else ""), seconds, pins[last - 1][1]))
    if args.pins:
        rows.append(("move_pin", *timed(lambda: bpy.ops.depict.move_pin(face_to=spots[-1], barycentric_to=third))))
    stroke = [{"name": "", "face": f, "barycentric": third, "location": (-1.0, -1.0)} for f in glue_faces(session)]
    rows.append(("glue_texture, 8-point stroke", *timed(lambda: bpy.ops.depict.glue_texture(
        stroke=stroke, radius=0.01 * height))))
    print(f"\n{args.mesh}, {args.levels} subdivision levels: {len(obj.data.vertices)} vertices, "
          f"{triangles} loop triangles; the texture's patch: {patch} vertices\n")
    print("| operation | wall time | result |\n|---|---:|---|")
    for name, seconds, result in rows:
        print(f"| {name} | {seconds * 1000:.0f} ms | {sorted(result)[0]} |")


if __name__ == "__main__":
    main()
