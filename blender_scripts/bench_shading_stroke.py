# SPDX-License-Identifier: GPL-3.0-or-later
"""Benchmark: one depict.shading_stroke end to end in Blender (thesis ch. 2 §2.7).

    BLENDER_USER_SCRIPTS=<staged add-on scripts> blender --background --factory-startup \
        --python blender_scripts/bench_shading_stroke.py [-- --repeat 3]

A smooth height field (a grid with a Gaussian bump) seen from above by an
orthographic scene camera, light from the view; one darkening stroke
(multiply 0.7, width 30 px) across it, the light tilted so that the highlight lies away from it, with the ROI radius chosen so that
about 1k, 4k, 10k and 45k vertices may move. For each size it prints the
ROI size, the native time split (refine, trace, build, analyze, factor,
solve; ShadingEditor.apply_stroke), the whole operator's wall time
(Blender mesh -> arrays, native stroke, write-back with refinement's new
elements, stroke list) and one live-preview solve (engine.Session.preview:
preview_stroke, no refinement, plus vertex normals), the minimum over the
repeats (the mesh is rebuilt before each repeat). "next stroke": a second
(brightening: multiply 1.2) stroke beside the first on the mesh it left, once with the session the
first stroke kept (sessions.session_for: ShadingEditor.set_mesh) and once
with a new session (sessions.forget_sessions() before it).
"""

import sys
import time
from pathlib import Path

import addon_utils
import bpy
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import bench_support  # noqa: E402

CASES = (  # (grid cuts, ROI radius in pixels)
    (40, 15.0),
    (120, 60.0),
    (200, 95.0),
    (320, 185.0),
)
RESOLUTION = 1000


def arguments():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    repeat = int(argv[argv.index("--repeat") + 1]) if "--repeat" in argv else 3
    return repeat


def build(cuts):
    for obj in list(bpy.data.objects):
        if obj.type == 'MESH':
            bpy.data.objects.remove(obj)
    for mesh in list(bpy.data.meshes):
        if mesh.users == 0 or mesh.use_fake_user:
            bpy.data.meshes.remove(mesh)
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=cuts, y_subdivisions=cuts, size=1.0)
    obj = bpy.context.active_object
    mesh = obj.data
    V = np.empty(len(mesh.vertices) * 3, dtype=np.float32)
    mesh.vertices.foreach_get("co", V)
    V = V.reshape(-1, 3)
    V[:, 2] = 0.08 * np.exp(-(V[:, 0] ** 2 + V[:, 1] ** 2) / (2 * 0.15 ** 2))
    mesh.vertices.foreach_set("co", V.ravel())
    mesh.update()
    bench_support.front_ortho_camera(1.2, RESOLUTION)
    return obj


def stroke(radius, u=0.6, value=0.7):
    points = [{"name": "", "co": (u, v)} for v in np.linspace(0.15, 0.85, 40)]
    return bpy.ops.depict.shading_stroke(space='CAMERA', points=points, kind='SHADING', mode='MULTIPLY',
                                         value=value, width=30.0, softness=0.5, light_source='DIRECTION',
                                         light_direction=(-0.4, 0.0, 1.0),
                                         roi_radius=radius)


def time_preview(cuts, radius):
    """One live-preview solve of the same stroke (what the tool runs while drawing), seconds."""
    from depict import native
    from depict.shading import engine, views
    obj = build(cuts)
    scene = bpy.context.scene
    view = views.camera_view(scene, bpy.context.evaluated_depsgraph_get())
    light = np.array([-0.4, 0.0, 1.0], dtype=np.float32)
    params = engine.StrokeParams(value=0.7, width=30.0, softness=0.5, view_matrix=view[0], window_matrix=view[1],
                                 region_size=view[2], light=light, roi_radius=radius,
                                 object_matrix=np.array([list(r) for r in obj.matrix_world]))
    session = engine.Session(native.load(), obj.data, params)
    points = np.array([(0.6 * view[2][0], v * view[2][1]) for v in np.linspace(0.15, 0.85, 40)])
    start = time.perf_counter()
    session.preview(points)
    return time.perf_counter() - start


def timed_stroke(radius, u=0.6, value=0.7):
    start = time.perf_counter()
    result = stroke(radius, u, value)
    wall = time.perf_counter() - start
    assert result == {'FINISHED'}, result
    return wall


def main():
    repeat = arguments()
    addon_utils.enable("depict", default_set=True)
    from depict.shading import engine, sessions

    seconds_of = {}
    original = engine.apply_stroke

    def timed(*args, **kwargs):
        outcome = original(*args, **kwargs)
        seconds_of["last"] = outcome
        return outcome

    engine.apply_stroke = timed
    print(f"Blender {bpy.app.version_string}")
    print("| grid vertices | ROI vertices | new vertices | native refine | trace | build | analyze | factor "
          "| solve | native total | operator (wall) | next stroke, kept session | next stroke, new session "
          "| live preview |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for cuts, radius in CASES:
        best = None
        kept, fresh = [], []
        for _ in range(repeat):
            obj = build(cuts)
            n = len(obj.data.vertices)
            wall = timed_stroke(radius)
            outcome = seconds_of["last"]
            if best is None or wall < best[0]:
                best = (wall, outcome, n)
            kept.append(timed_stroke(radius, 0.7, 1.2))
            build(cuts)
            timed_stroke(radius)
            sessions.forget_sessions()
            fresh.append(timed_stroke(radius, 0.7, 1.2))
        wall, outcome, n = best
        preview = min(time_preview(cuts, radius) for _ in range(repeat))
        s = outcome.seconds
        ms = {k: 1e3 * v for k, v in s.items()}
        print(f"| {n:,} | {outcome.roi_size:,} | {outcome.new_vertices:,} | {ms['refine']:.0f} ms | "
              f"{ms['trace']:.0f} ms | {ms['build']:.0f} ms | {ms['analyze']:.0f} ms | {ms['factor']:.0f} ms | "
              f"{ms['solve']:.0f} ms | {ms['total']:.0f} ms | {1e3 * wall:.0f} ms | {1e3 * min(kept):.0f} ms | "
              f"{1e3 * min(fresh):.0f} ms | {1e3 * preview:.0f} ms |", flush=True)


main()
