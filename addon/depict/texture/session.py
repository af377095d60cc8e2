# SPDX-License-Identifier: GPL-3.0-or-later
"""Direct texture placement, the Python API (thesis ch. 1): what every
depict.* texture operator calls, and what modal tools call per mouse move.

API for tools
-------------
    from depict.texture import arrays, session as ts      # (bl_ext.<repo>.depict... as an extension)

    s = ts.get_session(obj)            # LiveSession of the active layer (or get_session(obj, layer))
    p = s.pick(region, rv3d, xy)       # SurfacePoint under region pixel xy (raises picking.PickMissed)

    # Place (G/R/S-like): preview per mouse move, apply once on confirm
    S = arrays.image_motion(translate=(du, dv), rotate=angle, scale=f, pivot=(0.5, 0.5), aspect=s.aspect)
    s.preview_similarity(S)            # writes S(uv) to the UV map only: no solve, nothing stored
    s.apply_similarity(S)              # on confirm (one factorization); or s.place_two_points(p1, uv1, p2, uv2)

    # Deform: click-drag = live constraint, release = pushpin
    ring = s.layer_radius_ring(p, (region, rv3d), centre=xy)   # the layer's radius widget (F), or None;
                                       # s.radius_ring(p, radius_px, (region, rv3d), xy): any radius
    h = s.begin_live_constraint(p, ring_faces=ring)   # grabs the texture under p; h is a handle
    s.move_live_constraint(h, p2); s.write_uvs()      # per mouse move: one solve, never a refactor
    s.move_live_constraints([h1, h2], [p1, p2])       # several at once, one solve
    pin = s.release_to_pin(h)          # or s.cancel_live_constraint(h); pin.uid == h
    s.remove_pin(s.nearest_pin(region, rv3d, xy).uid)  # X on a selected pin: the texture springs back
    s.add_pin(p, texture_point=None)   # a pin without dragging; s.move_pin(uid, p)

    # Glue brush, plastic, airbrush
    s.glue_stroke(points, radius)      # or s.glue_faces(faces); one refactor per call; s.unglue(uid)
                                       # removes one record, s.unglue_faces(faces) erases (brush strokes)
    s.make_plastic()
    s.airbrush_dab(p, radius_px, flow, screen_triangle=s.screen_triangle(region, rv3d, p.face), centre=xy)
                                       # a tool's stroke: b = s.airbrush_stroke(); b.dab(...) per move; b.finish()
                                       # (uploads the mask every FLUSH_EVERY dabs: the upload is the slow part)

    s.commit()                         # store everything in the .blend (then return FINISHED: one undo step)
    s.revert()                         # Esc / right click: back to the last commit, UVs and mask included

Read-only: s.uv / s.rest_uv (#PV, 2 UV, rows = s.patch_vertices), s.uv_at(p),
s.pins (Pin: uid, point, texture_point, ring), s.pin_locations() (mesh-local
(k, 3)), s.glued_faces(), s.patch_faces, s.live_constraints,
s.live_texture_point(h), s.mask_pixels(), s.geometry (V, F, positions()),
s.project(region, rv3d, local_points).

Hold a LiveSession only during one operator or modal invocation: undo and
file loads replace Blender's data. get_session() is cheap when nothing
changed: it returns the cached session, and rebuilds it from the stored
state (properties.py) when the layer's state_token, the mesh's topology or
its vertex positions differ from what the cache was built from, which is
how undo, redo, save-and-reopen and edits outside Depict are noticed.

Every method either succeeds or raises (TextureOperationError, or the
native ``depict_native.texture.TextureError`` whose ``kind`` names the
problem) and leaves the session as it was; nothing reaches Blender's data
before commit() (write_uvs() and preview_similarity() only show a state).

Coordinates: UV (Blender's, image on [0, 1]^2) in and out; the native
session works in image units (arrays.py). Surface points are
picking.SurfacePoint (loop triangle + barycentric weights, mesh-local).
"""

import hashlib
import random
from dataclasses import dataclass, field

import bpy
import numpy as np

from .. import native
from ..bridge import mesh as bridge_mesh
from ..bridge import validation
from . import arrays, images, material, picking
from .picking import SurfacePoint

MAX_UV_MAPS = 8  # Blender's limit per mesh
FLUSH_EVERY = 4  # airbrush dabs between uploads of the mask to Blender's image (AirbrushStroke)


class TextureOperationError(RuntimeError):
    """A texture operation cannot be done; the message says why, for a report."""


# ---------------------------------------------------------------- mesh arrays


class MeshGeometry:
    """A mesh's triangle arrays (local coordinates) with the native mesh and
    BVH built on first use. ``key`` fingerprints topology and positions."""

    def __init__(self, core, tris, loop_vertex, loop_polygon, key):
        self.core = core
        self.V = tris.V
        self.F = tris.F
        self.triangle_polygons = tris.triangle_polygons
        self.triangle_loops = tris.triangle_loops
        self.loop_vertex = loop_vertex
        self.loop_polygon = loop_polygon
        self.key = key
        self._mesh = None
        self._bvh = None

    @property
    def mesh(self):
        """depict_native.TriangleMesh (raises MeshError for a bad mesh)."""
        if self._mesh is None:
            self._mesh = self.core.TriangleMesh(self.V, self.F)
        return self._mesh

    @property
    def bvh(self):
        if self._bvh is None:
            self._bvh = self.core.TriangleBvh(self.V, self.F)
        return self._bvh

    def positions(self, points):
        """Local positions (k, 3) of surface points."""
        if not points:
            return np.zeros((0, 3))
        faces = np.array([p.face for p in points], dtype=np.int64)
        W = np.array([p.barycentric for p in points], dtype=np.float64)
        return np.einsum("kj,kjd->kd", W, self.V[self.F[faces]])


_geometry = {}  # mesh pointer -> MeshGeometry


