"""depict.shading_stroke in other views and with the other brushes: a perspective scene camera
and a transformed object, silhouette and highlight-motion strokes, the Sun lamp, the sculpt mask."""

import math

import bpy
import numpy as np
import pytest

from mesh_state import positions
from test_shading_stroke import flat_patch, setup_camera


def native(addon):
    return addon.native.load().shading


def camera_of(addon):
    views = __import__(addon.__name__ + ".shading.views", fromlist=["views"])
    view, window, size = views.camera_view(bpy.context.scene, bpy.context.evaluated_depsgraph_get())
    return native(addon).Camera.from_view_and_window(view, window, size[0], size[1]), view, window, size


def pixel_ray(view, window, size, q):
    """World origin and direction of the camera ray through pixel q."""
    inverse = np.linalg.inv(window @ view)
    ndc = np.array([2 * q[0] / size[0] - 1, 2 * q[1] / size[1] - 1])
    near = inverse @ np.array([*ndc, -1.0, 1.0])
    far = inverse @ np.array([*ndc, 1.0, 1.0])
    near, far = near[:3] / near[3], far[:3] / far[3]
    return near, (far - near) / np.linalg.norm(far - near)


def stroke(points, **kw):
    args = dict(space='CAMERA', light_source='VIEW', kind='SHADING', mode='MULTIPLY', value=0.7, width=30.0,
                softness=0.0, points=[{"name": "", "co": tuple(p)} for p in points])
    args.update(kw)
    return bpy.ops.depict.shading_stroke(**args)


def test_perspective_camera_and_transformed_object(addon):
    obj = flat_patch(cuts=30, frozen_left=False)
    obj.location = (0.2, -0.1, 0.3)
    obj.rotation_euler = (0.35, -0.2, 0.4)
    obj.scale = (1.3, 1.1, 1.0)
    cam = bpy.context.scene.camera
    cam.data.type = 'PERSP'
    cam.data.lens = 35.0
    cam.location = (0.4, -1.6, 2.4)
    cam.rotation_euler = (math.radians(35), 0.0, math.radians(10))
    bpy.context.view_layer.update()
    camera, view, window, size = camera_of(addon)
    center = camera.project(np.array(obj.matrix_world.translation))
    # A vertical image line through the patch's centre.
    points = [(center[0] / size[0], center[1] / size[1] + t) for t in np.linspace(-0.12, 0.12, 20)]
    V0 = positions(obj.data)
    assert stroke(points, roi_radius=80.0) == {'FINISHED'}
    V = positions(obj.data)[: len(V0)]
    # Outside the ROI (80 px in the image) nothing moved, bit for bit.
    M = np.array([list(row) for row in obj.matrix_world])
    world = V0 @ M[:3, :3].T + M[:3, 3]
    image = np.array([camera.project(p) for p in world])
    distance = np.abs(image[:, 0] - center[0])
    assert np.sum(distance > 85) > 100
    np.testing.assert_array_equal(V[distance > 85], V0[distance > 85])
    assert not np.array_equal(V, V0)
    # Flat shading along the base curve: rho = <n, l> reaches 0.7 I_0, light = the view's +z.
    light = view[2, :3] / np.linalg.norm(view[2, :3])
    depsgraph = bpy.context.evaluated_depsgraph_get()
    n0 = np.linalg.inv(M[:3, :3]).T @ np.array([0.0, 0.0, 1.0])  # normals: inverse transpose
    n0 /= np.linalg.norm(n0)
    i0 = n0 @ light
    rho = []
    for t in np.linspace(-0.07, 0.07, 9):
        q = (center[0], center[1] + t * size[1])
        origin, direction = pixel_ray(view, window, size, q)
        hit, _location, _normal, index, hit_obj, _ = bpy.context.scene.ray_cast(depsgraph, origin, direction)
        assert hit and hit_obj == obj
        # The hit polygon's normal, to world with the inverse transpose (Blender 5.0's ray_cast
        # normal differs from 3.4's under non-uniform scale).
        normal = np.linalg.inv(M[:3, :3]).T @ np.array(obj.data.polygons[index].normal)
        rho.append(normal @ light / np.linalg.norm(normal))
    np.testing.assert_allclose(rho, 0.7 * i0, rtol=0.02)


def sphere(subdivisions=4):
    for o in list(bpy.data.objects):
        if o.type == 'MESH':
            bpy.data.objects.remove(o)
    bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=subdivisions, radius=0.5)
    setup_camera()
    return bpy.context.active_object


def test_silhouette_stroke_folds_the_surface(addon):
    obj = sphere()
    # Camera space: 0.5 is the centre, the sphere's image radius is 0.5 / 1.25 = 0.4.
    points = [(0.5 + x, 0.5 + 0.15) for x in np.linspace(-0.17, 0.17, 20)]

    def back_facing_front_faces():
        mesh = obj.data
        mesh.calc_loop_triangles()
        F = np.empty(len(mesh.loop_triangles) * 3, dtype=np.int64)
        mesh.loop_triangles.foreach_get("vertices", F)
        V = positions(mesh)
        T = V[F.reshape(-1, 3)]
        n = np.cross(T[:, 1] - T[:, 0], T[:, 2] - T[:, 0])
        c = T.mean(axis=1)
        near = (c[:, 2] > 0) & (np.abs(c[:, 1] - 0.15 * 1.25) < 0.05) & (np.abs(c[:, 0]) < 0.2)
        return int(np.sum(near & (n[:, 2] < 0)))

    assert back_facing_front_faces() == 0
    assert stroke(points, kind='SILHOUETTE', width=30.0, softness=0.2) == {'FINISHED'}
    assert back_facing_front_faces() > 10
    assert obj.depict_shading.strokes[0].kind == 'SILHOUETTE'


