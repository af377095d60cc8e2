# SPDX-License-Identifier: GPL-3.0-or-later
"""Benchmark: depict.shading_stroke against its native solve on real-scan-sized meshes.

    BLENDER_USER_SCRIPTS=<staged add-on scripts> blender --background --factory-startup \
        --python blender_scripts/bench_shading_operator.py [-- --repeat 3 --profile --large]

Meshes: the human scan (17.5k vertices), the bunny scan (38k) and the bunny
subdivided once (151k), from tests/real_data.py. Each is seen along its
thinnest axis by an orthographic scene camera at 1000 x 1000 pixels, lit
from the view, no gloss. The stroke is a 60-pixel darkening stroke (multiply
0.7, width 16 px) over a lit area near the image centre, with the panel's
default options (unlimited ROI, refinement on). For each mesh it prints, as
the minimum over the repeats of a first stroke and of a second stroke beside
it (the session and the caches the first one left):

* native: ShadingEditor.apply_stroke's own total (refine, trace, solve);
* operator: the wall time of bpy.ops.depict.shading_stroke (the mesh read,
  the native stroke, the write-back, the stroke list);
* the ratio operator / native (target <= 1.25);
* preview: one live-preview solve (engine.Session.preview: the native
  preview_stroke and the vertex normals the display draws; the tool runs it
  about ten times a second while drawing), with the tool's band (4 stroke
  widths) and with an ROI of about 10k vertices, the rate each allows, and
  the native split of the second (milliseconds).

--profile prints the cProfile of one second stroke per mesh (where the
operator's time goes beyond the native solve).

--large measures instead the human scan with two levels of Simple
subdivision applied (419,834 vertices, quads, as a sculpt leaves them), its
strokes with an ROI radius of 40 pixels (about 10k vertices).
"""

import cProfile
import io
import pstats
import sys
import time
from pathlib import Path

import bmesh
import bpy
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import bench_support  # noqa: E402

RESOLUTION = 1000
CASES = (("human", 0, 0), ("bunny", 0, 0), ("bunny", 1, 0))  # (real mesh, subdivision cuts, Simple levels)
LARGE_CASES = (("human", 0, 2),)
LARGE_ROI_RADIUS = 40.0  # pixels: about 10k vertices of the large case


def arguments():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    repeat = int(argv[argv.index("--repeat") + 1]) if "--repeat" in argv else 3
    return repeat, "--profile" in argv, "--large" in argv


def build(name, cuts, levels=0):
    """The real mesh (``cuts`` triangulated subdivisions, or ``levels`` of Simple subdivision
    applied), its thinnest axis along z, fitted into the unit square, seen from +z."""
    for obj in list(bpy.data.objects):
        if obj.type == 'MESH':
            bpy.data.objects.remove(obj)
    for mesh in list(bpy.data.meshes):
        if mesh.users == 0:
            bpy.data.meshes.remove(mesh)
    obj = bench_support.real_object(name)
    mesh = obj.data
    if cuts:
        bm = bmesh.new()
        bm.from_mesh(mesh)
        bmesh.ops.subdivide_edges(bm, edges=bm.edges[:], cuts=cuts, use_grid_fill=True)
        bmesh.ops.triangulate(bm, faces=bm.faces[:])
        bm.to_mesh(mesh)
        bm.free()
    if levels:
        modifier = obj.modifiers.new("Subdivide", 'SUBSURF')
        modifier.subdivision_type = 'SIMPLE'
        modifier.levels = modifier.render_levels = levels
        with bpy.context.temp_override(object=obj, active_object=obj):
            bpy.ops.object.modifier_apply(modifier=modifier.name)
    V = np.empty(len(mesh.vertices) * 3, dtype=np.float32)
    mesh.vertices.foreach_get("co", V)
    V = V.reshape(-1, 3).astype(np.float64)
    axis = int(np.argmin(V.max(0) - V.min(0)))
    V = np.roll(V, 2 - axis, axis=1)
    low, high = V.min(0), V.max(0)
    V = (V - (low + high) / 2) / (high - low)[:2].max()
    mesh.vertices.foreach_set("co", V.astype(np.float32).ravel())
    mesh.update()
    bench_support.front_ortho_camera(1.2, RESOLUTION)
    bpy.context.view_layer.update()
    return obj


def lit_stroke(obj, offset=(0.0, 0.0), length=60.0):
    """A straight stroke of `length` pixels nearest the image centre (plus offset, pixels) whose
    points all hit faces at an angle to the camera (normal z in 0.4..0.85, away from
    the brightest points, which a darkening stroke leaves out); normalized camera space."""
    scene = bpy.context.scene
    depsgraph = bpy.context.evaluated_depsgraph_get()
    half = scene.camera.data.ortho_scale / 2

    def lit(u, v):
        origin = ((u - 0.5) * 2 * half, (v - 0.5) * 2 * half, 4.0)
        hit, _location, normal, *_ = scene.ray_cast(depsgraph, origin, (0.0, 0.0, -1.0))
        return hit and 0.4 < normal.z < 0.85

    rng = np.random.default_rng(3)
    centre = np.array([0.5, 0.5]) + np.asarray(offset) / RESOLUTION
    for spread in np.linspace(0.0, 0.3, 60):
        for _ in range(8):
            a = centre + rng.uniform(-spread, spread, 2)
            d = rng.normal(size=2)
            points = np.linspace(a, a + length / RESOLUTION * d / np.linalg.norm(d), 30)
            if all(lit(*q) for q in points[::3]):
                return points
    raise RuntimeError(f"no lit stroke on {obj.name}")


