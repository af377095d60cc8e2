"""depict.analyze_mesh: exact values on good meshes, clear errors and no change on bad ones, undo."""

import importlib

import bpy
import numpy as np
import pytest

from mesh_state import assert_unchanged, attribute_values, mesh_from_pydata, ngon_mesh, snapshot

H = "depict_mean_curvature"
COLOR = "depict_mean_curvature_color"


def curvature_of(obj):
    return attribute_values(obj.data.attributes[H])


def test_icosphere_mean_curvature_is_one_over_radius(addon):
    bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=4, radius=2.0)
    obj = bpy.context.object
    assert bpy.ops.depict.analyze_mesh() == {'FINISHED'}
    values = curvature_of(obj)
    assert values.shape == (len(obj.data.vertices),)
    # A sphere of radius r has H = 1/r everywhere (positive: outward normals).
    np.testing.assert_allclose(values, 0.5, rtol=2e-3)
    colors = obj.data.attributes[COLOR]
    assert (colors.data_type, colors.domain) == ('FLOAT_COLOR', 'POINT')
    assert obj.data.color_attributes.active_color.name == COLOR
    # Convex everywhere: every colour is on the red side (red 1, blue < 1).
    rgba = attribute_values(colors)
    assert np.all(rgba[:, 0] == 1.0) and np.all(rgba[:, 2] < 0.1)


def test_operator_agrees_with_the_python_api(addon):
    bpy.ops.mesh.primitive_monkey_add()
    obj = bpy.context.object
    assert bpy.ops.depict.analyze_mesh() == {'FINISHED'}
    bridge, triangles = addon.bridge.mesh, addon.bridge.triangles
    curvature = importlib.import_module(addon.__name__ + ".utils.curvature")
    tris = bridge.triangulate(obj.data)
    used, F = triangles.compact(tris.F, tris.V.shape[0])
    V = triangles.as_vertices(tris.V[used])
    expected = curvature.mean_curvature(addon.native.load(), V, F, triangles.boundary_vertices(F, used.size))
    full = triangles.scatter(expected, used, tris.V.shape[0])
    assert np.array_equal(curvature_of(obj), full.astype(np.float32).astype(np.float64))


def test_leaves_everything_else_alone(addon):
    bpy.ops.mesh.primitive_monkey_add()
    mesh = bpy.context.object.data
    mesh.uv_layers.new(name="Other")
    before = snapshot(mesh)
    assert bpy.ops.depict.analyze_mesh() == {'FINISHED'}
    assert_unchanged(before, snapshot(mesh), written={H, COLOR})


def test_loose_geometry_and_ngons(addon):
    obj = ngon_mesh()
    assert bpy.ops.depict.analyze_mesh() == {'FINISHED'}
    values = curvature_of(obj)
    assert values.shape == (12,)
    assert np.all(np.isfinite(values))
    assert np.all(values[9:] == 0.0)  # loose vertices
    assert np.all(values[:9] == 0.0)  # every face vertex is on the boundary of this open patch


def _non_manifold_edge():
    # Three triangles around the edge 0-1.
    vertices = [(0, 0, 0), (1, 0, 0), (0.5, 1, 0), (0.5, -1, 0), (0.5, 0, 1)]
    return mesh_from_pydata("NonManifold", vertices, [(0, 1, 2), (1, 0, 3), (0, 1, 4)])


def _zero_area_face():
    # A tetrahedron-like fan plus one triangle with three collinear corners.
    vertices = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1), (2, 0, 0), (3, 0, 0)]
    faces = [(0, 2, 1), (0, 1, 3), (1, 2, 3), (0, 3, 2), (1, 4, 5)]
    return mesh_from_pydata("ZeroArea", vertices, faces)


@pytest.mark.parametrize("make, problem", [
    (_non_manifold_edge, r"(?i)non.manifold"),
    (_zero_area_face, r"(?i)degenerate|zero.area"),
])
def test_bad_mesh_reports_clear_error_and_is_untouched(addon, make, problem):
    obj = make()
    before = snapshot(obj.data)
    with pytest.raises(RuntimeError, match=problem) as error:
        bpy.ops.depict.analyze_mesh()
    assert "Cannot analyze: " in str(error.value) and f"'{obj.data.name}'" in str(error.value)
    assert_unchanged(before, snapshot(obj.data))
    assert H not in obj.data.attributes and COLOR not in obj.data.attributes


def test_poll(addon):
    bpy.ops.mesh.primitive_cube_add()
    assert bpy.ops.depict.analyze_mesh.poll()
    bpy.ops.object.mode_set(mode='EDIT')
    assert not bpy.ops.depict.analyze_mesh.poll()
    bpy.ops.object.mode_set(mode='OBJECT')
    bpy.ops.object.camera_add()
    assert not bpy.ops.depict.analyze_mesh.poll()


def test_undo_and_redo(addon):
    # Headless Blender starts without an undo stack; an explicit push in a
    # window context creates it. bpy.ops only pushes an undo step for an
    # operator when called with undo=True (the second positional argument).
    window = bpy.context.window_manager.windows[0]
    with bpy.context.temp_override(window=window, screen=window.screen):
        bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=2)
        name = bpy.context.object.name
        bpy.ops.ed.undo_push(message="before analyze")
        assert bpy.ops.depict.analyze_mesh('EXEC_DEFAULT', True) == {'FINISHED'}
        assert H in bpy.data.objects[name].data.attributes
        bpy.ops.ed.undo()
        # Undo reloads the data: look the object up again.
        assert H not in bpy.data.objects[name].data.attributes
        bpy.ops.ed.redo()
        assert H in bpy.data.objects[name].data.attributes
