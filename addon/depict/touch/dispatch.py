# SPDX-License-Identifier: GPL-3.0-or-later
"""Touch frames -> texture session calls (thesis §1.2, §1.3).

``TouchDispatcher.feed(frame)`` takes the native ``TouchFrame``s a
``TouchReader`` (or any frame source) produces and drives the texture
layer's ``LiveSession`` through its public API (texture/api.py):

* Two-finger placement (Fig. 1.3), mode AUTO: when two fingers land on the
  texture within ``placement_window`` seconds and the texture holds no
  pushpin, the texture points under the two landing points follow the
  fingers. The similarity in UV space is the one that puts those texture
  points at the surface points under the fingers (see _Placement), shown
  with preview_similarity() and applied (apply_similarity + commit) when a
  finger lifts.
* Deformation, modes AUTO and DEFORM: every other finger is a live
  constraint (``LiveConstraintTracker``): down begin_live_constraint, moves
  one move_live_constraints solve per frame, up release_to_pin. With
  ``use_rings`` its influence stops at the radius widget's circle
  (radius_ring), the radius scaled by the finger's pressure. The state
  is committed when the last live constraint became a pin (commit() stores
  no live constraint).
* Airbrush, mode BLEND: every finger dabs (one AirbrushStroke per gesture,
  the mask upload throttled as the mouse tool's) with a radius and flow
  scaled by its pressure; the rest shown and committed when the last
  finger lifts.
* Radius widget: two fingers that land inside its circle pick it up and
  resize it (gestures.RadiusWidget); one finger on it does nothing.

A final frame (the device went away) lifts every finger; ``end_all()``
does the same for Esc. Problems (a finger off the mesh, a native error)
never raise: they are collected in ``messages`` for the operator to report.
"""

import numpy as np

from ..texture import api as texture
from ..texture.api import arrays, picking
from . import gestures

MODES = ('AUTO', 'DEFORM', 'BLEND')


