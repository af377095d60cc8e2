"""Transparency airbrush (thesis §1.3 "blending", §1.4) and Bake to one
texture: the alpha formula at sample texels, the user's image untouched,
baked colours and a one-material glTF export."""

import json

import bpy
import numpy as np
import pytest

from test_texture_support import (curved_grid, file_digest, loop_uvs, point_above, positions, texture_api,
                                  triangles, uv_at, window_override, write_image)


@pytest.fixture
def picture(tmp_path):
    return write_image(tmp_path / "picture.png", 64, 32)


def add(obj, path, x=0.0, y=0.0, height=0.8):
    face, bary = point_above(obj, x, y)
    assert bpy.ops.depict.add_texture(filepath=path, face=face, barycentric=bary, height=height,
                                      up=(0.0, 1.0, 0.0)) == {'FINISHED'}
    return obj.data.depict_texture.layers[-1]


def dab(point, radius, flow, unit='SCENE', location=(-1.0, -1.0)):
    face, bary = point
    return bpy.ops.depict.blend_texture(stroke=[{"name": "", "face": face, "barycentric": bary,
                                                 "location": location}], radius=radius, unit=unit, flow=flow)


def mask_pixels(layer):
    mask = layer.mask
    buffer = np.empty(mask.size[0] * mask.size[1] * 4, dtype=np.float32)
    mask.pixels.foreach_get(buffer)
    return buffer.reshape(mask.size[1], mask.size[0], 4)


def expected_alpha(alpha, uv_triangle, plane_triangle, centre, radius, flow):
    """alpha - flow * (1 - 1/(2 - s)^2) at every texel centre, clamped to [0, 1]; s measured
    through the affine map of the triangle from texture to plane coordinates."""
    h, w = alpha.shape
    A = np.column_stack([uv_triangle[1] - uv_triangle[0], uv_triangle[2] - uv_triangle[0]])
    B = np.column_stack([plane_triangle[1] - plane_triangle[0], plane_triangle[2] - plane_triangle[0]])
    M = B @ np.linalg.inv(A)
    ys, xs = np.mgrid[0:h, 0:w]
    uv = np.stack([(xs + 0.5) / w, (ys + 0.5) / h], axis=-1)
    p = (uv - uv_triangle[0]) @ M.T + plane_triangle[0]
    s = np.linalg.norm(p - centre, axis=-1) / radius
    falloff = np.where(s < 1.0, 1.0 - 1.0 / (2.0 - np.minimum(s, 1.0)) ** 2, 0.0)
    return np.clip(alpha - flow * falloff, 0.0, 1.0), s


