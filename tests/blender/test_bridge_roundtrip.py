"""Mesh bridge: triangulation maps, and writes that change only what they mean to.

On Suzanne (quads and triangles, an extra UV map, materials, attributes of
several types and domains) and on a mesh with an n-gon, a loose vertex and a
loose edge.
"""

import bpy
import numpy as np
import pytest

from mesh_state import assert_unchanged, ngon_mesh, snapshot


def decorate(obj):
    """Give the mesh data that the bridge must leave alone."""
    mesh = obj.data
    rng = np.random.default_rng(7)
    if not mesh.uv_layers:
        mesh.uv_layers.new(name="UVMap")
    other = mesh.uv_layers.new(name="Other")
    other.data.foreach_set("uv", rng.random(len(mesh.loops) * 2).astype(np.float32))
    mesh.uv_layers.active_index = 0
    for name in ("Red", "Blue"):
        mesh.materials.append(bpy.data.materials.new(name))
    mesh.polygons.foreach_set(
        "material_index", (np.arange(len(mesh.polygons)) % 2).astype(np.int32)
    )
    for name, data_type, domain, key, width in (
        ("weight", 'FLOAT', 'POINT', "value", 1),
        ("face_id", 'INT', 'FACE', "value", 1),
        ("corner_dir", 'FLOAT_VECTOR', 'CORNER', "vector", 3),
        ("tint", 'FLOAT_COLOR', 'POINT', "color", 4),
    ):
        attribute = mesh.attributes.new(name, data_type, domain)
        values = rng.random(len(attribute.data) * width)
        attribute = mesh.attributes[name]
        attribute.data.foreach_set(key, values.astype(np.int32 if data_type == 'INT' else np.float32))
    mesh.update()
    return mesh


@pytest.fixture(params=["suzanne", "ngons"])
def mesh(request):
    if request.param == "suzanne":
        bpy.ops.mesh.primitive_monkey_add()
        obj = bpy.context.object
    else:
        obj = ngon_mesh()
    return decorate(obj)


def test_triangle_maps(addon, mesh):
    bridge = addon.bridge.mesh
    tris = bridge.triangulate(mesh)
    V, F = tris.V, tris.F
    assert V.dtype == np.float64 and V.shape == (len(mesh.vertices), 3) and V.flags.c_contiguous
    assert F.dtype == np.int32 and F.shape[1] == 3 and F.flags.c_contiguous
    # A polygon with k corners gives k - 2 triangles.
    totals = np.array([p.loop_total for p in mesh.polygons])
    assert F.shape[0] == int((totals - 2).sum())
    assert np.array_equal(np.bincount(tris.triangle_polygons, minlength=len(totals)), totals - 2)
    # Each triangle corner is a loop of its polygon, at the triangle's vertex.
    loop_vertex = bridge.loop_vertices(mesh)
    assert np.array_equal(loop_vertex[tris.triangle_loops], F)
    starts = np.array([p.loop_start for p in mesh.polygons])[tris.triangle_polygons]
    ends = starts + totals[tris.triangle_polygons]
    assert np.all((tris.triangle_loops >= starts[:, None]) & (tris.triangle_loops < ends[:, None]))
    # Every loop of every polygon is a corner of some triangle.
    assert np.array_equal(np.unique(tris.triangle_loops), np.arange(len(mesh.loops)))
    # Blender's own loop triangles, read one by one (Blender 4 takes bulk copies of other arrays).
    assert F.tolist() == [list(t.vertices) for t in mesh.loop_triangles]
    assert tris.triangle_polygons.tolist() == [t.polygon_index for t in mesh.loop_triangles]
    # Positions are Blender's float32 values exactly.
    expected = np.array([v.co[:] for v in mesh.vertices], dtype=np.float32)
    assert np.array_equal(V, expected.astype(np.float64))


def test_loop_arrays_are_the_loops_own(addon, mesh):
    """Each loop's vertex and edge, read through Blender 4's corner attributes where they exist
    (Blender 3.4 reads the loops), equal the loops' own properties, one by one."""
    bridge = addon.bridge.mesh
    assert bridge.loop_vertices(mesh).tolist() == [loop.vertex_index for loop in mesh.loops]
    assert bridge.loop_edges(mesh).tolist() == [loop.edge_index for loop in mesh.loops]
    if bpy.app.version >= (4, 0, 0):
        assert mesh.attributes.get(".corner_vert") is not None, "the fast path is taken"


def test_polygon_sizes_are_the_polygons_own(addon, mesh):
    """Counted from the loop triangles on Blender 4 and 5, read on Blender 3.4: the same as each
    polygon's loop_total, one by one."""
    assert addon.bridge.mesh.polygon_sizes(mesh).tolist() == [p.loop_total for p in mesh.polygons]