def geometry(core, mesh):
    """The mesh's arrays, reusing the cached ones while nothing changed.

    Positions, each loop's vertex and each polygon's size decide Blender's
    loop triangles, so they are the key: an unchanged mesh is not
    triangulated again."""
    if mesh.is_editmode:
        raise TextureOperationError(f"Mesh '{mesh.name}' is in Edit Mode; switch to Object Mode first")
    V = bridge_mesh.read_positions_float32(mesh)
    loop_vertex = bridge_mesh.loop_vertices(mesh)
    totals = np.empty(len(mesh.polygons), dtype=np.int32)
    mesh.polygons.foreach_get("loop_total", totals)
    digest = hashlib.blake2b(digest_size=16)
    for array in (V, loop_vertex, totals):
        digest.update(np.ascontiguousarray(array).data)
    key = (V.shape[0], totals.size, loop_vertex.size, digest.hexdigest())
    pointer = mesh.as_pointer()
    cached = _geometry.get(pointer)
    if cached is not None and cached.key == key and cached.core is core:
        return cached
    tris = bridge_mesh.triangulate(mesh)
    if tris.F.shape[0] == 0:
        raise TextureOperationError(f"Mesh '{mesh.name}' has no faces to put a texture on")
    loop_polygon = np.repeat(np.arange(totals.size, dtype=np.int32), totals)
    geo = MeshGeometry(core, tris, loop_vertex, loop_polygon, key)
    _geometry[pointer] = geo
    return geo


def mesh_geometry(core, obj):
    """geometry() with bad meshes reported as TextureOperationError (in
    Blender's terms, bridge.validation), scale and orientation checked once."""
    geo = geometry(core, obj.data)
    try:
        if not getattr(geo, "checked", False):
            validation.check_geometry(geo.V, geo.F, obj.data)
            geo.checked = True
        geo.mesh
    except core.MeshError as error:
        raise TextureOperationError("No texture here: " + validation.describe(error, obj.data, geo)) from None
    except validation.MeshProblem as problem:
        raise TextureOperationError(f"No texture here: {problem}") from None
    return geo


# ---------------------------------------------------------------- layers


def settings(obj):
    return obj.data.depict_texture


def active_layer(obj):
    """The active texture layer of obj's mesh, or None."""
    s = settings(obj)
    if 0 <= s.active_index < len(s.layers):
        return s.layers[s.active_index]
    return None


def layer_by_uid(mesh, uid):
    for layer in mesh.depict_texture.layers:
        if layer.uid == uid:
            return layer
    return None


def _new_token():
    return random.getrandbits(31) or 1


def _unique_uv_name(mesh, base):
    base = base[:50]
    name, n = base, 1
    while name in mesh.uv_layers:
        name = f"{base}.{n:03d}"
        n += 1
    return name


# ---------------------------------------------------------------- the session


@dataclass
class Pin:
    """A pushpin of the live session (stored as properties.DepictTexturePin)."""

    uid: int
    cid: int                       # the native constraint id
    point: SurfacePoint
    texture_point: np.ndarray      # (2,) UV held at the point
    ring: int = 0                  # glue uid of its radius-widget ring


@dataclass
class Glue:
    uid: int
    kind: str                      # 'BRUSH' or 'RING'
    faces: np.ndarray              # int32 loop triangles inside the patch
    native_id: int = 0


@dataclass
class _Live:
    """A live constraint, under the handle the tools hold (native ids change
    when the native session is rebuilt)."""

    cid: int
    ring: int = 0
    face: int = 0
    barycentric: np.ndarray = None
    texture_point: np.ndarray = None   # image units, as the native session holds it


@dataclass
class _State:
    """Everything a native session is rebuilt from."""

    rest: np.ndarray               # (#PV, 2) image units
    uv: np.ndarray                 # (#PV, 2) image units, current
    frozen: np.ndarray             # (#PV, 2) frozen bending values
    metric: str
    pins: list = field(default_factory=list)
    glues: list = field(default_factory=list)
    live: dict = field(default_factory=dict)   # handle -> _Live


