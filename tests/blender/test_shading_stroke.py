"""depict.shading_stroke on Blender meshes (thesis ch. 2): the Fig. 2.2 flat patch, untouched
vertices, refinement's attribute transfer, bad input.

Scene: a flat grid in the XY plane seen from above by an orthographic scene
camera (strokes in space='CAMERA', normalized image coordinates), light
equal to the view (light_source='VIEW'), matte material (beta = 0), so
rho(n) = <n, z>. Intensities are computed here in NumPy from the normals of
the mesh Blender ends up with.
"""

import importlib

import bmesh
import bpy
import numpy as np
import pytest

from mesh_state import assert_unchanged, positions, snapshot
from test_annotate_messages import Reports

RESOLUTION = 400
ORTHO_SCALE = 1.25      # world units across the image
GRID_CUTS = 24          # quads per side of the 1 x 1 patch


def setup_camera(resolution=RESOLUTION, ortho_scale=ORTHO_SCALE):
    scene = bpy.context.scene
    cam = scene.camera
    cam.location = (0.0, 0.0, 5.0)
    cam.rotation_euler = (0.0, 0.0, 0.0)
    cam.data.type = 'ORTHO'
    cam.data.ortho_scale = ortho_scale
    scene.render.resolution_x = resolution
    scene.render.resolution_y = resolution
    scene.render.resolution_percentage = 100
    return cam


def flat_patch(cuts=GRID_CUTS, frozen_left=True):
    """A 1 x 1 quad grid at z = 0, active; vertex group 'Left' = the column x < -0.45."""
    for obj in list(bpy.data.objects):
        if obj.type == 'MESH':
            bpy.data.objects.remove(obj)
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=cuts, y_subdivisions=cuts, size=1.0)
    obj = bpy.context.active_object
    if frozen_left:
        V = positions(obj.data)
        group = obj.vertex_groups.new(name="Left")
        group.add(np.flatnonzero(V[:, 0] < -0.45).tolist(), 1.0, 'REPLACE')
    setup_camera()
    return obj


def to_image(x):
    """Normalized camera image coordinate of world x (or y)."""
    return 0.5 + x / ORTHO_SCALE


def vertical_stroke(x=0.03, **kw):
    u = to_image(x)
    points = [{"name": "", "co": (u, v)} for v in np.linspace(to_image(-0.6), to_image(0.6), 25)]
    args = dict(space='CAMERA', points=points, kind='SHADING', mode='MULTIPLY', value=0.7, opacity=1.0,
                width=40.0, softness=0.0, light_source='VIEW', glossiness=0.0)
    args.update(kw)
    return bpy.ops.depict.shading_stroke(**args)


def vertex_normals(mesh):
    mesh.update()
    N = np.empty(len(mesh.vertices) * 3)
    mesh.vertices.foreach_get("normal", N)
    return N.reshape(-1, 3)


def triangles_of(mesh):
    """Blender's triangulation: (m, 3) vertex indices and (m,) polygon of each triangle."""
    mesh.calc_loop_triangles()
    F = np.empty(len(mesh.loop_triangles) * 3, dtype=np.int64)
    mesh.loop_triangles.foreach_get("vertices", F)
    P = np.empty(len(mesh.loop_triangles), dtype=np.int64)
    mesh.loop_triangles.foreach_get("polygon_index", P)
    return F.reshape(-1, 3), P


def rho_along(mesh, xs, ys):
    """rho = <n, z> at world points (x, y) seen from above, with Blender's normals: (flat, smooth).

    flat: the normal of the polygon under the point (flat shading); smooth: Blender's vertex
    normals interpolated over the triangle under it (smooth shading).
    """
    V, (F, poly) = positions(mesh), triangles_of(mesh)
    N = vertex_normals(mesh)
    PN = np.empty(len(mesh.polygons) * 3)
    mesh.polygons.foreach_get("normal", PN)
    PN = PN.reshape(-1, 3)
    P = V[F][:, :, :2]
    e1, e2 = P[:, 1] - P[:, 0], P[:, 2] - P[:, 0]
    det = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
    flat, smooth = [], []
    for x, y in zip(xs, ys):
        q = np.array([x, y]) - P[:, 0]
        u = (q[:, 0] * e2[:, 1] - q[:, 1] * e2[:, 0]) / det
        v = (e1[:, 0] * q[:, 1] - e1[:, 1] * q[:, 0]) / det
        t = np.flatnonzero((u >= -1e-9) & (v >= -1e-9) & (u + v <= 1 + 1e-9))[0]
        n = np.array([1 - u[t] - v[t], u[t], v[t]]) @ N[F[t]]
        smooth.append(n[2] / np.linalg.norm(n))
        flat.append(PN[poly[t], 2])
    return np.array(flat), np.array(smooth)


