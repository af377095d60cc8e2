"""Bad meshes get one report in Blender's terms, and the scene is left as it was.

Every tool reads a mesh through the bridge (bridge/mesh.py triangulate,
bridge/validation.py): a message names the polygon, edge or vertex index
Blender shows (Edit Mode, Spreadsheet), not a triangle of the
triangulation or a row of a compacted array, and says what to do. Valid
n-gons with collinear corners (Dissolve Faces leaves them) are no error;
coordinates near float32's limits and inside-out meshes are.
"""

import re

import bmesh
import bpy
import numpy as np
import pytest

import real_data
from mesh_state import assert_unchanged, mesh_from_pydata, positions, snapshot
from test_texture_support import write_image

NGON_ERRORS = r"(?i)degenerate|no area|zero.area"


def grid(cuts=6):
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=cuts, y_subdivisions=cuts, size=2.0)
    return bpy.context.active_object


def dissolve(obj, select):
    """Dissolve Faces on the polygons whose centres pass select(centre): one n-gon."""
    bm = bmesh.new()
    bm.from_mesh(obj.data)
    faces = [f for f in bm.faces if select(f.calc_center_median())]
    bmesh.ops.dissolve_faces(bm, faces=faces, use_verts=False)
    bm.to_mesh(obj.data)
    bm.free()
    obj.data.update()
    return obj


def dissolved_cube():
    """A cube cut 4 x 4 per side whose top side is one 16-gon with collinear corners."""
    bpy.ops.mesh.primitive_cube_add(size=2.0)
    obj = bpy.context.active_object
    bm = bmesh.new()
    bm.from_mesh(obj.data)
    bmesh.ops.subdivide_edges(bm, edges=bm.edges[:], cuts=3, use_grid_fill=True)
    bm.to_mesh(obj.data)
    bm.free()
    return dissolve(obj, lambda c: c.z > 0.99)


def analyze():
    return bpy.ops.depict.analyze_mesh()


def refused(call, obj, *patterns):
    """call() raises the operator's ERROR report matching every pattern, and obj is untouched."""
    before = snapshot(obj.data)
    with pytest.raises(RuntimeError) as error:
        call()
    message = str(error.value)
    for pattern in patterns:
        assert re.search(pattern, message), f"{pattern!r} not in: {message}"
    assert "Traceback" not in message
    assert_unchanged(before, snapshot(obj.data))
    return message


# ---- n-gons with collinear corners are valid


def test_dissolved_ngon_triangulates_without_zero_area_triangles(addon):
    obj = dissolved_cube()
    mesh = obj.data
    totals = np.array([p.loop_total for p in mesh.polygons])
    assert totals.max() == 16  # the 16-gon: 12 of its corners lie on its sides' lines
    tris = addon.bridge.mesh.triangulate(mesh)
    assert not addon.native.load().degenerate_faces(tris.V, tris.F).any()
    # Same triangles per polygon as Blender's, each corner the loop it names.
    assert np.array_equal(np.bincount(tris.triangle_polygons, minlength=len(totals)), totals - 2)
    loop_vertex = addon.bridge.mesh.loop_vertices(mesh)
    assert np.array_equal(loop_vertex[tris.triangle_loops], tris.F)
    starts = np.array([p.loop_start for p in mesh.polygons])
    corner_polygon = np.searchsorted(starts, tris.triangle_loops, side="right") - 1
    assert np.array_equal(corner_polygon, np.repeat(tris.triangle_polygons[:, None], 3, axis=1))
    # The 16-gon is tiled: its triangles cover its area (4) exactly, all facing up.
    V, F = tris.V, tris.F[tris.triangle_polygons == int(np.argmax(totals))]
    cross = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    assert np.all(cross[:, 2] > 0.0)
    assert cross[:, 2].sum() / 2 == pytest.approx(4.0, rel=1e-6)
    addon.native.load().validate_mesh(tris.V, tris.F)


def test_dissolved_ngon_is_analyzed(addon):
    obj = dissolve(grid(6), lambda c: abs(c.x) < 0.5 and abs(c.y) < 0.5)
    assert max(p.loop_total for p in obj.data.polygons) > 4
    assert analyze() == {'FINISHED'}
    H = np.array([d.value for d in obj.data.attributes["depict_mean_curvature"].data])
    assert np.abs(H).max() < 1e-9  # a plane: zero curvature inside, 0 on the boundary by definition


def test_dissolved_cube_takes_a_texture(addon, tmp_path):
    obj = dissolved_cube()
    picture = write_image(tmp_path / "picture.png", 32, 32)
    # Polygon of the 16-gon, at its centre.
    tris = addon.bridge.mesh.triangulate(obj.data)
    top = int(np.argmax([p.loop_total for p in obj.data.polygons]))
    face = int(np.flatnonzero(tris.triangle_polygons == top)[0])
    assert bpy.ops.depict.add_texture(filepath=str(picture), face=face, barycentric=(1 / 3, 1 / 3, 1 / 3),
                                      height=0.5) == {'FINISHED'}