class LiveSession:
    """One texture layer's native DeformationSession, with the bookkeeping
    that ties it to the layer's stored state (see the module docstring)."""

    def __init__(self, core, geo, obj, layer, patch, state, *, next_uid, plastic_conversions, token,
                 mask_token):
        self.core = core
        self.geometry = geo
        self.obj = obj
        self.uid = layer.uid
        self.name = layer.name
        self.aspect = layer.aspect
        self.patch = patch
        self.patch_faces = np.asarray(patch.faces, dtype=np.int32)
        self.patch_vertices = np.asarray(patch.vertices, dtype=np.int32)
        inside_polygons = np.zeros(len(obj.data.polygons), dtype=bool)
        inside_polygons[geo.triangle_polygons[self.patch_faces]] = True
        self.loop_inside = inside_polygons[geo.loop_polygon]
        self._patch_loops = arrays.patch_loops(geo.loop_vertex, self.loop_inside, self.patch_vertices)
        self._loop_uv_buffer = None  # float32 (loops, 2): what write_uvs last wrote (outside loops fixed)
        self._flipped = None         # flipped_faces() of the UVs last shown
        self.next_uid = next_uid
        self.plastic_conversions = plastic_conversions
        self.metric = state.metric
        self.token = token
        self.mask_token = mask_token
        self._live = {}            # handle -> _Live
        self._mask = None          # float32 (h, w, 4) while edited
        self._mask_dirty = False
        self._mask_shown = True
        self.pins = []
        self.glues = []
        self._install(state)

    # ---- construction

    @classmethod
    def from_layer(cls, core, geo, obj, layer):
        """Rebuild the session from the layer's stored state."""
        if (geo.F.shape[0], geo.V.shape[0]) != (layer.triangle_count, layer.vertex_count):
            raise TextureOperationError(
                f"The topology of mesh '{obj.data.name}' changed since texture '{layer.name}' was added "
                f"({layer.vertex_count} vertices, {layer.triangle_count} triangles then, {geo.V.shape[0]} and "
                f"{geo.F.shape[0]} now); remove the texture and add it again")
        try:
            faces = np.asarray(layer["patch_faces"], dtype=np.int32)
            rest = np.asarray(layer["rest_uv"], dtype=np.float64).reshape(-1, 2)
            uv = np.asarray(layer["uv"], dtype=np.float64).reshape(-1, 2)
            frozen = np.asarray(layer["frozen"], dtype=np.float64).reshape(-1, 2)
        except KeyError as missing:
            raise TextureOperationError(f"Texture '{layer.name}' has no stored {missing}; add it again") from None
        pins = []
        for p in layer.pins:
            pins.append(Pin(p.uid, 0, SurfacePoint.of(p.face, np.asarray(p["barycentric"], dtype=np.float64)),
                            np.asarray(p["texture_point"], dtype=np.float64).copy(), p.ring))
        glues = [Glue(g.uid, g.kind, np.asarray(g["faces"], dtype=np.int32).copy()) for g in layer.glues]
        try:
            patch = core.texture.extract_patch(geo.mesh, faces.tolist())
        except core.texture.TextureError as error:
            raise TextureOperationError(f"The patch of texture '{layer.name}' is no longer valid: {error}") from None
        if patch.num_vertices != rest.shape[0]:
            raise TextureOperationError(f"The stored state of texture '{layer.name}' does not match its patch")
        state = _State(rest, uv, frozen, layer.metric, pins, glues)
        try:
            return cls(core, geo, obj, layer, patch, state, next_uid=layer.next_uid,
                       plastic_conversions=layer.plastic_conversions, token=layer.state_token,
                       mask_token=layer.mask_token)
        except (ValueError, RuntimeError) as error:
            raise TextureOperationError(f"The stored state of texture '{layer.name}' cannot be restored: "
                                        f"{error}") from None

    def _to_x(self, uv):
        return arrays.to_image_units(uv, self.aspect)

    def _to_uv(self, X):
        return arrays.from_image_units(X, self.aspect)

    def _install(self, state):
        """Build a native session from ``state`` and make it this session's
        (all or nothing: on error the current one stays)."""
        tx = self.core.texture
        # A rest texture bends in its own plane (RestMetric.TEXTURE: a placement
        # squeezes parts of the surface, where the 3D metric folds). A rest that
        # is not fold-free itself, such as a projection from the drawing that sees
        # faces edge-on, has no such plane and bends over the surface instead.
        rest = np.ascontiguousarray(state.rest)
        metric = (tx.RestMetric.TEXTURE if tx.count_flipped_triangles(self.patch.F, rest) == 0
                  else tx.RestMetric.SURFACE)
        session = tx.DeformationSession(self.patch, rest, metric=metric)
        glues = [Glue(g.uid, g.kind, g.faces) for g in state.glues]
        if glues:
            union = np.unique(np.concatenate([g.faces for g in glues]))
            native_id, _absorbed = session.glue(union.tolist(), at_uv=np.ascontiguousarray(state.uv),
                                                frozen_bending=np.ascontiguousarray(state.frozen))
            for g in glues:
                g.native_id = native_id
        pins = []
        for p in state.pins:
            cid = session.add_constraint(p.point.face, p.point.weights,
                                         texture_point=self._to_x(p.texture_point)[0],
                                         kind=tx.ConstraintKind.PUSHPIN)
            pins.append(Pin(p.uid, cid, p.point, p.texture_point.copy(), p.ring))
        live = {}
        for handle, c in state.live.items():
            cid = session.add_constraint(c.face, c.barycentric, texture_point=c.texture_point)
            live[handle] = _Live(cid, c.ring)
        self.native = session
        self.metric = state.metric
        self.pins = pins
        self.glues = glues
        self._live = live

    def _state(self):
        """The current state, for a rebuild (live constraints included)."""
        live = {}
        infos = {c["id"]: c for c in self.native.constraints()}
        for handle, c in self._live.items():
            info = infos[c.cid]
            live[handle] = _Live(c.cid, c.ring, info["face"], np.asarray(info["barycentric"]),
                                 np.asarray(info["texture_point"]))
        return _State(self.native.rest_uv(), self.native.uv(), self.native.frozen_bending(), self.metric,
                      list(self.pins), list(self.glues), live)

    def _take_uid(self):
        uid = self.next_uid
        self.next_uid += 1
        return uid

    # ---- reading

    @property
    def layer(self):
        layer = layer_by_uid(self.obj.data, self.uid)
        if layer is None:
            raise TextureOperationError(f"Texture '{self.name}' was removed")
        return layer

    @property
    def uv(self):
        """Current texture coordinates (#PV, 2) in UV, rows = patch_vertices."""
        return self._to_uv(self.native.uv())

    @property
    def rest_uv(self):
        return self._to_uv(self.native.rest_uv())

    @property
    def live_constraints(self):
        return tuple(self._live)

    @property
    def clamped(self):
        """True when the last solve stopped a constraint short of its target
        (at the last fold-free position), if the native core reports it."""
        flag = getattr(self.native, "clamped", False)
        return bool(flag() if callable(flag) else flag)

    def uv_at(self, point):
        """UV (2,) at a surface point of the patch."""
        return self._to_uv(self.native.uv_at(point.face, point.weights))[0]

    def in_patch(self, point):
        return self.patch.local_face(point.face) >= 0

    def pin(self, uid):
        for p in self.pins:
            if p.uid == uid:
                return p
        raise TextureOperationError(f"Texture '{self.name}' has no pin {uid}")

    def pin_locations(self):
        """Local positions (k, 3) of the pins, in self.pins order."""
        return self.geometry.positions([p.point for p in self.pins])

    # ---- the 3D viewport (region pixels; see picking.py)

    def pick(self, region, rv3d, xy):
        """The surface point under region pixel xy (raises picking.PickMissed)."""
        return picking.pick_region(self.geometry, self.obj, region, rv3d, xy)

    def project(self, region, rv3d, local_points):
        """Region pixels (k, 2) of mesh-local points, NaN behind the viewer."""
        return picking.project(self.obj, region, rv3d, local_points)

    def screen_triangle(self, region, rv3d, face):
        """Region pixels (3, 2) of a loop triangle's corners (for airbrush_dab)."""
        return self.project(region, rv3d, self.geometry.V[self.geometry.F[face]])

    def nearest_pin(self, region, rv3d, xy, max_distance=12.0):
        """The pin drawn nearest to region pixel xy, within max_distance
        pixels, or None (selecting a pin to remove it with X)."""
        if not self.pins:
            return None
        screen = self.project(region, rv3d, self.pin_locations())
        distance = np.linalg.norm(screen - np.asarray(xy, dtype=np.float64), axis=1)
        distance[~np.isfinite(distance)] = np.inf
        best = int(np.argmin(distance))
        return self.pins[best] if distance[best] <= max_distance else None

    def image_screen_diagonal(self, region, rv3d):
        """Diagonal (region pixels) of the screen box of the patch vertices
        that show the image (UV in [0, 1]^2); 0 when none is in view."""
        uv = self.uv
        shown = np.all((uv >= 0.0) & (uv <= 1.0), axis=1)
        screen = self.project(region, rv3d, self.geometry.V[self.patch_vertices[shown]])
        screen = screen[np.all(np.isfinite(screen), axis=1)]
        if screen.shape[0] < 2:
            return 0.0
        return float(np.linalg.norm(np.ptp(screen, axis=0)))

    def vertex_screen(self, region, rv3d):
        """Region pixels (#V, 2) of every mesh vertex (for ring_faces_view)."""
        return self.project(region, rv3d, self.geometry.V)

    def flipped_faces(self):
        """Loop triangles of the patch whose texture triangle is inside out
        (signed UV area <= 0, a fold), ascending int32. Kept until the next
        write_uvs() (what runs on every redraw of the overlay reads it)."""
        if self._flipped is None:
            native_flipped = getattr(self.native, "flipped_faces", None)  # mesh face ids, where the core has it
            if native_flipped is not None:
                self._flipped = np.sort(np.asarray(native_flipped(), dtype=np.int32))
            else:
                self._flipped = self.patch_faces[arrays.flipped_triangles(self.patch.F, self.native.uv())]
        return self._flipped

    def glued_faces(self):
        """Loop triangles under glue (brush strokes and radius rings), ascending."""
        if not self.glues:
            return np.zeros(0, dtype=np.int32)
        return np.unique(np.concatenate([g.faces for g in self.glues])).astype(np.int32)

    # ---- placement (thesis §1.3 "texture placement mode", Fig. 1.3)

    def preview_similarity(self, S):
        """Show S applied to the current texture coordinates (image units);
        nothing else changes (a Place tool's per-move preview)."""
        self.write_uvs(self._to_uv(S.apply(self.native.uv())))

    def apply_similarity(self, S):
        """Move the whole texture state by the similarity S of image units:
        rest state, pins, glue and frozen bending values alike, so the
        deformation is kept and the result is S(uv). One factorization."""
        state = self._state()
        live = {h: _Live(c.cid, c.ring, c.face, c.barycentric, S.apply(c.texture_point))
                for h, c in state.live.items()}
        moved = _State(S.apply(state.rest), S.apply(state.uv), S.apply_linear(state.frozen), state.metric,
                       [Pin(p.uid, 0, p.point, self._to_uv(S.apply(self._to_x(p.texture_point)))[0], p.ring)
                        for p in state.pins],
                       state.glues, live)
        self._install(moved)

    def two_point_similarity(self, p1, uv1, p2, uv2):
        """The coordinate change (image units) of two-point placement: texture
        point uv1 lands on surface point p1 and uv2 on p2 (thesis Fig. 1.3)."""
        for p in (p1, p2):
            if not self.in_patch(p):
                raise TextureOperationError(f"A placement point is outside the patch of texture '{self.name}'")
        try:
            return arrays.Similarity.two_points(self.native.uv_at(p1.face, p1.weights),
                                                self.native.uv_at(p2.face, p2.weights),
                                                self._to_x(uv1)[0], self._to_x(uv2)[0])
        except ValueError as error:
            raise TextureOperationError(f"Two-point placement: {error}") from None

    def place_two_points(self, p1, uv1, p2, uv2):
        """Two-point placement: apply two_point_similarity() (translation,
        rotation, scale). Returns it."""
        S = self.two_point_similarity(p1, uv1, p2, uv2)
        self.apply_similarity(S)
        return S

    # ---- constraints (thesis §1.3 "texture deformation mode", §1.4)

    def ring_faces_view(self, screen, centre, radius):
        """Radius widget: loop triangles of the patch under the screen circle
        (screen: region pixels (#V, 2) of every mesh vertex, NaN if hidden)."""
        F = np.ascontiguousarray(self.geometry.F[self.patch_faces])
        ring = self.core.texture.faces_under_circle(np.ascontiguousarray(screen, dtype=np.float64), F,
                                                    np.asarray(centre, dtype=np.float64), float(radius))
        return self.patch_faces[ring]

    def ring_faces_scene(self, point, radius):
        """Radius widget in mesh units: the triangles crossed by the sphere of
        ``radius`` around a surface point."""
        centre = self.geometry.positions([point])[0]
        return self.ring_faces_view(arrays.distance_plane(self.geometry.V, centre), (0.0, 0.0), radius)

    def radius_ring(self, point, radius, view=None, centre=None):
        """The radius widget's ring for a new constraint at ``point`` (thesis
        §1.3): with view = (region, rv3d), the triangles under the screen
        circle of ``radius`` pixels around ``centre`` (region pixels; default:
        where the point is drawn); without, ring_faces_scene (mesh units)."""
        if view is None:
            return self.ring_faces_scene(point, radius)
        region, rv3d = view
        if centre is None:
            centre = self.project(region, rv3d, self.geometry.positions([point]))[0]
        return self.ring_faces_view(self.vertex_screen(region, rv3d), centre, radius)

    def layer_radius_ring(self, point, view=None, centre=None):
        """radius_ring() as the layer's radius widget is set (None when it is
        off); a radius in view pixels needs ``view``."""
        layer = self.layer
        if not layer.use_radius:
            return None
        if layer.radius_unit == 'SCENE':
            return self.radius_ring(point, layer.scene_radius)
        if view is None or view[0] is None:
            raise TextureOperationError("The radius widget is in view pixels but there is no 3D viewport; set "
                                        "its unit to Scene for scripts")
        return self.radius_ring(point, layer.radius, view, centre)

    def begin_live_constraint(self, point, ring_faces=None, absorbed_pins=None):
        """Grab the texture at ``point`` (a live constraint that moves nothing
        yet); with ``ring_faces`` its influence stops at that glued ring
        (pins the ring absorbs go to ``absorbed_pins``, as for glue_faces).
        Returns the constraint id for move_live_constraint."""
        ring = 0
        if ring_faces is not None and len(ring_faces):
            ring = self.glue_faces(ring_faces, kind='RING', absorbed_pins=absorbed_pins)
        try:
            cid = self.native.add_constraint(point.face, point.weights)
        except Exception:
            if ring:
                self.unglue(ring)
            raise
        handle = self._take_uid()
        self._live[handle] = _Live(cid, ring)
        return handle

    def move_live_constraint(self, handle, point):
        """The live constraint's texture point follows to ``point`` (one solve)."""
        self.native.move_constraint(self._require_live(handle).cid, point.face, point.weights)

    def move_live_constraints(self, handles, points):
        """Several live constraints at once (one solve with len(handles) columns)."""
        cids = [self._require_live(h).cid for h in handles]
        self.native.move_constraints(cids, [p.face for p in points], [p.weights for p in points])

    def live_texture_point(self, handle):
        """The UV a live constraint holds (what follows the mouse)."""
        cid = self._require_live(handle).cid
        info = next(c for c in self.native.constraints() if c["id"] == cid)
        return self._to_uv(info["texture_point"])[0]

    def fold_report(self):
        """The last update's fold repair (native DeformationSession.fold_report):
        dict with 'clamped' (a constraint is held at the last fold-free
        position, short of its texture point), 'flipped' (flipped triangles
        left), 'linear_flips', 'repaired', 'converged', 'iterations'."""
        return self.native.fold_report()

    def flipped_faces(self):
        """Mesh face ids whose texture triangle is flipped (for the overlay)."""
        return self.native.flipped_faces()

    def release_to_pin(self, handle):
        """Live constraint -> pushpin (thesis §1.3). Returns the Pin (its uid
        is the handle)."""
        live = self._require_live(handle)
        self.native.release(live.cid)
        info = next(c for c in self.native.constraints() if c["id"] == live.cid)
        pin = Pin(handle, live.cid, SurfacePoint.of(info["face"], info["barycentric"]),
                  self._to_uv(info["texture_point"])[0], live.ring)
        del self._live[handle]
        self.pins.append(pin)
        return pin

    def cancel_live_constraint(self, handle):
        """Drop a live constraint (and its radius ring): the texture returns."""
        live = self._require_live(handle)
        self.native.remove_constraint(live.cid)
        del self._live[handle]
        if live.ring:
            self.unglue(live.ring)

    def _require_live(self, handle):
        live = self._live.get(handle)
        if live is None:
            raise TextureOperationError(f"{handle} is not a live constraint of texture '{self.name}'")
        return live

    def add_pin(self, point, texture_point=None, ring_faces=None, absorbed_pins=None):
        """A pushpin at ``point`` holding ``texture_point`` (UV; default: the
        UV there now, which moves nothing); ``ring_faces`` and
        ``absorbed_pins`` as for begin_live_constraint. Returns the Pin."""
        ring = 0
        if ring_faces is not None and len(ring_faces):
            ring = self.glue_faces(ring_faces, kind='RING', absorbed_pins=absorbed_pins)
        tx = self.core.texture
        target = None if texture_point is None else self._to_x(texture_point)[0]
        try:
            cid = self.native.add_constraint(point.face, point.weights, texture_point=target,
                                             kind=tx.ConstraintKind.PUSHPIN)
        except Exception:
            if ring:
                self.unglue(ring)
            raise
        info = next(c for c in self.native.constraints() if c["id"] == cid)
        pin = Pin(self._take_uid(), cid, SurfacePoint.of(info["face"], info["barycentric"]),
                  self._to_uv(info["texture_point"])[0], ring)
        self.pins.append(pin)
        return pin

    def move_pin(self, uid, point):
        """Carry pin ``uid``'s texture point to another surface point."""
        pin = self.pin(uid)
        self.native.move_constraint(pin.cid, point.face, point.weights)
        pin.point = point

    def remove_pin(self, uid):
        """Remove a pushpin: the texture springs back (thesis §1.3)."""
        pin = self.pin(uid)
        self.native.remove_constraint(pin.cid)
        self.pins.remove(pin)
        if pin.ring and not any(p.ring == pin.ring for p in self.pins):
            self.unglue(pin.ring)

    # ---- glue (thesis §1.3 "gluing mode")

    def glue_faces(self, faces, kind='BRUSH', absorbed_pins=None):
        """Glue the vertices of these loop triangles (those in the patch) where
        they are. Pushpins left without a free corner are absorbed (the glue
        holds them); they are appended to the list ``absorbed_pins`` if one is
        given, for the report. Returns the glue uid."""
        faces = np.unique(np.asarray(faces, dtype=np.int32))
        faces = faces[np.isin(faces, self.patch_faces)]
        if faces.size == 0:
            raise TextureOperationError(f"No glued face is inside the patch of texture '{self.name}'")
        native_id, absorbed = self.native.glue(faces.tolist())
        uid = self._take_uid()
        self.glues.append(Glue(uid, kind, faces, native_id))
        if absorbed:
            if absorbed_pins is not None:
                absorbed_pins.extend(p for p in self.pins if p.cid in absorbed)
            self.pins = [p for p in self.pins if p.cid not in absorbed]
        return uid

    def stroke_faces(self, points, radius):
        """The triangles a brush of ``radius`` (mesh units) sweeping through
        the surface points crosses, plus the points' own triangles."""
        stroke = self.geometry.positions(points)
        faces = arrays.stroke_faces(self.geometry.V, self.geometry.F, self.patch_faces, stroke, radius)
        return np.union1d(faces, np.array([p.face for p in points], dtype=np.int32))

    def glue_stroke(self, points, radius, absorbed_pins=None):
        """Glue brush: glue_faces(stroke_faces(points, radius))."""
        return self.glue_faces(self.stroke_faces(points, radius), absorbed_pins=absorbed_pins)

    def unglue(self, uid):
        """Remove one glue record (one factorization): the texture is then as
        if that record had never been glued (glued vertices that no other
        record holds become free; pushpins it absorbed stay removed)."""
        glues = [g for g in self.glues if g.uid != uid]
        if len(glues) == len(self.glues):
            raise TextureOperationError(f"Texture '{self.name}' has no glue {uid}")
        self._replace_glues(glues)

    def unglue_faces(self, faces):
        """Glue eraser: take these loop triangles out of every glue brush
        stroke (one factorization); strokes left empty go. Radius rings stay
        (they go with their pins). Returns how many triangles were freed."""
        faces = np.asarray(faces, dtype=np.int32)
        kept, freed = [], []
        for g in self.glues:
            erased = np.isin(g.faces, faces) if g.kind == 'BRUSH' else np.zeros(g.faces.size, dtype=bool)
            freed.append(g.faces[erased])
            if not erased.all():
                kept.append(Glue(g.uid, g.kind, g.faces[~erased]))
        freed = np.unique(np.concatenate(freed)) if freed else np.zeros(0, dtype=np.int32)
        if freed.size == 0:
            raise TextureOperationError(f"No glue brush stroke of texture '{self.name}' is under the eraser")
        self._replace_glues(kept)
        return int(freed.size)

    def clear_glue(self):
        """Remove all glue (radius rings included)."""
        self._replace_glues([])

    def _replace_glues(self, glues):
        """Rebuild the native session with these glue records (one
        factorization); pins and live constraints whose radius ring is gone
        are no longer limited by it."""
        state = self._state()
        kept = {g.uid for g in glues}
        state.pins = [Pin(p.uid, 0, p.point, p.texture_point, p.ring if p.ring in kept else 0) for p in state.pins]
        for c in state.live.values():
            c.ring = c.ring if c.ring in kept else 0
        state.glues = glues
        self._install(state)

    # ---- plastic (thesis §1.4 "plastic deformation", Figs. 1.4, 1.5)

    def make_plastic(self):
        """The current state becomes the rest state; pins (and their radius
        rings) are dropped; the texture does not move."""
        if self._live:
            raise TextureOperationError("Release the live constraints before making the texture plastic")
        self.native.make_plastic()
        self.metric = 'TEXTURE'
        self.plastic_conversions += 1
        self.pins = []
        if any(g.kind == 'RING' for g in self.glues):
            self._replace_glues([g for g in self.glues if g.kind != 'RING'])

    # ---- transparency airbrush (thesis §1.3 "blending", §1.4)

    def mask_pixels(self):
        """The mask's float32 (h, w, 4) pixels that airbrush_dab edits."""
        if self._mask is None:
            self._mask = images.read_pixels(self.layer.mask)
        return self._mask

    def airbrush_dab(self, point, radius, flow, screen_triangle=None, centre=None, write=True):
        """One dab: alpha -= flow * (1 - 1/(2 - s)^2) within ``radius`` of the
        point. With screen_triangle ((3, 2) region pixels of the point's
        triangle corners) and centre (region pixels) the circle is on the
        screen; without, it is on the triangle's plane in mesh units.
        ``write=False`` leaves Blender's image alone (a whole-image upload per
        dab); call flush_mask() to show the dabs since. Returns the texel
        rectangle (x0, y0, x1, y1) it visited."""
        local = self.patch.local_face(point.face)
        if local < 0:
            raise TextureOperationError(f"The airbrush point is outside the patch of texture '{self.name}'")
        # Only the triangle's three corners go to UV (the whole patch would be copied per dab).
        uv_triangle = np.ascontiguousarray(self._to_uv(self.native.uv()[np.asarray(self.patch.F)[local]]))
        if screen_triangle is None:
            screen_triangle = arrays.tangent_frame(self.geometry.V[self.geometry.F[point.face]])
            centre = point.weights @ screen_triangle
        pixels = self.mask_pixels()
        rect = self.core.texture.airbrush_dab(pixels, uv_triangle, np.ascontiguousarray(screen_triangle,
                                                                                         dtype=np.float64),
                                              np.asarray(centre, dtype=np.float64), float(radius), float(flow))
        if rect[0] < rect[2] and rect[1] < rect[3]:
            self._mask_dirty = True
            self._mask_shown = False
            if write:
                self.flush_mask()
        return rect

    def flush_mask(self):
        """Show the edited mask pixels in Blender's image (viewport, renders)."""
        if self._mask is not None and not self._mask_shown:
            images.write_pixels(self.layer.mask, self._mask)
            self._mask_shown = True

    def airbrush_stroke(self, flush_every=FLUSH_EVERY):
        """An AirbrushStroke on this session's mask (a tool's stroke, mouse or touch)."""
        return AirbrushStroke(self, flush_every)

    # ---- Blender data

    def write_uvs(self, uv=None):
        """Show texture coordinates (default: the current ones) in the layer's
        UV map; loops outside the patch get arrays.OUTSIDE_UV. Per call only
        the patch loops of a kept float32 buffer change (a drag's per-move
        cost, docs/performance.md)."""
        mesh = self.obj.data
        per_loop = arrays.loop_uvs(self.geometry.loop_vertex, self.loop_inside, self.patch_vertices,
                                   self.uv if uv is None else uv, loops=self._patch_loops,
                                   out=self._loop_uv_buffer)
        self._loop_uv_buffer = per_loop
        self._flipped = None
        name = self.layer.uv_map
        uv_layer = mesh.uv_layers.get(name)
        if uv_layer is None:
            bridge_mesh.write_uv_map(mesh, name, np.zeros((len(mesh.vertices), 2)))
            uv_layer = mesh.uv_layers[name]
        uv_layer.data.foreach_set("uv", per_loop.ravel())
        mesh.update()

    def commit(self):
        """Store the whole state in the layer (and the mask in the .blend)."""
        if self._live:
            raise TextureOperationError("Release or cancel the live constraints before storing the texture")
        layer = self.layer
        layer["rest_uv"] = np.ascontiguousarray(self.native.rest_uv()).ravel()
        layer["uv"] = np.ascontiguousarray(self.native.uv()).ravel()
        layer["frozen"] = np.ascontiguousarray(self.native.frozen_bending()).ravel()
        layer.pins.clear()
        for p in self.pins:
            item = layer.pins.add()
            item.uid, item.face, item.ring = p.uid, p.point.face, p.ring
            item["barycentric"] = np.asarray(p.point.barycentric, dtype=np.float64)
            item["texture_point"] = np.asarray(p.texture_point, dtype=np.float64)
        layer.active_pin = min(layer.active_pin, len(self.pins) - 1)
        layer.active_glue = min(layer.active_glue, len(self.glues) - 1)
        layer.glues.clear()
        for g in self.glues:
            item = layer.glues.add()
            item.uid, item.kind = g.uid, g.kind
            item["faces"] = np.asarray(g.faces, dtype=np.int32)
        layer.metric = self.metric
        layer.plastic_conversions = self.plastic_conversions
        layer.next_uid = self.next_uid
        self.write_uvs()
        layer.flipped_triangles = len(self.flipped_faces())
        self.token = _new_token()
        layer.state_token = self.token
        if self._mask_dirty:
            self.flush_mask()
            self.mask_token = _new_token()
            layer.mask_token = self.mask_token
            images.pack_mask(layer.mask, self.mask_token)
            self._mask_dirty = False

    def revert(self):
        """Back to the last commit: the stored state, its UVs and its mask."""
        layer = self.layer
        fresh = LiveSession.from_layer(self.core, self.geometry, self.obj, layer)
        self.__dict__.update(fresh.__dict__)
        self.write_uvs()
        if layer.mask is not None:
            images.forget_buffer(layer.mask, layer.mask_token)