@pytest.mark.parametrize("mode, value, target", [('MULTIPLY', 0.7, 0.7), ('REPLACE', 0.6, 0.6)])
def test_flat_patch_darkening_matches_target(addon, mode, value, target):
    obj = flat_patch()
    V0 = positions(obj.data)
    assert vertical_stroke(mode=mode, value=value) == {"FINISHED"}
    mesh = obj.data
    # The normals under the stroke rotate about the stroke direction (y): no y component.
    N = vertex_normals(mesh)
    V = positions(mesh)
    under = (np.abs(V[:, 0] - 0.03) < 0.01) & (np.abs(V[:, 1]) < 0.4)
    assert under.sum() > 10
    np.testing.assert_allclose(N[under, 1], 0.0, atol=0.02)
    assert np.all(np.abs(N[under, 0]) > 0.5)
    # Intensity along the base curve within 2% of the target: flat shading of the faces the
    # curve runs over, everywhere; smooth shading (vertex normals average in the faces beside the
    # stroke) on average.
    ys = np.linspace(-0.4, 0.4, 17)
    flat, smooth = rho_along(mesh, np.full_like(ys, 0.03), ys)
    assert np.max(np.abs(flat - target)) <= 0.02 * target, flat
    assert abs(np.mean(smooth) - target) <= 0.02 * target, smooth
    # Away from the stroke the shading stays.
    flat, _ = rho_along(mesh, np.full(5, -0.3), np.linspace(-0.3, 0.3, 5))
    np.testing.assert_allclose(flat, 1.0, atol=0.01)
    assert obj.depict_shading.strokes[0].mode == mode
    assert len(V) >= len(V0)


def test_frozen_group_and_outside_roi_are_bit_for_bit_unchanged(addon):
    obj = flat_patch()
    V0 = positions(obj.data)
    frozen = V0[:, 0] < -0.45
    assert vertical_stroke(frozen='GROUP', frozen_group="Left", roi_radius=60.0) == {'FINISHED'}
    V = positions(obj.data)[: len(V0)]
    np.testing.assert_array_equal(V[frozen], V0[frozen])
    # 60 pixels of ROI = 60 * 1.25 / 400 world units from the stroke at x = 0.03.
    outside = np.abs(V0[:, 0] - 0.03) > 60 * ORTHO_SCALE / RESOLUTION + 1e-3
    assert outside.sum() > 50
    np.testing.assert_array_equal(V[outside], V0[outside])
    assert not np.array_equal(V, V0)