def test_polygon_sizes_tell_apart_meshes_whose_loops_match(addon):
    """Two meshes with the same positions and the same loops' vertices, split into polygons of
    4 + 3 and 3 + 4 corners: the texture cache's key (polygon_sizes) tells them apart."""
    V = [(0, 0, 0), (1, 0, 0), (2, 0, 0), (2, 1, 0), (1.5, 2, 0), (1, 1, 0), (0, 1, 0)]
    sizes, loops = [], []
    for faces in ([(0, 1, 5, 6), (1, 2, 3)], [(0, 1, 5), (6, 1, 2, 3)]):
        mesh = bpy.data.meshes.new("sizes")
        mesh.from_pydata(V, [], faces)
        mesh.update()
        sizes.append(addon.bridge.mesh.polygon_sizes(mesh).tolist())
        loops.append([loop.vertex_index for loop in mesh.loops])
    assert loops[0] == loops[1]
    assert sizes == [[4, 3], [3, 4]]


def test_compact_drops_loose_geometry(addon):
    mesh = ngon_mesh().data
    tris = addon.bridge.mesh.triangulate(mesh)
    used, F = addon.bridge.triangles.compact(tris.F, tris.V.shape[0])
    assert np.array_equal(used, np.arange(9))  # 9, 10, 11 are loose
    assert np.array_equal(used[F], tris.F)


def test_positions_written_back_unchanged(addon, mesh):
    before = snapshot(mesh)
    bridge = addon.bridge.mesh
    bridge.write_positions(mesh, bridge.triangulate(mesh).V)
    assert_unchanged(before, snapshot(mesh))


def test_positions_written_back_modified(addon, mesh):
    before = snapshot(mesh)
    bridge = addon.bridge.mesh
    V = bridge.triangulate(mesh).V
    moved = V * 1.25 + np.array([0.5, -1.0, 2.0])
    bridge.write_positions(mesh, moved)
    after = snapshot(mesh)
    assert np.array_equal(after["positions"], moved.astype(np.float32).astype(np.float64))
    assert_unchanged(before, after, ignore={"positions"})


def test_uv_map_per_vertex(addon, mesh):
    before = snapshot(mesh)
    bridge = addon.bridge.mesh
    V = bridge.triangulate(mesh).V
    uv = V[:, :2] * 0.5 + 0.25
    bridge.write_uv_map(mesh, "DepictUV", uv)
    after = snapshot(mesh)
    expected = uv[bridge.loop_vertices(mesh)].astype(np.float32).astype(np.float64)
    assert np.array_equal(after["uv"]["DepictUV"], expected)
    assert_unchanged(before, after, written={"DepictUV"})
    # Writing it again replaces the values in place, still touching nothing else.
    bridge.write_uv_map(mesh, "DepictUV", uv[:, ::-1])
    again = snapshot(mesh)
    assert list(again["uv"]) == list(after["uv"])
    assert_unchanged(before, again, written={"DepictUV"})


def test_uv_map_per_triangle_corner(addon, mesh):
    before = snapshot(mesh)
    bridge = addon.bridge.mesh
    tris = bridge.triangulate(mesh)
    # Values that depend on the loop, not only on the vertex (a seam everywhere).
    corner_uv = np.stack([tris.triangle_loops * 0.001, tris.F * 0.01], axis=2)
    bridge.write_uv_map(mesh, "DepictUV", corner_uv, triangles=tris)
    after = snapshot(mesh)
    expected = np.empty((len(mesh.loops), 2))
    expected[tris.triangle_loops.ravel()] = corner_uv.reshape(-1, 2)
    assert np.array_equal(after["uv"]["DepictUV"], expected.astype(np.float32).astype(np.float64))
    assert_unchanged(before, after, written={"DepictUV"})


def test_existing_uv_map_overwritten_others_kept(addon, mesh):
    before = snapshot(mesh)
    bridge = addon.bridge.mesh
    uv = np.zeros((len(mesh.vertices), 2)) + 0.5
    bridge.write_uv_map(mesh, "Other", uv)
    after = snapshot(mesh)
    assert np.all(after["uv"]["Other"] == 0.5)
    assert_unchanged(before, after, written={"Other"})


def test_point_attribute(addon, mesh):
    before = snapshot(mesh)
    bridge = addon.bridge.mesh
    values = np.linspace(-1.0, 1.0, len(mesh.vertices))
    bridge.write_attribute(mesh, "depict_test", values, 'FLOAT', 'POINT')
    after = snapshot(mesh)
    assert after["attributes"]["depict_test"][:2] == ('FLOAT', 'POINT')
    assert np.array_equal(after["attributes"]["depict_test"][2], values.astype(np.float32).astype(np.float64))
    assert_unchanged(before, after, written={"depict_test"})
    # The same name with another type replaces it.
    bridge.write_attribute(mesh, "depict_test", np.ones((len(mesh.vertices), 3)), 'FLOAT_VECTOR', 'POINT')
    assert snapshot(mesh)["attributes"]["depict_test"][:2] == ('FLOAT_VECTOR', 'POINT')


def test_wrong_shapes_rejected_before_writing(addon, mesh):
    before = snapshot(mesh)
    bridge = addon.bridge.mesh
    with pytest.raises(ValueError, match="shape"):
        bridge.write_positions(mesh, np.zeros((3, 3)))
    with pytest.raises(ValueError, match="shape"):
        bridge.write_uv_map(mesh, "DepictUV", np.zeros((5, 2)))
    with pytest.raises(ValueError, match="shape"):
        bridge.write_attribute(mesh, "depict_test", np.zeros(2), 'FLOAT', 'POINT')
    assert_unchanged(before, snapshot(mesh))