# ---- messages name Blender's own elements


def test_zero_area_polygon_is_named_by_its_polygon_index(addon):
    # Two quads (four triangles) before a triangle with three collinear corners:
    # its triangle is 4, its polygon 2.
    vertices = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (2, 0, 0), (2, 1, 0), (3, 0, 0), (4, 0, 0), (5, 0, 0)]
    obj = mesh_from_pydata("Flat", vertices, [(0, 1, 2, 3), (1, 4, 5, 2), (6, 7, 8)])
    message = refused(analyze, obj, r"Polygon 2 of 'Flat' has no area", r"Merge by Distance")
    assert "face 4" not in message


def test_non_finite_vertex_is_named_by_its_blender_index(addon):
    # Vertices 0 and 1 are loose: the solver's arrays drop them, the message must not.
    vertices = [(9, 9, 9), (8, 8, 8), (0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)]
    obj = mesh_from_pydata("Loose", vertices, [(2, 3, 4, 5)])
    obj.data.vertices[4].co = (float("nan"), 0.0, 0.0)
    refused(analyze, obj, r"Vertex 4 of 'Loose' has a coordinate that is not a number", r"Spreadsheet")


def test_non_manifold_edge_is_named_by_its_edge_index(addon):
    vertices = [(0, 0, 0), (1, 0, 0), (0.5, 1, 0), (0.5, -1, 0), (0.5, 0, 1)]
    obj = mesh_from_pydata("Fin", vertices, [(0, 1, 2), (1, 0, 3), (0, 1, 4)])
    edge = next(e.index for e in obj.data.edges if set(e.vertices) == {0, 1})
    refused(analyze, obj, rf"Edge {edge} \(vertices [01] and [01]\) of 'Fin' is shared by 3 faces \(polygons 0, 1 and 2\)",
            r"Select All by Trait > Non Manifold")


def test_bowtie_vertex_is_named(addon):
    vertices = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (-1, 0, 0), (-1, -1, 0), (5, 5, 5)]
    obj = mesh_from_pydata("Bowtie", [vertices[5]] + vertices[:5], [(1, 2, 3), (1, 4, 5)])
    refused(analyze, obj, r"Vertex 1 of 'Bowtie' joins 2 groups of faces", r"Non Manifold")


def test_inconsistent_winding_says_recalculate_outside(addon):
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=3, y_subdivisions=3, size=2.0)
    obj = bpy.context.active_object
    bm = bmesh.new()
    bm.from_mesh(obj.data)
    bm.faces.ensure_lookup_table()
    bm.faces[4].normal_flip()
    bm.to_mesh(obj.data)
    bm.free()
    message = refused(analyze, obj, r"face opposite ways", r"Recalculate Outside")
    assert re.search(r"Polygons (4 and \d+|\d+ and 4) of .Grid.", message)


def test_inside_out_cube_says_recalculate_outside(addon):
    bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=2)
    obj = bpy.context.active_object
    bm = bmesh.new()
    bm.from_mesh(obj.data)
    bmesh.ops.reverse_faces(bm, faces=bm.faces[:])
    bm.to_mesh(obj.data)
    bm.free()
    refused(analyze, obj, r"'Icosphere' is inside out", r"Recalculate Outside")


def test_an_open_scan_wound_inward_is_named_with_the_fix(addon, tmp_path):
    """libcgal-demo's head scan is open (its neck) and 99.5% of its faces point
    toward its centre: closed by fans over its holes, its volume is negative.
    Depict warns (the inside of an open mesh may be meant); Recalculate Outside
    ends the warning. A bowl, open wide, is not judged either way."""
    if not real_data.available():
        pytest.skip("libcgal-demo's data is not installed")
    validation = addon.bridge.validation
    V, F = real_data.mesh("head")
    obj = mesh_from_pydata("head", V, F)
    V, F = np.asarray(V, dtype=np.float64), np.ascontiguousarray(F, dtype=np.int32)
    warning = validation.check_geometry(V, F, obj.data)
    assert warning is not None and re.search(r"'head' looks inside out.*Recalculate Outside", warning)
    assert validation.check_geometry(V, np.ascontiguousarray(F[:, ::-1]), obj.data) is None
    assert validation.check_geometry(V, F, obj.data, orientation=False) is None
    # Add Texture passes the warning on, and still adds the texture.
    texture = addon.texture.api
    picture = bpy.data.images.load(str(write_image(tmp_path / "picture.png", 32, 32)))
    point = texture.surface_point_near(obj, V.mean(axis=0))
    layer, warnings = texture.add_texture(obj, picture, point, height=0.1 * float(np.ptp(V[:, 2])))
    assert layer is not None and any("looks inside out" in w for w in warnings), warnings
    bpy.ops.mesh.primitive_uv_sphere_add(segments=16, ring_count=8)
    bowl = bpy.context.active_object
    bm = bmesh.new()
    bm.from_mesh(bowl.data)
    bmesh.ops.delete(bm, geom=[f for f in bm.faces if f.calc_center_median().z > 0.0], context='FACES')
    bmesh.ops.reverse_faces(bm, faces=bm.faces[:])
    bm.to_mesh(bowl.data)
    bm.free()
    bowl.data.calc_loop_triangles()
    P = positions(bowl.data).astype(np.float64)
    T = np.array([t.vertices[:] for t in bowl.data.loop_triangles], dtype=np.int32)
    assert addon.bridge.triangles.capped_volume(P, T)[0] < 0.0
    assert validation.check_geometry(P, T, bowl.data) is None


