# SPDX-License-Identifier: GPL-3.0-or-later
"""The drawing's colours on the annotated model (thesis ch. 3's model, ch. 1's layers).

``project_drawing`` projects the drawing onto every part from the drawing's
view (its camera), as texture layers of the direct placement system, so
drag, pins, glue, the airbrush, the bake and the glTF export all work on it:

  * which part shows at each drawing pixel: one ray per pixel through the
    drawing's camera into all parts at once (native BVH);
  * a part's own colours: the pixels where it is in front, shrunk by the
    outline width, so the drawing's outlines (at its silhouette and where
    other parts cover it) are not taken as its colour;
  * everything else of the part (the back, the sides seen edge-on, the
    regions other parts hide) gets the colour of the nearest such pixel:
    each part has its own image, the drawing's pixels filled outwards from
    its own colours (nearest seed, by jump flooding);
  * the part's surface is split into the half that faces the drawing's
    camera and the half behind it, two disks, each a texture layer with the
    same image at the orthographic projection's texture coordinates. The
    back thus shows the front mirrored across the drawing-parallel sheet
    through the part (a point and its mirror project to the same pixel).

The UV maps are named PROJECTED_UV_MAPS on every part, so the parts joined
for an export share two UV maps.
"""

import math

import bpy
import numpy as np

from ..texture import images, material
from ..texture import session as texture_session
from . import drawing, model, one_surface

PROJECTED_UV_MAPS = ("Depict Drawing", "Depict Drawing Back")
IMAGE_KEY = "depict_projected_part"   # on each projected image: the name of its part
MAX_GRID_SIDE = 1024                   # the drawing is sampled at most this many pixels a side
ALPHA_OPAQUE = 0.5                     # drawing pixels below this alpha are background


class ProjectionProblem(RuntimeError):
    """The drawing cannot be projected; the message says why."""


# ---------------------------------------------------------------- the drawing's view


def drawing_camera(scene):
    camera = scene.objects.get(drawing.CAMERA_NAME)
    if camera is None or camera.type != 'CAMERA':
        raise ProjectionProblem("The scene has no drawing camera (Annotate Drawing or Load Annotations sets it up)")
    return camera


def world_to_clip(scene, camera, width, height):
    """4x4 world -> clip matrix of ``camera`` rendering a width x height image."""
    depsgraph = bpy.context.evaluated_depsgraph_get()
    projection = camera.calc_matrix_camera(depsgraph, x=width, y=height, scale_x=1.0, scale_y=1.0)
    return np.array(projection, dtype=np.float64) @ np.array(camera.matrix_world.inverted(), dtype=np.float64)


def to_pixels(clip, W, width, height):
    """World points (n, 3) -> continuous drawing pixels (n, 2): x right, y up
    from the bottom (pixel (i, j) spans [i, i+1] x [j, j+1]), as read_pixels rows."""
    H = np.c_[W, np.ones(len(W))] @ clip.T
    ndc = H[:, :2] / H[:, 3:4]
    return (ndc + 1.0) * 0.5 * np.array([width, height], dtype=np.float64)


def pixel_rays(clip, X, width, height):
    """Rays (origins, directions), float64 (n, 3), through continuous pixels X (n, 2)."""
    ndc = X / np.array([width, height], dtype=np.float64) * 2.0 - 1.0
    inverse = np.linalg.inv(clip)
    ends = []
    for depth in (-1.0, 1.0):
        H = np.c_[ndc, np.full(len(ndc), depth), np.ones(len(ndc))] @ inverse.T
        ends.append(H[:, :3] / H[:, 3:4])
    return np.ascontiguousarray(ends[0]), np.ascontiguousarray(ends[1] - ends[0])


# ---------------------------------------------------------------- image arrays (pure NumPy)


def box_count(mask, r):
    """How many True pixels each (2r+1)^2 window holds (outside counts as False)."""
    S = np.pad(np.pad(mask.astype(np.int32), r).cumsum(0).cumsum(1), ((1, 0), (1, 0)))
    k = 2 * r + 1
    return S[k:, k:] - S[:-k, k:] - S[k:, :-k] + S[:-k, :-k]


def erode(mask, r):
    """Pixels whose whole (2r+1)^2 window is inside ``mask``."""
    if r <= 0:
        return mask.copy()
    return box_count(mask, r) == (2 * r + 1) ** 2