def test_refinement_interpolates_uvs_and_keeps_materials(addon):
    obj = flat_patch()
    mesh = obj.data
    red, blue = bpy.data.materials.new("Red"), bpy.data.materials.new("Blue")
    mesh.materials.append(red)
    mesh.materials.append(blue)
    centers = np.empty(len(mesh.polygons) * 3)
    mesh.polygons.foreach_get("center", centers)
    material = (centers.reshape(-1, 3)[:, 1] > 0).astype(np.int32)
    mesh.polygons.foreach_set("material_index", material)
    # A UV map that is an affine function of position: exact under interpolation.
    uv = mesh.uv_layers.active
    loops = np.empty(len(mesh.loops), dtype=np.int64)
    mesh.loops.foreach_get("vertex_index", loops)
    P = positions(mesh)[loops]
    uv.data.foreach_set("uv", np.stack([2 * P[:, 0] + 0.1, P[:, 1] - 0.3 * P[:, 0]], 1).astype(np.float32).ravel())
    weight = mesh.attributes.new("weight", 'FLOAT', 'POINT')
    weight.data.foreach_set("value", (positions(mesh)[:, 0] * 3 + 1).astype(np.float32))
    # The position before the stroke, as a point attribute: new vertices get it interpolated.
    rest = mesh.attributes.new("rest", 'FLOAT_VECTOR', 'POINT')
    rest.data.foreach_set("vector", positions(mesh).astype(np.float32).ravel())
    # A vertex group and a corner colour, both affine in position.
    ramp = obj.vertex_groups.new(name="Ramp")
    V0 = positions(mesh)
    for i, x in enumerate(V0[:, 0]):
        ramp.add([i], float(x + 0.5), 'REPLACE')
    color = mesh.attributes.new("tint", 'FLOAT_COLOR', 'CORNER')
    color.data.foreach_set("color", np.stack([P[:, 0] + 0.5, P[:, 1] + 0.5, 0.5 + 0 * P[:, 0], 1 + 0 * P[:, 0]],
                                             1).astype(np.float32).ravel())
    n0, p0 = len(mesh.vertices), len(mesh.polygons)
    before = snapshot(mesh)
    assert vertical_stroke(width=12.0) == {'FINISHED'}
    assert len(mesh.vertices) > n0, "the stroke refined the mesh"
    loops = np.empty(len(mesh.loops), dtype=np.int64)
    mesh.loops.foreach_get("vertex_index", loops)
    uvs = np.empty(len(mesh.loops) * 2)
    mesh.uv_layers.active.data.foreach_get("uv", uvs)
    uvs = uvs.reshape(-1, 2)
    R = np.empty(len(mesh.vertices) * 3)
    mesh.attributes["rest"].data.foreach_get("vector", R)
    R = R.reshape(-1, 3)
    # Old vertices keep their index and their attribute values bit for bit.
    np.testing.assert_array_equal(R[:n0], before["attributes"]["rest"][2])
    # New vertices lie inside the patch, near the stroke (x = 0.03, width 12 px).
    assert np.all(np.abs(R[n0:, 0] - 0.03) < 0.1) and np.all(np.abs(R[n0:, :2]) <= 0.5)
    # The UV of a new face corner is the barycentric interpolation of its parent face's corner UVs:
    # for this affine UV map, the map at the vertex's interpolated rest position.
    new_loops = loops >= n0
    assert new_loops.any()
    Rn = R[loops[new_loops]]
    expected = np.stack([2 * Rn[:, 0] + 0.1, Rn[:, 1] - 0.3 * Rn[:, 0]], 1)
    np.testing.assert_allclose(uvs[new_loops], expected, atol=1e-5)
    tint = np.empty(len(mesh.loops) * 4)
    mesh.attributes["tint"].data.foreach_get("color", tint)
    tint = tint.reshape(-1, 4)[new_loops]
    np.testing.assert_allclose(tint[:, :2], Rn[:, :2] + 0.5, atol=1e-5)
    np.testing.assert_allclose(tint[:, 2:], [[0.5, 1.0]] * len(tint), atol=1e-6)
    # Vertex-group weights of new vertices are interpolated too; old ones kept.
    group = obj.vertex_groups["Ramp"]
    weights = np.array([group.weight(i) for i in range(len(mesh.vertices))])
    np.testing.assert_allclose(weights[n0:], R[n0:, 0] + 0.5, atol=1e-5)
    np.testing.assert_array_equal(weights[:n0], (V0[:, 0] + 0.5).astype(np.float32))
    # Polygons that were not split stay quads, in order, with their corner UVs bit for bit.
    totals = np.empty(len(mesh.polygons), dtype=np.int64)
    mesh.polygons.foreach_get("loop_total", totals)
    quad_loops = np.repeat(totals == 4, totals)
    old_quads = before["loop_vertices"].reshape(-1, 4)
    kept = {tuple(q) for q in loops[quad_loops].reshape(-1, 4)}
    survivors = np.array([tuple(q) in kept for q in old_quads])
    assert 0 < survivors.sum() < len(old_quads)
    np.testing.assert_array_equal(loops[quad_loops], old_quads[survivors].ravel())
    old_uv = before["uv"][mesh.uv_layers.active.name].reshape(-1, 4, 2)
    np.testing.assert_array_equal(uvs[quad_loops], old_uv[survivors].reshape(-1, 2))
    mats = np.empty(len(mesh.polygons), dtype=np.int64)
    mesh.polygons.foreach_get("material_index", mats)
    centers = np.empty(len(mesh.polygons) * 3)
    mesh.polygons.foreach_get("center", centers)
    c = centers.reshape(-1, 3)
    clear = np.abs(c[:, 1]) > 0.05
    np.testing.assert_array_equal(mats[clear], (c[clear, 1] > 0).astype(np.int64))
    assert tuple(m.name for m in mesh.materials) == ("Red", "Blue")
    # Point attribute: new vertices interpolate it.
    w = np.empty(len(mesh.vertices))
    mesh.attributes["weight"].data.foreach_get("value", w)
    np.testing.assert_array_equal(w[:n0], before["attributes"]["weight"][2])
    assert np.all((w[n0:] > 1 + 3 * -0.5 - 1e-4) & (w[n0:] < 1 + 3 * 0.5 + 1e-4))
    assert len(mesh.polygons) > p0


