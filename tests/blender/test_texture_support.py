"""Shared helpers of the texture tests (no tests here): meshes with known
geometry, image files, and reading a UV map at a surface point.

Test helper, not part of the add-on: it may loop in Python.
"""

import hashlib
import importlib

import bpy
import numpy as np


def texture_api(addon):
    """(texture.api module, SurfacePoint) of the installed add-on."""
    api = importlib.import_module(addon.__name__ + ".texture.api")
    return api, api.SurfacePoint


def curved_grid(n=24, name="Curved", triangulate=False, height=0.3):
    """n x n quads over [-1, 1]^2 lifted to z = height * (x^2 + y^2), as the active object."""
    xs = np.linspace(-1.0, 1.0, n + 1)
    X, Y = np.meshgrid(xs, xs, indexing="xy")
    V = np.column_stack([X.ravel(), Y.ravel(), height * (X.ravel() ** 2 + Y.ravel() ** 2)])
    faces = []
    for j in range(n):
        for i in range(n):
            a = j * (n + 1) + i
            quad = (a, a + 1, a + n + 2, a + n + 1)
            if triangulate:
                faces += [(quad[0], quad[1], quad[2]), (quad[0], quad[2], quad[3])]
            else:
                faces.append(quad)
    return mesh_object(name, V, faces)


def mesh_object(name, V, faces):
    """A new mesh object from vertices and faces, linked, the only one selected and active."""
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(np.asarray(V).tolist(), [], np.asarray(faces).tolist())
    mesh.update()
    obj = bpy.data.objects.new(name, mesh)
    bpy.context.collection.objects.link(obj)
    for other in bpy.context.view_layer.objects:
        other.select_set(False)
    obj.select_set(True)
    bpy.context.view_layer.objects.active = obj
    return obj


def textured_grid(tmp_path, n=24, name="Curved", image_size=(64, 32)):
    """curved_grid(n) with a texture 0.8 high (aspect of image_size) centred at the origin, upright along +y."""
    path = write_image(tmp_path / f"{name}.png", *image_size)
    obj = curved_grid(n, name=name)
    face, bary = point_above(obj, 0.0, 0.0)
    assert bpy.ops.depict.add_texture(filepath=path, face=face, barycentric=bary, height=0.8,
                                      up=(0.0, 1.0, 0.0)) == {'FINISHED'}
    return obj

def triangles(mesh):
    mesh.calc_loop_triangles()
    n = len(mesh.loop_triangles)
    F = np.empty(n * 3, dtype=np.int64)
    L = np.empty(n * 3, dtype=np.int64)
    mesh.loop_triangles.foreach_get("vertices", F)
    mesh.loop_triangles.foreach_get("loops", L)
    return F.reshape(n, 3), L.reshape(n, 3)


def positions(mesh):
    V = np.empty(len(mesh.vertices) * 3)
    mesh.vertices.foreach_get("co", V)
    return V.reshape(-1, 3)


def point_above(obj, x, y):
    """(face, barycentric) of the height-field mesh above (x, y)."""
    mesh = obj.data
    V = positions(mesh)
    F, _ = triangles(mesh)
    A, B, C = V[F[:, 0], :2], V[F[:, 1], :2], V[F[:, 2], :2]
    p = np.array([x, y])
    det = (B[:, 0] - A[:, 0]) * (C[:, 1] - A[:, 1]) - (C[:, 0] - A[:, 0]) * (B[:, 1] - A[:, 1])
    s = ((p[0] - A[:, 0]) * (C[:, 1] - A[:, 1]) - (C[:, 0] - A[:, 0]) * (p[1] - A[:, 1])) / det
    t = ((B[:, 0] - A[:, 0]) * (p[1] - A[:, 1]) - (p[0] - A[:, 0]) * (B[:, 1] - A[:, 1])) / det
    w = np.column_stack([1.0 - s - t, s, t])
    face = int(np.flatnonzero(w.min(axis=1) >= -1e-12)[0])
    bary = np.clip(w[face], 0.0, None)
    return face, tuple(bary / bary.sum())


def loop_uvs(mesh, name):
    data = mesh.uv_layers[name].data
    uv = np.empty(len(data) * 2)
    data.foreach_get("uv", uv)
    return uv.reshape(-1, 2)


def uv_at(obj, uv_name, face, barycentric):
    """The UV map's value at a surface point (float32 storage, read as float64)."""
    _, L = triangles(obj.data)
    return np.asarray(barycentric) @ loop_uvs(obj.data, uv_name)[L[face]]


def write_image(path, width, height, alpha=None, color=None):
    """Write a PNG: left half red, right half blue unless ``color`` (h, w, 4) is given."""
    image = bpy.data.images.new("tmp_write", width, height, alpha=True)
    if color is None:
        color = np.zeros((height, width, 4), dtype=np.float32)
        color[:, : width // 2] = (1.0, 0.0, 0.0, 1.0)
        color[:, width // 2:] = (0.0, 0.0, 1.0, 1.0)
    if alpha is not None:
        color[..., 3] = alpha
    image.pixels.foreach_set(np.ascontiguousarray(color, dtype=np.float32).ravel())
    image.filepath_raw = str(path)
    image.file_format = 'PNG'
    image.save()
    bpy.data.images.remove(image)
    return str(path)


def shown_alpha(image):
    """The alpha channel Blender's image holds (what the viewport and renders show), flat."""
    buffer = np.empty(image.size[0] * image.size[1] * 4, dtype=np.float32)
    image.pixels.foreach_get(buffer)
    return buffer[3::4]


def file_digest(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def window_override():
    window = bpy.context.window_manager.windows[0]
    return bpy.context.temp_override(window=window, screen=window.screen)


def layer_state(obj, index=0):
    """Everything the texture layer stores, as plain values (for 'unchanged' checks)."""
    mesh = obj.data
    settings = mesh.depict_texture
    if index >= len(settings.layers):
        return None
    layer = settings.layers[index]
    return {
        "uv": loop_uvs(mesh, layer.uv_map).copy(),
        "rest": np.array(layer["rest_uv"]),
        "frozen": np.array(layer["frozen"]),
        "pins": [(p.face, tuple(p["barycentric"]), tuple(p["texture_point"])) for p in layer.pins],
        "glues": [(g.kind, tuple(g["faces"])) for g in layer.glues],
        "metric": layer.metric,
        "token": layer.state_token,
    }


def assert_same_state(a, b):
    assert a.keys() == b.keys()
    for key in a:
        if isinstance(a[key], np.ndarray):
            np.testing.assert_array_equal(a[key], b[key], err_msg=key)
        else:
            assert a[key] == b[key], key