def absorbed_warning(pins):
    """What a glue stroke that absorbed these pins reports (None for none)."""
    if not pins:
        return None
    what = "1 pin was" if len(pins) == 1 else f"{len(pins)} pins were"
    return (f"{what} under the glue and became part of it (the texture stays where it was pinned; "
            "Ctrl+Z brings the pin back)")


class AirbrushStroke:
    """One airbrush stroke's dabs, with the upload of the mask to Blender's
    image throttled (the whole-image upload is what is slow,
    docs/performance.md): the image is written after every ``flush_every``
    dabs that reached the mask and by finish(), so no dab is lost. The mouse
    Blend tool and the touch airbrush both paint through one."""

    def __init__(self, session, flush_every=FLUSH_EVERY):
        if flush_every < 1:
            raise ValueError(f"flush_every must be at least 1, got {flush_every}")
        self.session = session
        self.flush_every = flush_every
        self.dabs = 0             # dabs that visited texels
        self.uploads = 0          # mask uploads so far
        self._unshown = 0         # dabs since the last upload

    def dab(self, point, radius, flow, screen_triangle=None, centre=None):
        """LiveSession.airbrush_dab without the upload; returns its texel rectangle."""
        rect = self.session.airbrush_dab(point, radius, flow, screen_triangle=screen_triangle, centre=centre,
                                         write=False)
        if rect[0] < rect[2] and rect[1] < rect[3]:
            self.dabs += 1
            self._unshown += 1
            if self._unshown >= self.flush_every:
                self._upload()
        return rect

    def finish(self):
        """Show the dabs not uploaded yet (the stroke ends: release, Esc, commit)."""
        if self._unshown:
            self._upload()

    def _upload(self):
        self.session.flush_mask()
        self.uploads += 1
        self._unshown = 0