def test_refinement_keeps_material_borders_seams_and_sharp_edges(addon):
    # Materials split at the grid line y = 0, which the stroke crosses; a UV seam along
    # y = 0.25 and sharp edges along y = -0.25 (both crossed too). Refinement may split
    # the faces there but never flips those edges, so the border stays where it was.
    obj = flat_patch()
    mesh = obj.data
    mesh.materials.append(bpy.data.materials.new("Red"))
    mesh.materials.append(bpy.data.materials.new("Blue"))
    centers = np.empty(len(mesh.polygons) * 3)
    mesh.polygons.foreach_get("center", centers)
    mesh.polygons.foreach_set("material_index", (centers.reshape(-1, 3)[:, 1] > 0).astype(np.int32))
    V = positions(mesh)
    pairs = np.empty(len(mesh.edges) * 2, dtype=np.int64)
    mesh.edges.foreach_get("vertices", pairs)
    pairs = pairs.reshape(-1, 2)
    along = lambda y: np.all(np.abs(V[pairs][:, :, 1] - y) < 1e-6, axis=1)
    near_stroke = np.all(np.abs(V[pairs][:, :, 0] - 0.03) < 0.15, axis=1)
    seam, sharp = along(0.25) & near_stroke, along(-0.25) & near_stroke
    mesh.edges.foreach_set("use_seam", seam)
    mesh.edges.foreach_set("use_edge_sharp", sharp)
    locked = {tuple(sorted(p)) for p in pairs[seam | sharp]}
    # Positions before the stroke as a point attribute: new vertices get them interpolated,
    # so faces are measured where refinement put them, before the solve moved anything.
    rest = mesh.attributes.new("rest", 'FLOAT_VECTOR', 'POINT')
    rest.data.foreach_set("vector", V.astype(np.float32).ravel())
    n0 = len(mesh.vertices)
    assert vertical_stroke(width=12.0) == {'FINISHED'}
    assert len(mesh.vertices) > n0, "the stroke refined the mesh"
    mats = np.empty(len(mesh.polygons), dtype=np.int64)
    mesh.polygons.foreach_get("material_index", mats)
    R = np.empty(len(mesh.vertices) * 3)
    mesh.attributes["rest"].data.foreach_get("vector", R)
    R = R.reshape(-1, 3)
    loops = np.empty(len(mesh.loops), dtype=np.int64)
    mesh.loops.foreach_get("vertex_index", loops)
    totals = np.empty(len(mesh.polygons), dtype=np.int64)
    mesh.polygons.foreach_get("loop_total", totals)
    owner = np.repeat(np.arange(len(mesh.polygons)), totals)
    center_y = np.bincount(owner, weights=R[loops, 1]) / totals
    # Every face, the refined ones at the border included, is on its material's side.
    np.testing.assert_array_equal(mats, (center_y > 0).astype(np.int64))
    pairs = np.empty(len(mesh.edges) * 2, dtype=np.int64)
    mesh.edges.foreach_get("vertices", pairs)
    edges = {tuple(sorted(p)) for p in pairs.reshape(-1, 2)}
    assert locked <= edges, "seams and sharp edges are still edges"