def window_extreme(values, r, pick):
    """``pick`` (np.maximum or np.minimum) over each (2r+1)^2 window, edges repeated."""
    h, w = values.shape
    padded = np.pad(values, r, mode='edge')
    rows = padded[r:r + h, :]
    for d in range(-r, r + 1):
        rows = pick(rows, padded[r + d:r + d + h, :])
    out = rows[:, r:r + w]
    for d in range(-r, r + 1):
        out = pick(out, rows[:, r + d:r + d + w])
    return out


def strokes(rgba, width, contrast=0.15):
    """Pixels of thin dark strokes (outlines, hatching) at most ``width``
    pixels wide: where a closing (max then min filter) lightens the picture
    by more than ``contrast``; transparent pixels count as white."""
    r = max(1, math.ceil(width / 2))
    luminance = rgba[..., :3] @ np.array([0.2126, 0.7152, 0.0722])
    luminance = np.where(rgba[..., 3] >= ALPHA_OPAQUE, luminance, 1.0)
    closed = window_extreme(window_extreme(luminance, r, np.maximum), r, np.minimum)
    # Grown by a pixel: the anti-aliased rim of a stroke is darker than the colour beside it.
    return window_extreme(closed - luminance > contrast, 1, np.maximum)


def nearest_seed(seeds):
    """For every pixel, the flat index of a nearest True pixel of ``seeds``
    (h, w): jump flooding (steps n/2, ..., 1, then 1 again), each step nine
    shifted comparisons over the whole image. Needs one seed at least."""
    h, w = seeds.shape
    rows, cols = np.indices((h, w), dtype=np.int32)
    far = np.iinfo(np.int32).max
    best = np.where(seeds, rows * w + cols, -1).astype(np.int32)
    best_d = np.where(seeds, 0, far).astype(np.int32)
    step = 1 << max(0, math.ceil(math.log2(max(h, w))) - 1)
    steps = []
    while step >= 1:
        steps.append(step)
        step //= 2
    for step in steps + [1]:
        for dy in (-step, 0, step):
            for dx in (-step, 0, step):
                if (dy == 0 and dx == 0) or abs(dy) >= h or abs(dx) >= w:
                    continue
                candidate = np.full((h, w), -1, dtype=best.dtype)
                candidate[max(0, -dy):h - max(0, dy), max(0, -dx):w - max(0, dx)] = \
                    best[max(0, dy):h - max(0, -dy), max(0, dx):w - max(0, -dx)]
                valid = candidate >= 0
                cy, cx = np.divmod(np.where(valid, candidate, 0), w)
                d = np.where(valid, (cy - rows) ** 2 + (cx - cols) ** 2, far)
                better = d < best_d
                best = np.where(better, candidate, best)
                best_d = np.where(better, d, best_d)
    return best


def srgb_to_lab(rgb):
    """sRGB in [0, 1] (..., 3) -> CIELAB (D65) (..., 3)."""
    rgb = np.asarray(rgb, dtype=np.float64)
    linear = np.where(rgb <= 0.04045, rgb / 12.92, ((rgb + 0.055) / 1.055) ** 2.4)
    M = np.array([[0.4124564, 0.3575761, 0.1804375],
                  [0.2126729, 0.7151522, 0.0721750],
                  [0.0193339, 0.1191920, 0.9503041]])
    xyz = linear @ M.T / np.array([0.95047, 1.0, 1.08883])
    e = 216.0 / 24389.0
    f = np.where(xyz > e, np.cbrt(xyz), (24389.0 / 27.0 * xyz + 16.0) / 116.0)
    return np.stack([116.0 * f[..., 1] - 16.0, 500.0 * (f[..., 0] - f[..., 1]), 200.0 * (f[..., 1] - f[..., 2])],
                    axis=-1)


# ---------------------------------------------------------------- mesh arrays (pure NumPy)