# ---------------------------------------------------------------- the cache

_sessions = {}  # (mesh pointer, layer uid) -> LiveSession


def require_core(core=None):
    """The native module (native.py checks its build), or TextureOperationError saying why not."""
    core = core or native.load()
    if core is None:
        raise TextureOperationError(native.problem())
    return core


def get_session(obj, layer=None, core=None):
    """The live session of ``layer`` (default: the active one) of obj's mesh,
    rebuilt from the stored state if it is missing or stale."""
    core = require_core(core)
    layer = layer or active_layer(obj)
    if layer is None:
        raise TextureOperationError(f"'{obj.name}' has no Depict texture")
    geo = mesh_geometry(core, obj)
    key = (obj.data.as_pointer(), layer.uid)
    session = _sessions.get(key)
    if session is None or session.token != layer.state_token or session.geometry is not geo:
        session = LiveSession.from_layer(core, geo, obj, layer)
        _sessions[key] = session
    session.obj = obj
    if session.mask_token != layer.mask_token or (layer.mask is not None
                                                  and not images.is_current(layer.mask, layer.mask_token)):
        if layer.mask is not None:
            images.forget_buffer(layer.mask, layer.mask_token)
        session.mask_token = layer.mask_token
        session._mask = None
        session._mask_dirty = False
        session._mask_shown = True
    return session