def test_bad_inputs_leave_the_mesh_untouched(addon):
    obj = flat_patch()
    before = snapshot(obj.data)
    cases = {
        "misses": dict(points=[{"name": "", "co": (0.95, 0.05)}, {"name": "", "co": (0.99, 0.3)}]),
        "zero length": dict(points=[{"name": "", "co": (0.5, 0.5)}, {"name": "", "co": (0.5, 0.5)}]),
        "one point": dict(points=[{"name": "", "co": (0.5, 0.5)}]),
        "bad width": dict(width=0.5, refine=False, points=[{"name": "", "co": (0.3, 0.5)}, {"name": "", "co": (0.7, 0.5)}],
                          value=0.7),
    }
    for name, kw in cases.items():
        args = dict(space='CAMERA', light_source='VIEW')
        args.update(kw)
        with pytest.raises(RuntimeError, match="not applied|two points|Invalid"):
            bpy.ops.depict.shading_stroke(**args)
        assert_unchanged(before, snapshot(obj.data))
        assert len(obj.depict_shading.strokes) == 0, name


def polygons_by_corners(mesh, uv_name, tint_name):
    """{polygon's vertices from its smallest one: (material, smooth, its corner UVs and tints)}."""
    loops = np.empty(len(mesh.loops), dtype=np.int64)
    mesh.loops.foreach_get("vertex_index", loops)
    uvs = np.empty(len(mesh.loops) * 2)
    mesh.uv_layers[uv_name].data.foreach_get("uv", uvs)
    tint = np.empty(len(mesh.loops) * 4)
    mesh.attributes[tint_name].data.foreach_get("color", tint)
    uvs, tint = uvs.reshape(-1, 2), tint.reshape(-1, 4)
    out = {}
    for polygon in mesh.polygons:
        corners = list(range(polygon.loop_start, polygon.loop_start + polygon.loop_total))
        first = int(np.argmin(loops[corners]))
        corners = corners[first:] + corners[:first]
        out[tuple(loops[corners])] = (polygon.material_index, polygon.use_smooth,
                                      np.round(uvs[corners], 6).tolist(), np.round(tint[corners], 6).tolist())
    return out