class TouchDispatcher:
    """One modal touch session on ``obj``'s active texture layer.

    obj: the object, or a callable returning it (the operator looks it up by
    name at every gesture: undo replaces Blender's data). core: depict_native. mapper: (x, y) normalized -> (region index, region
    pixels) or None (mapping.Mapper). views: list of (region, rv3d), one per
    mapper region. on_commit: called after every commit (the operator pushes
    an undo step)."""

    def __init__(self, core, obj, mapper, views, *, mode='AUTO', radius=40.0, use_rings=False, flow=0.5,
                 use_pressure=True, widget_centre=None, placement_window=0.25, max_live=10, on_commit=None):
        if mode not in MODES:
            raise ValueError(f"mode must be one of {MODES}, got {mode!r}")
        self.core = core
        self.touch = core.touch
        self._object = obj if callable(obj) else (lambda: obj)
        self.obj = None
        self.mapper = mapper
        self.views = list(views)
        self.mode = mode
        self.use_rings = use_rings
        self.flow = flow
        self.use_pressure = use_pressure
        self.placement_window = placement_window
        self.on_commit = on_commit
        if widget_centre is None:
            widget_centre = (1.5 * radius + 20.0, 1.5 * radius + 20.0)
        self.widget = gestures.RadiusWidget(widget_centre, radius)
        self.max_live = max_live
        self.tracker = self.touch.LiveConstraintTracker(max_live=max_live)
        self.messages = []            # (level, text) for the operator's reports
        self.commits = 0
        self.session = None
        self._handles = {}            # contact id -> live constraint handle
        self._at = {}                 # contact id -> SurfacePoint its constraint was last moved to
        self._contact_view = {}       # contact id -> region index it landed in
        self._landing = {}            # contact id -> (SurfacePoint, UV) where it landed
        self._ignored = set()         # contacts that do nothing (off the texture, extra fingers)
        self._widget_pending = None   # (contact id, region point) of one finger on the widget
        self._down = {}               # contact id -> last contact (every finger the device reports down)
        self._gesture_start = None    # time of the first finger of the current gesture
        self._placement = None        # _Placement while two fingers place the texture
        self._stroke = None           # the AirbrushStroke of the fingers down (mode BLEND)

    # ---- helpers

    def _note(self, level, text):
        if not self.messages or self.messages[-1] != (level, text):
            self.messages.append((level, text))

    def _session(self):
        if self.session is None:
            self.obj = self._object()
            if self.obj is None:
                raise texture.TextureOperationError("the textured object is gone")
            self.session = texture.get_session(self.obj, core=self.core)
        return self.session

    def _pressure(self, value):
        return value if self.use_pressure else None

    def locate(self, x, y, view_index=None):
        """(view index, region pixels) of a normalized point, or None (also
        when view_index is given and the point is in another region)."""
        hit = self.mapper(x, y)
        if hit is None or not 0 <= hit[0] < len(self.views):
            return None
        if view_index is not None and hit[0] != view_index:
            return None
        return hit

    def _pick(self, x, y, view_index=None):
        """(view index, region pixels, SurfacePoint in the patch) or None."""
        hit = self.locate(x, y, view_index)
        if hit is None:
            return None
        index, xy = hit
        region, rv3d = self.views[index]
        s = self._session()
        try:
            point = s.pick(region, rv3d, xy)
        except picking.PickMissed:
            return None
        if not s.in_patch(point):
            return None
        return index, xy, point

    def _commit(self):
        s = self._session()
        try:
            s.commit()
        except (texture.TextureOperationError, RuntimeError, ValueError) as error:
            self._note('WARNING', f"Touch: the texture could not be stored: {error}")
            return
        self.commits += 1
        if self.on_commit is not None:
            self.on_commit()

    # ---- frames

    def feed(self, frame):
        """Apply one TouchFrame."""
        try:
            self._feed(frame)
        except (texture.TextureOperationError, self.core.texture.TextureError, ValueError,
                RuntimeError) as error:
            self._note('WARNING', f"Touch: {error}")
        if frame.final:
            self._note('INFO', "Touch: the device stopped; every finger was lifted")

    def _feed(self, frame):
        if not self._down and any(c.phase != 'up' for c in frame.contacts):
            self._gesture_start = frame.time
            self.session = None  # a new gesture: take the session as it is now (undo, file loads)
            self._session()
        self._radius_widget(frame)
        placing = self._placement is not None
        self._maybe_start_placement(frame)
        if placing:
            self._place(frame)
        events = self.tracker.apply(frame)
        if self.mode == 'BLEND':
            self._airbrush(frame)
        else:
            self._deform(events)
        for c in frame.contacts:
            if c.phase == 'up':
                self._down.pop(c.id, None)
                self._ignored.discard(c.id)
                self._landing.pop(c.id, None)
                self._contact_view.pop(c.id, None)
            else:
                self._down[c.id] = c
        if not self._down:
            self._gesture_start = None

    # ---- radius widget

    def _radius_widget(self, frame):
        w = self.widget
        by_id = {c.id: c for c in frame.contacts}
        if w.held is not None:
            id0, id1 = w.held[:2]
            c0, c1 = by_id.get(id0), by_id.get(id1)
            if c0 is None or c1 is None or c0.phase == 'up' or c1.phase == 'up':
                w.drop()
                for c in (c0, c1):
                    if c is not None and c.phase != 'up':
                        self._ignored.add(c.id)  # the other finger stays idle until it lifts
            else:
                h0, h1 = self.locate(c0.x, c0.y), self.locate(c1.x, c1.y)
                if h0 is not None and h1 is not None and h0[0] == h1[0]:
                    w.move(h0[1], h1[1])
        if self._widget_pending is not None:
            pending = by_id.get(self._widget_pending[0])
            if pending is None or pending.phase == 'up':
                self._widget_pending = None
        for c in frame.contacts:
            if c.phase != 'down' or w.held is not None:
                continue
            hit = self.locate(c.x, c.y)
            if hit is None or not w.contains(hit[1]):
                continue
            self._ignored.add(c.id)
            if self._widget_pending is None:
                self._widget_pending = (c.id, hit[1])
            elif w.try_pick_up(self._widget_pending[0], self._widget_pending[1], c.id, hit[1]):
                self._widget_pending = None

    # ---- two-finger placement

    def _acting(self, frame):
        """Contacts down after this frame that are neither on the widget nor ignored."""
        return [c for c in frame.contacts if c.phase != 'up' and c.id not in self._ignored
                and not self.widget.holds(c.id)]

    def _maybe_start_placement(self, frame):
        if self.mode != 'AUTO' or self._placement is not None or self._gesture_start is None:
            return
        acting = self._acting(frame)
        if len(acting) != 2 or not any(c.phase == 'down' for c in acting):
            return
        if frame.time - self._gesture_start > self.placement_window:
            return
        s = self._session()
        if s.pins or len(s.live_constraints) > sum(1 for c in acting if c.id in self._handles):
            return  # pins or other live constraints hold the texture: deformation
        landed = []
        for c in acting:
            if c.id in self._landing:
                landed.append(self._landing[c.id])
                continue
            picked = self._pick(c.x, c.y)
            if picked is None:
                return
            landed.append((picked[2], s.uv_at(picked[2])))
        for c in acting:  # the first finger's grab becomes part of the placement
            handle = self._handles.pop(c.id, None)
            if handle is not None:
                s.cancel_live_constraint(handle)
                s.write_uvs()
        # The texture points that were under the landing points (before any grab) follow the fingers.
        uv = [s.uv_at(point) for point, _ in landed]
        self._placement = _Placement(self, acting, uv)
        self._ignored.update(c.id for c in acting)  # the tracker's events for them are the placement's
        S = self._placement.similarity(acting)
        if S is not None:
            self._placement.last = S
            s.preview_similarity(S)

    def _place(self, frame):
        """Preview while both fingers are down; apply and store when one lifts
        (the other finger then stays idle until it lifts too)."""
        p = self._placement
        by_id = {c.id: c for c in frame.contacts}
        contacts = [by_id.get(i) for i in p.ids]
        if any(c is None for c in contacts):
            return
        S = p.similarity(contacts)  # an 'up' contact carries its last position
        if S is not None:
            p.last = S
        if any(c.phase == 'up' for c in contacts):
            self._placement = None
            if p.last is not None:
                self._session().apply_similarity(p.last)
                self._commit()
        elif S is not None:
            self._session().preview_similarity(S)

    # ---- deformation (live constraints)

    def _deform(self, events):
        s = None
        moves = {}   # handle -> SurfacePoint
        pins = []
        for e in events:
            cid = e.contact_id
            if e.kind == 'add':
                if cid in self._ignored or self.widget.holds(cid) or self._placement is not None:
                    self._ignored.add(cid)
                    continue
                picked = self._pick(e.x, e.y)
                if picked is None:
                    self._ignored.add(cid)
                    continue
                s = self._session()
                index, xy, point = picked
                ring = None
                if self.use_rings:
                    radius = gestures.pressure_radius(self.widget.radius, self._pressure(e.pressure))
                    ring = s.radius_ring(point, radius, self.views[index], centre=xy)
                absorbed = []
                self._handles[cid] = s.begin_live_constraint(point, ring_faces=ring, absorbed_pins=absorbed)
                warning = texture.absorbed_warning(absorbed)
                if warning:
                    self._note('WARNING', warning)
                self._at[cid] = point
                self._contact_view[cid] = index
                self._landing[cid] = (point, s.uv_at(point))
            elif cid in self._handles:
                picked = self._pick(e.x, e.y, self._contact_view.get(cid))
                # A lift carries the finger's last position: no second solve for the same point.
                if picked is not None and picked[2] != self._at.get(cid):
                    moves[self._handles[cid]] = picked[2]
                    self._at[cid] = picked[2]
                if e.kind == 'pin':
                    pins.append(self._handles.pop(cid))
                    self._at.pop(cid, None)
        if moves:
            s = self._session()
            s.move_live_constraints(list(moves), list(moves.values()))
        for handle in pins:
            self._session().release_to_pin(handle)
        if moves or pins:
            self._session().write_uvs()
        if pins and not self._handles:
            self._commit()

    # ---- airbrush

    def _airbrush(self, frame):
        for c in frame.contacts:
            if c.phase not in ('down', 'move') or c.id in self._ignored or self.widget.holds(c.id):
                continue
            picked = self._pick(c.x, c.y)
            if picked is None:
                continue
            index, xy, point = picked
            region, rv3d = self.views[index]
            s = self._session()
            if self._stroke is None:
                self._stroke = s.airbrush_stroke()
            pressure = self._pressure(c.pressure)
            self._stroke.dab(point, gestures.pressure_radius(self.widget.radius, pressure),
                             gestures.pressure_flow(self.flow, pressure),
                             screen_triangle=s.screen_triangle(region, rv3d, point.face), centre=xy)
        if self._stroke is not None and not any(c.phase != 'up' for c in frame.contacts):
            self._end_stroke()
            self._commit()

    def _end_stroke(self):
        stroke, self._stroke = self._stroke, None
        if stroke is not None:
            stroke.finish()

    # ---- ending

    @property
    def busy(self):
        """A gesture holds state that end_all() would settle."""
        return bool(self._handles) or self._placement is not None or self._stroke is not None

    def end_all(self):
        """Every finger lifts (Esc, the reader stopped): live constraints
        become pins, a placement is applied, an airbrush stroke stored."""
        try:
            s = self._session() if self.busy else None
            if self._placement is not None:
                S, self._placement = self._placement.last, None
                if S is not None:
                    s.apply_similarity(S)
            for handle in self._handles.values():
                s.release_to_pin(handle)
            if s is not None:
                s.write_uvs()
                self._handles.clear()
                self._end_stroke()
                self._commit()
        except (texture.TextureOperationError, self.core.texture.TextureError, ValueError,
                RuntimeError) as error:
            self._note('WARNING', f"Touch: {error}")
        self._handles.clear()
        self._at.clear()
        self._down.clear()
        self._ignored.clear()
        self._landing.clear()
        self._widget_pending = None
        self.widget.drop()
        self.tracker = self.touch.LiveConstraintTracker(max_live=self.max_live)
        self._gesture_start = None

    def finger_points(self):
        """(view index, region pixels, role) of every finger down, for drawing."""
        out = []
        for c in self._down.values():
            hit = self.locate(c.x, c.y)
            if hit is None:
                continue
            if self.widget.holds(c.id):
                role = 'WIDGET'
            elif c.id in self._handles:
                role = 'CONSTRAINT'
            elif self._placement is not None and c.id in self._placement.ids:
                role = 'PLACE'
            else:
                role = 'IDLE'
            out.append((hit[0], hit[1], role))
        return out


