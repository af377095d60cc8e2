# SPDX-License-Identifier: GPL-3.0-or-later
"""LiveSession: one texture layer's native DeformationSession (thesis §1.3,
§1.4) with the bookkeeping that ties it to the layer's stored state
(properties.py), and the records it keeps (pins, glue, live constraints).
What it offers is listed in api.py ("API for tools")."""

from dataclasses import dataclass, field

import numpy as np

from ..bridge import mesh as bridge_mesh
from . import arrays, images, layers, picking
from .airbrush import FLUSH_EVERY, AirbrushStroke
from .errors import TextureOperationError
from .picking import SurfacePoint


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
    that ties it to the layer's stored state; api.py's docstring lists its
    calls and their contract (each succeeds or raises and changes nothing)."""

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
        layer = layers.layer_by_uid(self.obj.data, self.uid)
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
        (at the last fold-free position)."""
        return bool(self.native.clamped)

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
        (signed UV area <= 0, a fold), for the overlay and the panel's count."""
        return self.native.flipped_faces()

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

    def forget_mask_edits(self, mask_token):
        """Drop the mask pixels read for editing: the layer's mask is now the
        one stored under ``mask_token`` (undo, redo, a reload changed it)."""
        self.mask_token = mask_token
        self._mask = None
        self._mask_dirty = False
        self._mask_shown = True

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
        name = self.layer.uv_map
        if mesh.uv_layers.get(name) is None:
            bridge_mesh.write_uv_map(mesh, name, np.zeros((len(mesh.vertices), 2)))
        data, key = bridge_mesh.uv_loop_data(mesh, name)
        data.foreach_set(key, per_loop.ravel())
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
        self.token = layers.new_token()
        layer.state_token = self.token
        if self._mask_dirty:
            self.flush_mask()
            self.mask_token = layers.new_token()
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