def plane_coordinates(corners):
    e1 = corners[1] - corners[0]
    n = np.cross(e1, corners[2] - corners[0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(n / np.linalg.norm(n), e1)
    R = corners - corners[0]
    return np.column_stack([R @ e1, R @ e2])


def test_airbrush_alpha_matches_the_formula_at_every_texel(addon, picture):
    obj = curved_grid(24)
    digest = file_digest(picture)
    layer = add(obj, picture)
    image_pixels = np.empty(64 * 32 * 4, dtype=np.float32)
    layer.image.pixels.foreach_get(image_pixels)
    point = point_above(obj, 0.1, 0.05)
    radius, flow = 0.15, 0.6
    assert dab(point, radius, flow) == {'FINISHED'}
    F, L = triangles(obj.data)
    face, bary = point
    corners = positions(obj.data)[F[face]]
    plane = plane_coordinates(corners)
    uv_triangle = loop_uvs(obj.data, layer.uv_map)[L[face]]
    pixels = mask_pixels(layer)
    expected, s = expected_alpha(np.ones(pixels.shape[:2]), uv_triangle, plane, np.asarray(bary) @ plane, radius,
                                 flow)
    inside = s < 0.999  # away from the rim, where a float32 UV could put a texel on either side
    assert inside.sum() > 50
    np.testing.assert_allclose(pixels[..., 3][inside], expected[inside], atol=2e-5)
    assert np.all(pixels[..., 3][s > 1.001] == 1.0)
    assert pixels[..., 3].min() == pytest.approx(1.0 - 0.75 * flow, abs=0.02)  # 3/4 of the flow at the centre
    np.testing.assert_array_equal(pixels[..., :3], 1.0)  # only alpha changes
    # A second dab composes; negative flow paints back.
    before = pixels[..., 3].copy()
    dab(point, radius, flow)
    again, _ = expected_alpha(before, uv_triangle, plane, np.asarray(bary) @ plane, radius, flow)
    np.testing.assert_allclose(mask_pixels(layer)[..., 3][inside], again[inside], atol=2e-5)
    before = mask_pixels(layer)[..., 3].copy()
    dab(point, radius, -1.0)
    back, _ = expected_alpha(before, uv_triangle, plane, np.asarray(bary) @ plane, radius, -1.0)
    np.testing.assert_allclose(mask_pixels(layer)[..., 3][inside], back[inside], atol=2e-5)
    assert mask_pixels(layer)[..., 3].min() > before.min()
    # The user's image: neither its file nor its pixels.
    assert file_digest(picture) == digest
    after = np.empty_like(image_pixels)
    layer.image.pixels.foreach_get(after)
    np.testing.assert_array_equal(after, image_pixels)
    assert not layer.image.is_dirty


def test_airbrush_in_view_pixels_centres_on_the_picked_point(addon, picture):
    session, SurfacePoint = texture_api(addon)
    picking = __import__(addon.__name__ + ".texture.picking", fromlist=["x"])
    common = __import__(addon.__name__ + ".texture.operators.common", fromlist=["x"])
    obj = curved_grid(24)
    layer = add(obj, picture)
    region, rv3d = common.find_view(bpy.context)
    point = point_above(obj, -0.2, 0.1)
    live = session.get_session(obj)
    xy = picking.project(obj, region, rv3d, live.geometry.positions([SurfacePoint.of(*point)]))[0]
    assert dab((-1, (1 / 3, 1 / 3, 1 / 3)), 25.0, 0.8, unit='VIEW', location=tuple(xy)) == {'FINISHED'}
    alpha = mask_pixels(layer)[..., 3]
    u, v = uv_at(obj, layer.uv_map, *point)
    h, w = alpha.shape
    lowest = np.unravel_index(np.argmin(alpha), alpha.shape)
    assert abs(lowest[1] + 0.5 - u * w) <= 1.5 and abs(lowest[0] + 0.5 - v * h) <= 1.5
    assert alpha.min() == pytest.approx(1.0 - 0.75 * 0.8, abs=0.02)
    with pytest.raises(RuntimeError, match="outside the patch"):
        dab(point_above(obj, 0.95, 0.95), 0.1, 0.5)


def test_bake_to_one_texture_and_export_one_material(addon, picture, tmp_path):
    obj = curved_grid(16)
    layer = add(obj, picture)
    assert bpy.ops.depict.bake_textures(resolution=64, margin=2) == {'FINISHED'}
    mesh = obj.data
    settings = mesh.depict_texture
    baked = settings.baked_material
    assert mesh.materials[0] == baked and len(mesh.materials) == 1
    assert "Depict Baked" in mesh.uv_layers
    images = [n.image for n in baked.node_tree.nodes if n.bl_idname == "ShaderNodeTexImage"]
    assert len(images) == 1 and images[0].packed_file is not None
    image = images[0]
    pixels = np.empty(64 * 64 * 4, dtype=np.float32)
    image.pixels.foreach_get(pixels)
    pixels = pixels.reshape(64, 64, 4)

    def baked_at(x, y):
        u, v = uv_at(obj, "Depict Baked", *point_above(obj, x, y))
        return pixels[int(v * 64), int(u * 64), :3]

    red, blue, base = baked_at(-0.3, 0.0), baked_at(0.3, 0.0), baked_at(0.0, 0.75)
    assert red[0] > 0.9 and red[1] < 0.1 and red[2] < 0.1          # left half of the picture
    assert blue[2] > 0.9 and blue[0] < 0.1 and blue[1] < 0.1       # right half
    assert np.ptp(base) < 0.02 and base[0] > 0.7                   # outside: the grey base colour
    # The Depict layers stay for further edits; the layered material is kept, unassigned.
    assert len(settings.layers) == 1 and settings.material is not None
    a, b = point_above(obj, 0.0, 0.0), point_above(obj, 0.1, 0.05)
    assert bpy.ops.depict.drag_texture(face=a[0], barycentric=a[1], face_to=b[0], barycentric_to=b[1]) \
        == {'FINISHED'}
    np.testing.assert_allclose(uv_at(obj, layer.uv_map, *b), tuple(layer.pins[0]["texture_point"]), atol=1e-6)
    for other in bpy.context.view_layer.objects:
        other.select_set(other == obj)
    path = tmp_path / "baked.gltf"
    bpy.ops.export_scene.gltf(filepath=str(path), export_format='GLTF_SEPARATE', use_selection=True)
    gltf = json.loads(path.read_text())
    assert len(gltf["materials"]) == 1 and len(gltf["images"]) == 1
    assert layer.image.packed_file is None  # the user's picture is still only linked


def test_bake_keeps_the_colours_of_the_meshs_other_materials(addon, picture):
    obj = curved_grid(16)
    green = bpy.data.materials.new("green")
    if bpy.app.version < (5, 0, 0):
        green.use_nodes = True
    bsdf = next(n for n in green.node_tree.nodes if n.bl_idname == "ShaderNodeBsdfPrincipled")
    bsdf.inputs["Base Color"].default_value = (0.0, 1.0, 0.0, 1.0)
    obj.data.materials.append(bpy.data.materials.new("first"))
    obj.data.materials.append(green)
    # The faces of the top rows use the green material; the texture lies elsewhere.
    centres = np.array([tuple(p.center) for p in obj.data.polygons])
    indices = (centres[:, 1] > 0.6).astype(np.int32)
    obj.data.polygons.foreach_set("material_index", indices)
    add(obj, picture)
    assert bpy.ops.depict.bake_textures(resolution=64, margin=2) == {'FINISHED'}
    baked = obj.data.depict_texture.baked_material
    image = next(n.image for n in baked.node_tree.nodes if n.bl_idname == "ShaderNodeTexImage")
    pixels = np.empty(64 * 64 * 4, dtype=np.float32)
    image.pixels.foreach_get(pixels)
    pixels = pixels.reshape(64, 64, 4)
    u, v = uv_at(obj, "Depict Baked", *point_above(obj, 0.0, 0.85))
    np.testing.assert_allclose(pixels[int(v * 64), int(u * 64), :3], (0.0, 1.0, 0.0), atol=0.02)
    u, v = uv_at(obj, "Depict Baked", *point_above(obj, -0.3, 0.0))
    assert pixels[int(v * 64), int(u * 64), 0] > 0.9  # the picture's red half
    # The green material is exactly as it was: no node left behind by the bake.
    assert sorted(n.bl_idname for n in green.node_tree.nodes) == ["ShaderNodeBsdfPrincipled",
                                                                  "ShaderNodeOutputMaterial"]


def test_bake_undo(addon, picture):
    with window_override():
        obj = curved_grid(8)
        name = obj.name
        add(obj, picture)
        bpy.ops.ed.undo_push(message="before bake")
        assert bpy.ops.depict.bake_textures('EXEC_DEFAULT', True, resolution=32) == {'FINISHED'}
        bpy.ops.ed.undo()
        obj = bpy.data.objects[name]
        assert "Depict Baked" not in obj.data.uv_layers
        assert obj.data.materials[0] == obj.data.depict_texture.material