class _Placement:
    """Two-finger placement: the texture points (image units) that were
    under the two fingers when they landed, and the fingers that carry them.

    The similarity lives in UV space: it is the one that maps the texture
    coordinates now at the surface points under the fingers to the held
    texture points (arrays.Similarity.two_points), so on a curved surface
    the held points stay exactly under the fingers. A similarity of the
    fingers' screen positions (touch.similarity_from_two_fingers) would
    only be right on a flat, screen-parallel surface."""

    def __init__(self, dispatcher, contacts, uv):
        d = dispatcher
        self.dispatcher = d
        self.ids = [c.id for c in contacts]
        s = d._session()
        self.texture_points = [arrays.to_image_units(np.asarray(u, dtype=np.float64), s.aspect).reshape(2)
                               for u in uv]
        self.view = d.locate(contacts[0].x, contacts[0].y)[0]
        self.last = None

    def similarity(self, contacts):
        """The UV similarity for the fingers at these contacts (in self.ids
        order), or None when a finger is off the texture."""
        d = self.dispatcher
        s = d._session()
        now = []
        for c in contacts:
            picked = d._pick(c.x, c.y, self.view)
            if picked is None:
                return None
            now.append(arrays.to_image_units(np.asarray(s.uv_at(picked[2])), s.aspect).reshape(2))
        try:
            return arrays.Similarity.two_points(now[0], now[1], *self.texture_points)
        except ValueError:
            return None