def cached_session(obj):
    """The active layer's session if one is cached and its stored state has not
    changed since, else get_session(obj). For what runs on every redraw (the
    tools' overlay): it skips get_session's check of the mesh's triangles and
    positions, which the tools and operators make before every edit."""
    layer = active_layer(obj)
    if layer is not None:
        session = _sessions.get((obj.data.as_pointer(), layer.uid))
        if session is not None and session.token == layer.state_token:
            return session
    return get_session(obj)


def surface_point_near(obj, world_location, core=None):
    """The SurfacePoint of obj's mesh nearest to a world-space location
    (for scripts: its .face and .barycentric go into the operators)."""
    return picking.nearest_point(mesh_geometry(require_core(core), obj), obj, world_location)


def drop_session(obj, layer):
    _sessions.pop((obj.data.as_pointer(), layer.uid), None)


def clear_caches():
    """Forget every cached session and mesh array (after loading a file)."""
    _sessions.clear()
    _geometry.clear()
    images.forget_all()


# ---------------------------------------------------------------- add / remove / order


DEFAULT_HEIGHT_FRACTION = 0.3


def default_height(geo, view_height=None):
    """DEFAULT_HEIGHT_FRACTION of the mesh's bounding-box diagonal, or of the
    height the view shows at the texture's centre (mesh units) if smaller."""
    extent = float(np.linalg.norm(np.ptp(geo.V[np.unique(geo.F)], axis=0)))
    if view_height is not None and 0.0 < view_height < extent:
        extent = view_height
    return DEFAULT_HEIGHT_FRACTION * extent