@pytest.mark.parametrize("scale, pattern", [(1e30, r"coordinates as large as 1e\+30"),
                                            (1e-30, r"measures only .* across")])
def test_extreme_scale_is_refused(addon, scale, pattern):
    bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=2)
    obj = bpy.context.active_object
    V = positions(obj.data) * scale
    obj.data.vertices.foreach_set("co", V.astype(np.float32).ravel())
    obj.data.update()
    refused(analyze, obj, pattern, r"Scale it")


# ---- every tool that reads a mesh refuses the same way


def bad_meshes():
    def nan_vertex():
        obj = grid(4)
        obj.data.vertices[7].co = (float("nan"), 0.0, 0.0)
        return obj, r"Vertex 7 of 'Grid' has a coordinate that is not a number or infinite"

    def huge():
        obj = grid(4)
        obj.data.vertices.foreach_set("co", (positions(obj.data) * 1e30).astype(np.float32).ravel())
        obj.data.update()
        return obj, r"coordinates as large as"

    def inside_out():
        bpy.ops.mesh.primitive_uv_sphere_add(segments=16, ring_count=8)
        obj = bpy.context.active_object
        bm = bmesh.new()
        bm.from_mesh(obj.data)
        bmesh.ops.reverse_faces(bm, faces=bm.faces[:])
        bm.to_mesh(obj.data)
        bm.free()
        return obj, r"inside out.*Recalculate Outside"

    return {"non-finite": nan_vertex, "huge": huge, "inside-out": inside_out}


@pytest.mark.parametrize("kind", sorted(bad_meshes()))
def test_texture_refuses_bad_meshes_in_blender_terms(addon, tmp_path, kind):
    obj, pattern = bad_meshes()[kind]()
    picture = write_image(tmp_path / "picture.png", 32, 32)
    refused(lambda: bpy.ops.depict.add_texture(filepath=str(picture), face=0, barycentric=(1 / 3, 1 / 3, 1 / 3),
                                               height=0.5), obj, r"No texture here", pattern)


# ---- shading strokes


@pytest.mark.parametrize("kind", sorted(bad_meshes()))
def test_shading_refuses_bad_meshes_in_blender_terms(addon, kind):
    from test_shading_stroke import setup_camera, vertical_stroke
    obj, pattern = bad_meshes()[kind]()
    setup_camera()
    refused(vertical_stroke, obj, r"No shading strokes here", pattern)


def test_shading_refuses_a_non_finite_stroke_point(addon):
    from test_shading_stroke import flat_patch, vertical_stroke
    obj = flat_patch(frozen_left=False)
    points = [{"name": "", "co": (0.5, v)} for v in (0.2, float("nan"), 0.8)]
    refused(lambda: vertical_stroke(points=points), obj, r"not a finite number")


def test_mirrored_object_takes_shading_strokes(addon):
    # Scale -1 winds the faces backwards in the world; the stroke must still
    # find the front of the surface, and move what lies under it.
    from test_shading_stroke import flat_patch, vertical_stroke
    obj = flat_patch(frozen_left=False)
    obj.scale = (-1.0, 1.0, 1.0)
    bpy.context.view_layer.update()
    before = positions(obj.data)
    assert vertical_stroke(x=0.1) == {'FINISHED'}
    after = positions(obj.data)[: len(before)]
    moved = np.linalg.norm(after - before, axis=1)
    assert moved.max() > 1e-4
    # World x = 0.1 is local x = -0.1: the displacement is centred there.
    centre = float(np.sum(before[:, 0] * moved) / moved.sum())
    assert centre == pytest.approx(-0.1, abs=0.05)


def test_bake_refuses_a_mesh_that_became_non_finite(addon, tmp_path):
    from test_texture_support import curved_grid, point_above
    obj = curved_grid(8)
    face, bary = point_above(obj, 0.0, 0.0)
    picture = write_image(tmp_path / "picture.png", 32, 32)
    assert bpy.ops.depict.add_texture(filepath=str(picture), face=face, barycentric=bary, height=0.8) == {'FINISHED'}
    obj.data.vertices[3].co = (0.0, float("nan"), 0.0)
    images = set(bpy.data.images.keys())
    refused(lambda: bpy.ops.depict.bake_textures(resolution=32, margin=1), obj,
            r"Vertex 3 of 'Curved' has a coordinate that is not a number")
    assert set(bpy.data.images.keys()) == images