def run_stroke(points, value=0.7, roi_radius=0.0):
    items = [{"name": "", "co": (float(u), float(v))} for u, v in points]
    start = time.perf_counter()
    result = bpy.ops.depict.shading_stroke(space='CAMERA', points=items, kind='SHADING', mode='MULTIPLY',
                                           value=value, width=16.0, softness=0.5, light_source='VIEW',
                                           roi_radius=roi_radius)
    wall = time.perf_counter() - start
    assert result == {'FINISHED'}, result
    return wall


def time_preview(native, engine, views, obj, points, roi_vertices=10000):
    """Live-preview solves of one stroke (engine.Session.preview, what the tool runs about ten
    times a second while drawing): (seconds with the tool's band, its ROI size, seconds with the
    ROI radius that holds about roi_vertices vertices, its ROI size, the native split of that)."""
    scene = bpy.context.scene
    view = views.camera_view(scene, bpy.context.evaluated_depsgraph_get())
    params = engine.StrokeParams(value=0.7, width=16.0, softness=0.5, view_matrix=view[0],
                                 window_matrix=view[1], region_size=view[2],
                                 light=views.eye_direction(view[0]).astype(np.float32),
                                 object_matrix=np.array([list(r) for r in obj.matrix_world]))
    session = engine.Session(native.load(), obj.data, params)
    pixels = points * np.array(view[2])
    # The radius whose image disc around the stroke holds roi_vertices vertices (top view:
    # pixel = (x + ortho_scale / 2) / ortho_scale * resolution).
    V = session.V
    image = (V[:, :2] + 0.6) / 1.2 * RESOLUTION
    a, b = pixels[:-1], pixels[1:]
    d = b - a
    t = np.clip(np.einsum("nsk,sk->ns", image[:, None, :] - a[None], d) / np.einsum("sk,sk->s", d, d), 0.0, 1.0)
    distance = np.linalg.norm(image[:, None, :] - (a[None] + t[..., None] * d[None]), axis=2).min(axis=1)
    radius = float(np.sort(distance)[min(roi_vertices, len(distance)) - 1])

    def best_of(band, repeat=3):
        seconds = []
        for _ in range(repeat):
            start = time.perf_counter()
            session.preview(pixels, band=band)
            seconds.append(time.perf_counter() - start)
        return min(seconds), session.last_preview_roi

    band_seconds, band_roi = best_of(True)
    session.options.region.radius = radius
    roi_seconds, roi = best_of(False)
    split = session.solve(pixels, preview=True)["seconds"]
    return band_seconds, band_roi, roi_seconds, roi, split


def main():
    repeat, profile, large = arguments()
    roi_radius = LARGE_ROI_RADIUS if large else 0.0
    name = bench_support.ensure_addon(__file__)
    package = sys.modules[name]
    native, engine, views = package.native, package.shading.engine, package.shading.views
    last = {}
    original = engine.apply_stroke

    def recorded(*args, **kwargs):
        last["outcome"] = outcome = original(*args, **kwargs)
        return outcome

    engine.apply_stroke = recorded
    print(f"Blender {bpy.app.version_string}")
    print("| mesh | vertices | ROI vertices | native, first | operator, first | ratio | native, next "
          "| operator, next | ratio | preview, tool's band | preview at about 10k ROI | its native split |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for mesh_name, cuts, levels in LARGE_CASES if large else CASES:
        first, second = [], []
        for _ in range(repeat):
            obj = build(mesh_name, cuts, levels)
            n = len(obj.data.vertices)
            points = lit_stroke(obj)
            wall = run_stroke(points, roi_radius=roi_radius)
            first.append((wall, last["outcome"].seconds["total"], last["outcome"].roi_size))
            beside = lit_stroke(obj, offset=(40.0, 40.0))
            wall = run_stroke(beside, 1.2, roi_radius)
            second.append((wall, last["outcome"].seconds["total"]))
        if profile:
            profiler = cProfile.Profile()
            profiler.enable()
            run_stroke(lit_stroke(obj, offset=(-40.0, 40.0)), roi_radius=roi_radius)
            profiler.disable()
            text = io.StringIO()
            pstats.Stats(profiler, stream=text).sort_stats("cumulative").print_stats(25)
            print(text.getvalue())
        obj = build(mesh_name, cuts, levels)
        band, band_roi, preview, preview_roi, split = time_preview(native, engine, views, obj, lit_stroke(obj))
        w1, n1, roi = min(first)
        w2, n2 = min(second)
        parts = ", ".join(f"{key} {1e3 * split[key]:.0f}" for key in ("refine", "trace", "build", "factor", "solve"))
        print(f"| {mesh_name}{' subdivided' if cuts else ''}{f' (Simple x{levels})' if levels else ''} | {n:,} | {roi:,} | {1e3 * n1:.0f} ms "
              f"| {1e3 * w1:.0f} ms | {w1 / n1:.2f} | {1e3 * n2:.0f} ms | {1e3 * w2:.0f} ms | {w2 / n2:.2f} "
              f"| {1e3 * band:.0f} ms, {1 / band:.1f} Hz ({band_roi:,} vertices) "
              f"| {1e3 * preview:.0f} ms, {1 / preview:.1f} Hz ({preview_roi:,} vertices) | {parts} ms |", flush=True)


main()