def gaussian_bump(addon):
    """The native tests' bump: a Gaussian bump on a 60-cut patch, 400 pixels per unit, and a light
    slightly off the view. Returns (mesh, camera, shading module, shading model)."""
    obj = flat_patch(cuts=60, frozen_left=False)
    setup_camera(ortho_scale=1.0)
    mesh = obj.data
    V = positions(mesh)
    V[:, 2] = 0.2 * np.exp(-(V[:, 0] ** 2 + V[:, 1] ** 2) / (2 * 0.12 ** 2))
    mesh.vertices.foreach_set("co", V.astype(np.float32).ravel())
    mesh.update()
    camera, _view, *_ = camera_of(addon)
    sh = native(addon)
    model = sh.ShadingModel()
    model.light = np.array([0.2, 0.0, 1.0]) / np.linalg.norm([0.2, 0.0, 1.0])
    return mesh, camera, sh, model


def test_highlight_motion_moves_the_highlight(addon):
    mesh, camera, sh, model = gaussian_bump(addon)

    def peak():
        tris = addon.bridge.mesh.triangulate(mesh)
        I = sh.vertex_intensities(tris.V, tris.F, camera, model)
        # The brightest highlight: on the bump's far flank, where the normal is the light.
        return camera.project(tris.V[np.argmax(I)])

    start = peak()
    end = start + np.array([0.0, 40.0])
    points = [tuple((start + t * (end - start)) / 400.0) for t in np.linspace(0, 1, 12)]
    assert stroke(points, kind='HIGHLIGHT_MOTION', light_source='DIRECTION',
                  light_direction=tuple(model.light), refine=False) == {'FINISHED'}
    assert np.linalg.norm(peak() - end) < 10.0


def test_highlight_motion_from_the_highlight_near_the_top(addon):
    # The bump has two point highlights on its +x side, one about 6 px
    # from the apex and a brighter one on the far flank (the one argmax finds). A stroke
    # started on the one near the top moves that one to its end (with refinement, the
    # operator's default); the far one is a different highlight.
    mesh, camera, sh, model = gaussian_bump(addon)

    def brightest(r0, r1):
        tris = addon.bridge.mesh.triangulate(mesh)
        I = sh.vertex_intensities(tris.V, tris.F, camera, model)
        r = np.hypot(tris.V[:, 0], tris.V[:, 1])
        I[(r < r0) | (r >= r1)] = -1.0
        return camera.project(tris.V[np.argmax(I)])

    top, far = brightest(0.0, 0.1), brightest(0.2, 0.45)
    centre = camera.project([0.0, 0.0, 0.0])
    assert np.linalg.norm(top - centre) < 10.0 and np.linalg.norm(far - centre) > 100.0
    end = top + np.array([0.0, 40.0])
    points = [tuple((top + t * (end - top)) / 400.0) for t in np.linspace(0, 1, 12)]
    assert stroke(points, kind='HIGHLIGHT_MOTION', light_source='DIRECTION',
                  light_direction=tuple(model.light)) == {'FINISHED'}
    assert np.linalg.norm(brightest(0.0, 0.15) - end) < 10.0


def test_sun_lamp_light(addon):
    flat_patch()
    points = [(0.52, 0.2), (0.52, 0.8)]
    with pytest.raises(RuntimeError, match="Sun lamp"):
        stroke(points, light_source='SUN')
    lamp = bpy.data.objects["Light"]
    lamp.data.type = 'SUN'
    lamp.rotation_euler = (0.3, 0.0, 0.0)
    bpy.context.view_layer.update()
    assert stroke(points, light_source='SUN', value=0.8) == {'FINISHED'}
    stored = np.array(bpy.context.active_object.depict_shading.strokes[0].light)
    expected = np.array(lamp.matrix_world.col[2][:3])
    np.testing.assert_allclose(stored, expected / np.linalg.norm(expected), atol=1e-6)


def paint_mask(obj, values):
    """Give obj a sculpt mask with these per-vertex values."""
    mesh = obj.data
    if bpy.app.version >= (4, 1, 0):
        layer = mesh.attributes.new(".sculpt_mask", 'FLOAT', 'POINT')
        layer.data.foreach_set("value", values.astype(np.float32))
        return
    import bmesh
    bm = bmesh.new()
    bm.from_mesh(mesh)
    bm.verts.layers.paint_mask.verify()  # Blender < 4.1 keeps the mask in its own layer
    bm.to_mesh(mesh)
    bm.free()
    mesh.vertex_paint_masks[0].data.foreach_set("value", values.astype(np.float32))


def test_sculpt_mask_freezes(addon):
    obj = flat_patch(frozen_left=False)
    V0 = positions(obj.data)
    masked = V0[:, 1] > 0.1
    paint_mask(obj, masked.astype(np.float64))
    points = [(0.5 + 0.03 / 1.25, 0.5 + y / 1.25) for y in np.linspace(-0.6, 0.6, 20)]
    assert stroke(points, frozen='MASK') == {'FINISHED'}
    V = positions(obj.data)[: len(V0)]
    np.testing.assert_array_equal(V[masked], V0[masked])
    assert not np.array_equal(V[~masked], V0[~masked])


def test_missing_mask_or_group_is_reported(addon):
    flat_patch(frozen_left=False)
    points = [(0.52, 0.2), (0.52, 0.8)]
    with pytest.raises(RuntimeError, match="no mask"):
        stroke(points, frozen='MASK')
    with pytest.raises(RuntimeError, match="'Nope' does not exist"):
        stroke(points, frozen='GROUP', frozen_group="Nope")