def test_refinement_written_in_place_equals_the_bmesh_write(addon):
    """A triangle mesh without vertex groups takes the in-place write (no bmesh): the same
    vertices, faces, edges (none loose: refinement's flipped edges go) and interpolated
    attributes as the bmesh write, in a valid mesh."""
    refined_write = __import__(addon.__name__ + ".shading.refined_write", fromlist=["refined_write"])
    engine = __import__(addon.__name__ + ".shading.engine", fromlist=["engine"])
    results = []
    for in_place in (True, False):
        obj = flat_patch(frozen_left=False)
        mesh = obj.data
        bm = bmesh.new()
        bm.from_mesh(mesh)
        bmesh.ops.triangulate(bm, faces=bm.faces[:])
        bm.to_mesh(mesh)
        bm.free()
        mesh.materials.append(bpy.data.materials.new("Red"))
        mesh.materials.append(bpy.data.materials.new("Blue"))
        centers = np.empty(len(mesh.polygons) * 3)
        mesh.polygons.foreach_get("center", centers)
        mesh.polygons.foreach_set("material_index", (centers.reshape(-1, 3)[:, 1] > 0).astype(np.int32))
        mesh.polygons.foreach_set("use_smooth", np.ones(len(mesh.polygons), dtype=bool))
        loops = np.empty(len(mesh.loops), dtype=np.int64)
        mesh.loops.foreach_get("vertex_index", loops)
        P = positions(mesh)[loops]
        mesh.uv_layers.active.data.foreach_set("uv", np.stack([2 * P[:, 0], P[:, 1]], 1).astype(np.float32).ravel())
        tint = mesh.attributes.new("tint", 'FLOAT_COLOR', 'CORNER')
        tint.data.foreach_set("color", np.stack([P[:, 0], P[:, 1], P[:, 0], P[:, 1]], 1).astype(np.float32).ravel())
        rest = mesh.attributes.new("rest", 'FLOAT_VECTOR', 'POINT')
        rest.data.foreach_set("vector", positions(mesh).astype(np.float32).ravel())
        n0, e0 = len(mesh.vertices), len(mesh.edges)
        calls = []
        original = refined_write.write_refined_in_place
        refined_write.write_refined_in_place = lambda *args: calls.append(1) or (original(*args) if in_place else None)
        try:
            assert vertical_stroke(width=12.0) == {'FINISHED'}
        finally:
            refined_write.write_refined_in_place = original
        assert calls and len(mesh.vertices) > n0 and len(mesh.edges) > e0
        assert not mesh.validate(verbose=False), "the written mesh needed no repair"
        # The fingerprint computed from the written arrays is the mesh's (the next stroke keeps the session).
        assert obj.depict_shading.result_hash == engine.mesh_hash(mesh)
        R = np.empty(len(mesh.vertices) * 3)
        mesh.attributes["rest"].data.foreach_get("vector", R)
        edges = np.empty(len(mesh.edges) * 2, dtype=np.int64)
        mesh.edges.foreach_get("vertices", edges)
        edges = {tuple(sorted(e)) for e in edges.reshape(-1, 2).tolist()}
        assert len(edges) == len(mesh.edges)
        faces = {tuple(sorted(pair)) for polygon in mesh.polygons
                 for pair in zip(polygon.vertices, list(polygon.vertices[1:]) + [polygon.vertices[0]])}
        assert edges == faces, "no loose edge"
        results.append((positions(mesh), R, edges,
                        polygons_by_corners(mesh, mesh.uv_layers.active.name, "tint")))
    (V1, R1, E1, P1), (V2, R2, E2, P2) = results
    np.testing.assert_array_equal(V1, V2)
    np.testing.assert_allclose(R1, R2, atol=1e-6)
    assert E1 == E2
    assert P1.keys() == P2.keys()
    for corners, (material, smooth, uv, tint) in P1.items():
        assert (material, smooth) == P2[corners][:2], corners
        np.testing.assert_allclose(uv, P2[corners][2], atol=1e-5)
        np.testing.assert_allclose(tint, P2[corners][3], atol=1e-5)


def test_a_stroke_on_a_mesh_wound_inward_names_the_fix(addon):
    """An open sphere (one face gone) with its faces wound inward: the stroke sees no front, and
    its refusal comes with the reason and the fix (Recalculate Outside), not only "the stroke
    misses the mesh". Wound outward again, the same stroke applies with no warning."""
    stroke_operator = importlib.import_module(addon.__name__ + ".shading.operators.stroke")
    api = addon.shading.api
    for obj in list(bpy.data.objects):
        if obj.type == 'MESH':
            bpy.data.objects.remove(obj)
    bpy.ops.mesh.primitive_uv_sphere_add(segments=24, ring_count=12, radius=0.4)
    obj = bpy.context.active_object
    setup_camera()

    def rewound(delete_bottom):
        bm = bmesh.new()
        bm.from_mesh(obj.data)
        if delete_bottom:
            bmesh.ops.delete(bm, geom=[min(bm.faces, key=lambda f: f.calc_center_median().z)], context='FACES')
        bmesh.ops.reverse_faces(bm, faces=bm.faces[:])
        bm.to_mesh(obj.data)
        bm.free()
        obj.data.update()

    def stroke():
        view, problem = api.stroke_view(bpy.context, 'CAMERA')
        assert problem is None
        line = np.array([(to_image(x), to_image(0.1)) for x in np.linspace(-0.25, 0.25, 20)])
        params = api.build_params(bpy.context, bpy.context.scene.depict_shading, line * np.array(view[2]), view)
        op = Reports()
        return stroke_operator.run_stroke(op, bpy.context, params), op

    rewound(delete_bottom=True)
    before = snapshot(obj.data)
    status, op = stroke()
    assert status == {'CANCELLED'} and "misses the mesh" in op.of('ERROR')[0]
    warning, = op.of('WARNING')
    assert "'Sphere' looks inside out" in warning and "Recalculate Outside" in warning
    assert_unchanged(before, snapshot(obj.data))
    rewound(delete_bottom=False)
    status, op = stroke()
    assert status == {'FINISHED'} and op.of('WARNING') == [], op.log