def _whole_polygons(core, geo, placement, centre, aspect):
    """The placement's patch grown to whole polygons (so each loop has one
    UV), re-parameterized and placed to agree with the placement at the
    centre and at a second point. Returns (patch, uv)."""
    tx = core.texture
    faces = np.asarray(placement.patch.faces, dtype=np.int32)
    closed = arrays.polygon_closure(faces, geo.triangle_polygons)
    if closed.size == faces.size:
        return placement.patch, np.asarray(placement.uv)
    patch = tx.extract_patch(geo.mesh, closed.tolist())
    param = tx.free_boundary_parameterization(patch.V, patch.F, patch.boundary.tolist())
    # A second point: the old patch's vertex nearest to texture point (0.5, 0.75).
    old_uv = np.asarray(placement.uv)
    k = int(np.argmin(np.linalg.norm(old_uv - (0.5, 0.75), axis=1)))
    face2, w2 = arrays.corner_point(geo.F, faces, int(placement.patch.vertices[k]))
    uv = tx.place_two_points(patch, param, centre.face, centre.weights, np.array([0.5, 0.5]), face2, w2,
                             old_uv[k].copy(), aspect)
    return patch, np.asarray(uv)


def add_texture(obj, image, point, height=0.0, up=None, mask_side=images.DEFAULT_MASK_SIDE, core=None):
    """Put ``image`` on obj's mesh centred at surface point ``point``:
    free-boundary (LSCM) initial placement on a disk patch grown until the
    whole image fits (thesis §1.3-1.4), a UV map, a mask, the layered
    material. ``height`` is the image's height in mesh units (0: 0.3 of the
    mesh's size); ``up`` a local direction for the image's +v (default +Z,
    or +Y where +Z is the normal). Returns (layer, warnings)."""
    core = require_core(core)
    mesh = obj.data
    tx = core.texture
    geo = mesh_geometry(core, obj)
    if len(mesh.uv_layers) >= MAX_UV_MAPS:
        raise TextureOperationError(f"Mesh '{mesh.name}' already has {MAX_UV_MAPS} UV maps, Blender's limit; "
                                    "remove one (or a texture) first")
    width, image_height = image.size[:]
    aspect = width / image_height
    height = float(height) if height > 0.0 else default_height(geo)
    corners = geo.V[geo.F[point.face]]
    normal = np.cross(corners[1] - corners[0], corners[2] - corners[0])
    normal /= max(np.linalg.norm(normal), 1e-300)
    if up is None:
        up = np.array([0.0, 0.0, 1.0])
        if abs(normal @ up) > 0.99:
            up = np.array([0.0, 1.0, 0.0])
    warnings = []
    try:
        placement = tx.place_texture(geo.mesh, point.face, point.weights, height=height, aspect=aspect,
                                     up=np.asarray(up, dtype=np.float64))
        patch, uv = _whole_polygons(core, geo, placement, point, aspect)
        inside = tx.texture_inside_patch(patch, np.ascontiguousarray(uv))
    except tx.TextureError as error:
        if error.kind == "not_a_disk":
            raise TextureOperationError(f"The texture does not fit on a disk-like part of '{mesh.name}' around "
                                        f"that point: within its size the surface has a hole or a handle, which "
                                        f"cannot be flattened without folds ({error}); choose a smaller height or "
                                        f"another point") from None
        raise TextureOperationError(f"The texture cannot be placed: {error}") from None
    if placement.shrunk:
        warnings.append("The texture is clipped: past the clipped edge the surface has a hole or a handle, which "
                        "cannot be flattened without folds, so the texture covers only the part around the point "
                        "that can; choose a smaller height to fit it whole")
    elif not inside:
        warnings.append("The texture is larger than the surface around the point: it is clipped at the patch "
                        "boundary")

    return _add_layer(core, geo, obj, image, aspect, patch, uv, mask_side), warnings