def face_components(F, selected):
    """Component label (its smallest face) of each face in ``selected``
    (bool, one per face), faces joined through shared edges; -1 elsewhere."""
    m = len(F)
    E = np.sort(F[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1).astype(np.int64)
    owner = np.repeat(np.arange(m), 3)
    keep = selected[owner]
    key = E[keep, 0] * (int(F.max()) + 1) + E[keep, 1]
    owner = owner[keep]
    order = np.argsort(key, kind='stable')
    key, owner = key[order], owner[order]
    same = key[1:] == key[:-1]
    A, B = owner[:-1][same], owner[1:][same]
    labels = np.arange(m)
    while True:
        new = labels.copy()
        np.minimum.at(new, A, labels[B])
        np.minimum.at(new, B, labels[A])
        new = new[new]
        if np.array_equal(new, labels):
            break
        labels = new
    return np.where(selected, labels, -1)


def largest_component(F, selected):
    labels = face_components(F, selected)
    if not selected.any():
        return selected.copy()
    counts = np.bincount(labels[selected])
    return labels == int(np.argmax(counts))


def facing_halves(V, F, towards_viewer):
    """(front, back): bool per face, two disks of a closed genus-0 surface.
    Front: the faces facing the viewer (towards_viewer (m, 3) per face),
    with the islands that face away inside it; back: the largest connected
    rest. A face in neither (more islands) is empty in both."""
    corners = V[F]
    normals = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    facing = np.einsum("ij,ij->i", normals, towards_viewer) > 0.0
    front = largest_component(F, facing)
    back = largest_component(F, ~front)
    return ~back, back


# ---------------------------------------------------------------- the projection


def world_vertices(obj, geo):
    """obj's triangle vertices (texture_session.MeshGeometry) in world coordinates."""
    M = np.array(obj.matrix_world, dtype=np.float64)
    return geo.V @ M[:3, :3].T + M[:3, 3]


def _world_triangles(core, objects):
    """All objects' triangles in world coordinates: (V, F, first face of each object and the end)."""
    Vs, Fs, offsets, n = [], [], [0], 0
    for obj in objects:
        geo = texture_session.mesh_geometry(core, obj)
        Vs.append(world_vertices(obj, geo))
        Fs.append(geo.F + n)
        n += len(geo.V)
        offsets.append(offsets[-1] + len(geo.F))
    return np.concatenate(Vs), np.concatenate(Fs).astype(np.int32), np.array(offsets)


def shown_objects(scene):
    """What the model shows: its one surface if it has one, else its parts."""
    surface = one_surface.surface_object(scene)
    if surface is not None:
        return [surface]
    return [o for o in model.part_objects(scene).values() if o.type == 'MESH']


def remove_projection(obj):
    """Remove obj's projected layers (and their image when unused)."""
    mesh = obj.data
    # By uid: removing a layer moves the others in the collection.
    for uid in [layer.uid for layer in mesh.depict_texture.layers if layer.uv_map in PROJECTED_UV_MAPS]:
        texture_session.remove_texture(obj, texture_session.layer_by_uid(mesh, uid))


class _Sampled:
    """The drawing sampled on a grid (every ``step`` pixels) from its camera, and which part shows at each
    grid pixel: ``own[name]``, the pixels whose colour is that part's own (in front, off the outlines)."""

    def __init__(self, core, scene, image, camera, shown, outline_width):
        pixels = images.read_pixels(image)
        self.height, self.width = pixels.shape[:2]
        self.clip = world_to_clip(scene, camera, self.width, self.height)
        self.step = max(1, math.ceil(max(self.width, self.height) / MAX_GRID_SIDE))
        gy, gx = np.mgrid[0:self.height:self.step, 0:self.width:self.step]
        self.shape = gy.shape
        self.samples = pixels[gy, gx]
        X = np.c_[gx.ravel() + 0.5, gy.ravel() + 0.5]
        V, F, offsets = _world_triangles(core, shown)
        origins, directions = pixel_rays(self.clip, X, self.width, self.height)
        face, _weights, _t = core.TriangleBvh(V, F).intersect_many(origins, directions, 0.0, 1.0)
        front = np.where(face >= 0, np.searchsorted(offsets, face, side='right') - 1, -1).reshape(self.shape)
        opaque = self.samples[..., 3] >= ALPHA_OPAQUE
        radius = max(0, round(outline_width / self.step / 2))
        colour = opaque & ~strokes(self.samples, outline_width / self.step) if outline_width > 0 else opaque
        self.own = {obj.name: erode(front == i, radius) & colour for i, obj in enumerate(shown)}
        self.any_own = np.logical_or.reduce(list(self.own.values()))


def _check_parts(scene, parts):
    """What the model shows (shown_objects), after checking that ``parts`` can be coloured; raises
    ProjectionProblem."""
    s = model.settings(scene)
    if s.image is None or not s.image.has_data:
        raise ProjectionProblem("The annotated model has no drawing (Annotate Drawing or Load Annotations)")
    if not parts:
        raise ProjectionProblem("The scene has no annotated model to colour")
    shown = shown_objects(scene)
    for obj in parts:
        if obj not in shown:
            raise ProjectionProblem(f"'{obj.name}' is not what the model shows (its parts, or its one surface)")
        if obj.data.is_editmode:
            raise ProjectionProblem(f"Part '{obj.name}' is in Edit Mode; switch to Object Mode first")
    return shown


def _part_colours(obj, sampled, P, notes):
    """obj's image (its footprint on the grid, with a margin, filled from its own pixels) and that
    footprint's (lo, hi) grid corners; None when it lies outside the drawing."""
    grid = np.array(sampled.shape[::-1])
    lo = np.clip(np.floor(P.min(axis=0)).astype(int) - 2, 0, None)
    hi = np.maximum(np.minimum(np.ceil(P.max(axis=0)).astype(int) + 2, grid), lo + 1)
    if (lo >= grid).any():
        notes.append(f"'{obj.name}' lies outside the drawing: not coloured")
        return None
    window = (slice(lo[1], hi[1]), slice(lo[0], hi[0]))
    seeds = sampled.own[obj.name][window]
    if seeds.any():
        colours = sampled.samples[window].reshape(-1, 4)[nearest_seed(seeds).ravel()]
    else:
        notes.append(f"'{obj.name}' is hidden in the drawing: it takes the nearest colours of the others")
        colours = sampled.samples.reshape(-1, 4)[nearest_seed(sampled.any_own)[window].ravel()]
    colours = colours.reshape(hi[1] - lo[1], hi[0] - lo[0], 4).copy()
    colours[..., 3] = 1.0
    return colours, lo, hi


def _colour_part(core, obj, sampled, camera, notes):
    """Give obj its two projected layers (the halves facing and facing away from the drawing's camera);
    returns how many it got."""
    geo = texture_session.mesh_geometry(core, obj)
    W = world_vertices(obj, geo)
    P = to_pixels(sampled.clip, W, sampled.width, sampled.height) / sampled.step
    found = _part_colours(obj, sampled, P, notes)
    if found is None:
        return 0
    colours, lo, hi = found
    remove_projection(obj)
    image = _part_image(obj, colours)
    uv = (P - lo) / (hi - lo)
    halves = facing_halves(W, geo.F, _towards_camera(camera, W[geo.F].mean(axis=1)))
    uids = []
    try:
        for faces, name in zip(halves, PROJECTED_UV_MAPS):
            if faces.any():
                layer = texture_session.add_texture_at(obj, image, np.flatnonzero(faces), uv, uv_map=name, core=core)
                uids.append(layer.uid)
    except texture_session.TextureOperationError as error:
        if not uids:
            if image.users == 0:
                bpy.data.images.remove(image)
            notes.append(f"'{obj.name}' not coloured: {error}")
            return 0
        notes.append(f"'{obj.name}': only the side facing the drawing is coloured ({error})")
    settings = obj.data.depict_texture
    for k, uid in enumerate(uids):  # under the textures the part already had
        settings.layers.move(next(i for i, item in enumerate(settings.layers) if item.uid == uid), k)
    settings.active_index = 0
    # Under the layers (a face in neither half): the part's average colour.
    settings.base_color = (*colours[..., :3].reshape(-1, 3).mean(axis=0), 1.0)
    material.rebuild(obj.data)
    return len(uids)


def project_drawing(context, parts, outline_width=6):
    """Put the drawing's colours on ``parts`` (of shown_objects(scene): the
    annotated model's parts or its one surface). Returns (layers added,
    notes about parts that got less)."""
    scene = context.scene
    shown = _check_parts(scene, parts)
    camera = drawing_camera(scene)
    core = texture_session.require_core()
    sampled = _Sampled(core, scene, model.settings(scene).image, camera, shown, outline_width)
    if not sampled.any_own.any():
        raise ProjectionProblem("No part of the model lies over the drawing's opaque pixels from the drawing's view")
    notes = []
    added = sum(_colour_part(core, obj, sampled, camera, notes) for obj in parts)
    return added, notes


def _towards_camera(camera, points):
    """Per point, the direction towards the camera (world)."""
    if camera.data.type == 'ORTHO':
        back = np.array(camera.matrix_world.to_3x3().col[2], dtype=np.float64)
        return np.broadcast_to(back, points.shape)
    return np.array(camera.matrix_world.translation, dtype=np.float64) - points


def _part_image(obj, colours):
    """The packed image of obj's projected colours."""
    name = f"{obj.name} drawing colours"
    h, w = colours.shape[:2]
    image = bpy.data.images.get(name)
    if image is None:
        image = bpy.data.images.new(name, w, h, alpha=True)
    elif tuple(image.size) != (w, h):
        image.scale(w, h)
    image[IMAGE_KEY] = obj.name
    images.write_pixels(image, colours)
    image.pack()
    return image