def _add_layer(core, geo, obj, image, aspect, patch, uv, mask_side):
    """A new top layer of ``image`` on ``patch`` at texture coordinates ``uv``
    (UV per patch vertex), all or nothing."""
    mesh = obj.data
    s = mesh.depict_texture
    uid = s.next_uid
    layer = s.layers.add()  # the last one
    try:
        _fill_layer(core, geo, obj, layer, uid, image, aspect, patch, uv, mask_side)
    except Exception:
        # Nothing of a half-added texture stays behind.
        mask, uv_name = layer.mask, layer.uv_map
        _sessions.pop((mesh.as_pointer(), uid), None)
        s.layers.remove(len(s.layers) - 1)
        if uv_name and uv_name in mesh.uv_layers:
            mesh.uv_layers.remove(mesh.uv_layers[uv_name])
        if mask is not None and mask.users == 0:
            bpy.data.images.remove(mask)
        raise
    s.next_uid = uid + 1
    s.active_index = len(s.layers) - 1
    material.rebuild(mesh)
    return s.layers[s.active_index]


def add_texture_at(obj, image, faces, vertex_uv, uv_map="", mask_side=images.DEFAULT_MASK_SIDE, core=None):
    """Put ``image`` on obj's mesh where the caller already placed it: a
    layer like add_texture's (drag, pins, glue, airbrush, bake) whose patch
    is the loop triangles ``faces`` (grown to whole polygons; a disk) and
    whose rest texture coordinates are ``vertex_uv`` (one UV per mesh
    vertex). ``uv_map``: the layer's UV map name if the mesh has none of
    that name (meshes joined for an export share a UV map by its name).
    Returns the layer; raises TextureOperationError."""
    core = require_core(core)
    mesh = obj.data
    geo = mesh_geometry(core, obj)
    if uv_map and uv_map in mesh.uv_layers:
        raise TextureOperationError(f"Mesh '{mesh.name}' already has a UV map '{uv_map}'")
    if len(mesh.uv_layers) >= MAX_UV_MAPS:
        raise TextureOperationError(f"Mesh '{mesh.name}' already has {MAX_UV_MAPS} UV maps, Blender's limit; "
                                    "remove one (or a texture) first")
    closed = arrays.polygon_closure(np.asarray(faces, dtype=np.int32), geo.triangle_polygons)
    try:
        patch = core.texture.extract_patch(geo.mesh, closed.tolist())
    except core.texture.TextureError as error:
        raise TextureOperationError(f"The texture cannot be placed on '{mesh.name}': {error}") from None
    aspect = image.size[0] / image.size[1]
    uv = np.asarray(vertex_uv, dtype=np.float64)[np.asarray(patch.vertices)]
    layer = _add_layer(core, geo, obj, image, aspect, patch, uv, mask_side)
    if uv_map:
        mesh.uv_layers[layer.uv_map].name = uv_map
        layer.uv_map = uv_map
        material.rebuild(mesh)
    return layer


def _fill_layer(core, geo, obj, layer, uid, image, aspect, patch, uv, mask_side):
    mesh = obj.data
    layer.uid = uid
    layer.name = image.name
    layer.image = image
    layer.aspect = aspect
    layer.uv_map = _unique_uv_name(mesh, f"Depict {image.name}")
    layer.triangle_count, layer.vertex_count = geo.F.shape[0], geo.V.shape[0]
    mask_w, mask_h = images.mask_size(image, mask_side)
    layer.mask = images.new_mask(f"{image.name} mask", mask_w, mask_h)
    layer["patch_faces"] = np.asarray(patch.faces, dtype=np.int32)
    X = arrays.to_image_units(uv, aspect)
    layer["rest_uv"] = X.ravel()
    layer["uv"] = X.ravel()
    layer["frozen"] = np.zeros(X.size)
    layer.metric = 'SURFACE'
    layer.mask_token = _new_token()
    images.mark_current(layer.mask, layer.mask_token)
    session = LiveSession.from_layer(core, geo, obj, layer)
    _sessions[(mesh.as_pointer(), uid)] = session
    session.commit()


def remove_texture(obj, layer):
    """Remove a layer, its UV map and mask, and rebuild the material."""
    mesh = obj.data
    s = mesh.depict_texture
    index = next(i for i, candidate in enumerate(s.layers) if candidate.uid == layer.uid)
    drop_session(obj, layer)
    uv_layer = mesh.uv_layers.get(layer.uv_map)
    if uv_layer is not None:
        mesh.uv_layers.remove(uv_layer)
    mask, image = layer.mask, layer.image
    s.layers.remove(index)
    s.active_index = min(s.active_index, len(s.layers) - 1)
    material.rebuild(mesh)
    for datablock in (mask, image):
        if datablock is not None and datablock.users == 0:
            bpy.data.images.remove(datablock)


def move_layer(obj, index, direction):
    """Move layer ``index`` one place up (+1, drawn over more) or down (-1)."""
    s = settings(obj)
    target = index + direction
    if not (0 <= index < len(s.layers)) or not (0 <= target < len(s.layers)):
        raise TextureOperationError("The texture cannot move further in that direction")
    s.layers.move(index, target)
    if s.active_index == index:
        s.active_index = target
    material.rebuild(obj.data)
