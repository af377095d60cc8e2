# SPDX-License-Identifier: GPL-3.0-or-later
"""The Annotate tool's cross-section interactions (thesis §3.4.1, §3.4.2).

* Right click (tool keymap) opens the context menu for the cross-section under the cursor: cross-section
  keys from the palette or drawn, handles added there or the one under the cursor removed, and same-tilt /
  same-scale annotations started there. The menu works on the active primitive at ``edit_t``
  (properties.py), which the right click sets, so the panel's buttons and the menu act alike.
* ``depict.draw_cross_section`` (Alt+C, or the menu): the cross-section shape adjustment mode, a canvas
  over the spine where a closed curve is drawn freehand (x along the symmetry director, normalised by the
  core) or a palette shape is picked with 1-5.
* ``depict.pick_sections`` (Alt+T same tilt, Alt+S same scale, or the menu): click the cross-sections
  (handles or spine points; an ellipsoid's one) that share a tilt or scale, Enter to add the annotation.

Every change goes through the scripted operators' helpers (operators.py), so it undoes, rebuilds and
reports like them.
"""

import math

import bpy
import numpy as np

from .. import native
from . import handles, model, operators, schema, tool
from .messages import explain

CANVAS_RADIUS_PX = 70.0  # radius of the unit circle on the cross-section canvas
PALETTE_KEYS = {'ONE': 'CIRCLE', 'TWO': 'ELLIPSE', 'THREE': 'SQUARE', 'FOUR': 'TRIANGLE', 'FIVE': 'HALF_DISK',
                'NUMPAD_1': 'CIRCLE', 'NUMPAD_2': 'ELLIPSE', 'NUMPAD_3': 'SQUARE', 'NUMPAD_4': 'TRIANGLE',
                'NUMPAD_5': 'HALF_DISK'}
_CANVAS_HINT = ("Cross-section at t = {:.2f}: draw a closed curve (x along the director)    "
                "1-5: circle, ellipse, square, triangle, half disk    Esc/RMB: cancel")
_PICK_HINT = ("{}: click the cross-sections to make equal ({} picked)    Backspace: remove last    "
              "Enter/Space: add    Esc/RMB: cancel")


def _primitives(scene):
    return model.placed_primitives(scene)  # where the parts are


def _circle(center, radius, n=64):
    a = np.linspace(0.0, 2 * math.pi, n, endpoint=False)
    return np.asarray(center, dtype=np.float64) + radius * np.stack([np.cos(a), np.sin(a)], axis=1)


def _disc_tris(center, radius, n=64):
    """TRIS (3D, z = 0) of a filled disc."""
    ring = _circle(center, radius, n)
    c = np.asarray(center, dtype=np.float64)
    tris = np.stack([np.repeat(c[None], n, axis=0), ring, np.roll(ring, -1, axis=0)], axis=1).reshape(-1, 2)
    return np.hstack([tris, np.zeros((len(tris), 1))]).tolist()


class _Region:
    """The 3D view's main region and the mouse in it, in window coordinates (the operators also start
    from the sidebar's buttons, whose own region is not the one drawn on)."""

    def __init__(self, context):
        area = context.area
        self.region = next((r for r in area.regions if r.type == 'WINDOW'), None) if area is not None else None
        self.rv3d = area.spaces.active.region_3d if self.region is not None else None

    def xy(self, event):
        """World xy on the drawing plane under the mouse, or None."""
        if self.region is None:
            return None
        return tool.mouse_to_plane(self.region, self.rv3d, (event.mouse_x - self.region.x,
                                                            event.mouse_y - self.region.y))

    def scale(self):
        """World units per pixel at the region's centre, or None."""
        if self.region is None:
            return None
        return tool.world_per_pixel(self.region, self.rv3d, (self.region.width / 2, self.region.height / 2))


class _ToolOperator(tool.ViewportOperator):
    """invoke() checks for the native core, finds the main region, then calls
    ``begin(context, event, an, view)`` (``an`` = ``depict_native.annotate``, ``view`` a _Region)."""

    def invoke(self, context, event):
        core = native.require(self)
        if core is None:
            return {'CANCELLED'}
        return self.begin(context, event, core.annotate, _Region(context))


class _Modal(_ToolOperator):
    """Status/header hints and the POST_VIEW draw handler of a modal interaction, removed on every exit."""

    def _start(self, context, draw):
        def draw_in_this_view():  # not in the checking view
            if bpy.context.region == self._view.region:
                draw()

        self._handler = bpy.types.SpaceView3D.draw_handler_add(draw_in_this_view, (), 'WINDOW', 'POST_VIEW')
        context.window_manager.modal_handler_add(self)
        self._hint_set(context)

    def _hint_set(self, context, extra=""):
        tool.show_hint(context, self._hint() + (f"    ({extra})" if extra else ""))

    def _cleanup(self, context):
        if getattr(self, "_handler", None) is not None:
            bpy.types.SpaceView3D.draw_handler_remove(self._handler, 'WINDOW')
            self._handler = None
        tool.show_hint(context, None)

    def cancel(self, context):
        self._cleanup(context)


class DEPICT_OT_draw_cross_section(_Modal, bpy.types.Operator):
    """Draw a cylinder's cross-section at t freehand over its spine, or pick one from the palette (thesis §3.4.1)"""
    bl_idname = "depict.draw_cross_section"
    bl_label = "Draw Cross-Section"
    bl_options = {'REGISTER', 'UNDO'}

    primitive_id: bpy.props.IntProperty(name="Id", min=0, description="0: the cylinder under the mouse")
    t: bpy.props.FloatProperty(name="t", min=0.0, max=1.0, default=0.5,
                               description="Where on the spine (with an id)")

    def begin(self, context, event, an, view):
        self._an, self._view = an, view
        xy, scale = view.xy(event), view.scale()
        if xy is None or scale is None:
            self.report({'WARNING'}, "Look at the drawing (camera or top view) to draw a cross-section")
            return {'CANCELLED'}
        primitives = _primitives(context.scene)
        if not self.primitive_id:
            hit = handles.section_at(self._an, primitives, xy, tool.PICK_RADIUS_PX * scale)
            if hit is None or primitives[hit[0]]["type"] != schema.CYLINDER:
                self.report({'WARNING'}, "Point at a generalized cylinder's spine to draw its cross-section")
                return {'CANCELLED'}
            self.primitive_id, self.t = primitives[hit[0]]["id"], hit[1]
        index, p = operators.cylinder_item(self, context.scene, self.primitive_id)
        if p is None:
            return {'CANCELLED'}
        self._index, self._p = index, p
        self._center = handles._frame2(p["spine"], self.t)[0]
        self._radius = CANVAS_RADIUS_PX * scale
        self._points = []
        self._start(context, self._draw)
        return {'RUNNING_MODAL'}

    def _hint(self):
        return _CANVAS_HINT.format(self.t)

    def _draw(self):
        region = bpy.context.region
        c, r = self._center, self._radius
        tool._draw({"canvas": ([], _disc_tris(c, 1.35 * r)),
                    "annotation": (tool._lines(_circle(c, r), closed=True) +  # the unit circle
                                   tool._lines([c, c + [1.25 * r, 0.0]]) +  # x: the symmetry director
                                   tool._lines([c + [1.25 * r, 0.0], c + [1.1 * r, 0.08 * r]]) +
                                   tool._lines([c + [1.25 * r, 0.0], c + [1.1 * r, -0.08 * r]]), []),
                    "stroke": (tool._lines(self._points) if len(self._points) > 1 else [], [])}, region)

    def _apply(self, context, key):
        sections = operators.with_section_key(self._p["sections"], key)
        return operators.replace_primitive(tool._StatusReports(self), context, self._an, self._index,
                                           dict(self._p, sections=sections))

    def modal(self, context, event):
        try:
            if event.type in {'ESC', 'RIGHTMOUSE'} and event.value == 'PRESS':
                self._cleanup(context)
                return {'CANCELLED'}
            if event.type in PALETTE_KEYS and event.value == 'PRESS':
                self._cleanup(context)
                return self._apply(context, operators.section_key(self._an, self.t,
                                                                  PALETTE_KEYS[event.type].lower()))
            if event.type in {'MOUSEMOVE', 'INBETWEEN_MOUSEMOVE', 'LEFTMOUSE'}:
                xy = self._view.xy(event)
                if event.type == 'LEFTMOUSE' and event.value == 'PRESS':
                    self._points = [] if xy is None else [xy]
                else:
                    tool.extend_stroke(self._points, xy)
                context.area.tag_redraw()
                if event.type == 'LEFTMOUSE' and event.value == 'RELEASE' and self._points:
                    return self._finish(context)
            return {'RUNNING_MODAL'}
        except Exception:
            self._cleanup(context)
            raise

    def _finish(self, context):
        drawn = np.asarray(self._points, dtype=np.float64) - self._center
        self._points = []
        try:
            key = operators.section_key(self._an, self.t, "drawn", drawn)
        except ValueError as error:  # stay in the mode: the user draws again or cancels
            self._hint_set(context, "Cross-section: " + explain(error) + "; draw again")
            return {'RUNNING_MODAL'}
        self._cleanup(context)
        return self._apply(context, key)


class DEPICT_OT_pick_sections(_Modal, bpy.types.Operator):
    """Click the cross-sections that share a tilt or a scale, then press Enter to annotate them (thesis §3.4.2)"""
    bl_idname = "depict.pick_sections"
    bl_label = "Pick Equal Cross-Sections"
    bl_options = {'REGISTER', 'UNDO'}

    kind: bpy.props.EnumProperty(name="Kind", items=(('SAME_TILT', "Same Tilt", ""),
                                                     ('SAME_SCALE', "Same Scale", "")))
    start: bpy.props.EnumProperty(name="Start", items=(
        ('CURSOR', "Under the Mouse", "Start with the cross-section under the mouse"),
        ('ACTIVE', "Active", "Start with the active primitive's cross-section at the edit t"),
        ('NONE', "None", "Start with nothing picked")))

    def begin(self, context, event, an, view):
        self._an, self._view = an, view
        self._scale = view.scale()
        if self._scale is None:
            self.report({'WARNING'}, "Look at the drawing (camera or top view) to pick cross-sections")
            return {'CANCELLED'}
        self._picked = []  # section refs {"primitive", "t"}
        p = model.active_primitive(context.scene)
        if self.start == 'CURSOR':
            self._pick(context, event)
        elif self.start == 'ACTIVE' and p is not None:
            t = model.settings(context.scene).edit_t if p.kind == 'CYLINDER' else 0.0
            self._picked.append({"primitive": p.id, "t": t})
        self._start(context, self._draw)
        return {'RUNNING_MODAL'}

    def _hint(self):
        return _PICK_HINT.format("Same tilt" if self.kind == 'SAME_TILT' else "Same scale", len(self._picked))

    def _pick(self, context, event):
        xy = self._view.xy(event)
        if xy is None:
            return
        primitives = _primitives(context.scene)
        hit = handles.section_at(self._an, primitives, xy, tool.PICK_RADIUS_PX * self._scale)
        if hit is not None:
            self._picked.append({"primitive": primitives[hit[0]]["id"], "t": float(hit[1])})

    def _draw(self):
        by_id = {p["id"]: p for p in _primitives(bpy.context.scene)}
        centers = []
        for ref in self._picked:
            p = by_id.get(ref["primitive"])
            if p is not None:
                centers.append(handles._frame2(p["spine"], ref["t"])[0] if p["type"] == schema.CYLINDER
                               else np.array(p["center"]))
        if centers:
            tool._draw({"stroke": ([], tool._squares(centers, 1.6 * tool.HANDLE_SIZE_PX * self._scale))},
                       bpy.context.region)

    def modal(self, context, event):
        try:
            if event.type in {'ESC', 'RIGHTMOUSE'} and event.value == 'PRESS':
                self._cleanup(context)
                return {'CANCELLED'}
            if event.type == 'LEFTMOUSE' and event.value == 'PRESS':
                self._pick(context, event)
                self._hint_set(context)
            elif event.type == 'BACK_SPACE' and event.value == 'PRESS' and self._picked:
                self._picked.pop()
                self._hint_set(context)
            elif event.type in {'RET', 'NUMPAD_ENTER', 'SPACE'} and event.value == 'PRESS':
                if len(self._picked) < 2:
                    self._hint_set(context, "pick at least two cross-sections")
                    return {'RUNNING_MODAL'}
                self._cleanup(context)
                d = {"type": self.kind.lower(), "sections": self._picked}
                return operators.add_annotation(tool._StatusReports(self), context, self._an, d)
            elif event.type in {'MIDDLEMOUSE', 'WHEELUPMOUSE', 'WHEELDOWNMOUSE'}:
                return {'PASS_THROUGH'}  # navigate while picking
            return {'RUNNING_MODAL'}
        except Exception:
            self._cleanup(context)
            raise


# ---- the context menu

_menu_handle = {}  # the handle under the mouse at the last right click: {"kind", "index"}


class DEPICT_OT_annotate_context_menu(_ToolOperator, bpy.types.Operator):
    """The Annotate tool's context menu for the cross-section under the mouse (cross-sections, handles,
    same tilt / scale)"""
    bl_idname = "depict.annotate_context_menu"
    bl_label = "Annotate Context Menu"
    bl_options = {'INTERNAL'}

    def begin(self, context, event, an, view):
        xy, scale = view.xy(event), view.scale()
        _menu_handle.clear()
        if xy is not None and scale is not None:
            s = model.settings(context.scene)
            hit = handles.section_at(an, _primitives(context.scene), xy, tool.PICK_RADIUS_PX * scale)
            if hit is not None:
                s.active_primitive, s.edit_t = hit[0], hit[1]
                if hit[2] is not None:
                    _menu_handle.update(kind=hit[2][0], index=hit[2][1])
        bpy.ops.wm.call_menu(name=DEPICT_MT_annotate_context.bl_idname)
        return {'FINISHED'}


class DEPICT_MT_section_palette(bpy.types.Menu):
    """Cross-section keys from the palette, at the active cylinder's edit t"""
    bl_idname = "DEPICT_MT_section_palette"
    bl_label = "Cross-Section from Palette"

    def draw(self, context):
        p = model.active_primitive(context.scene)
        if p is None or p.kind != 'CYLINDER':
            self.layout.label(text="Make a cylinder active first")
            return
        t = model.settings(context.scene).edit_t
        for shape, label, _description in operators.SECTION_KEY_SHAPES:
            if shape == 'DRAWN':
                continue
            op = self.layout.operator("depict.edit_section_key", text=label)
            op.primitive_id, op.action, op.t, op.shape = p.id, 'ADD', t, shape


class DEPICT_MT_annotate_context(bpy.types.Menu):
    bl_idname = "DEPICT_MT_annotate_context"
    bl_label = "Annotate"

    def draw(self, context):
        layout = self.layout
        p = model.active_primitive(context.scene)
        if p is None:
            layout.label(text="Right-click a primitive's spine or handle")
            return
        t = model.settings(context.scene).edit_t
        layout.label(text=f"{p.name} (id {p.id})" + (f", t = {t:.2f}" if p.kind == 'CYLINDER' else ""))
        if p.kind == 'CYLINDER':
            layout.menu(DEPICT_MT_section_palette.bl_idname, icon='MESH_CIRCLE')
            op = layout.operator("depict.draw_cross_section", text="Draw Cross-Section...", icon='GREASEPENCIL')
            op.primitive_id, op.t = p.id, t
            layout.separator()
            for handle, label in (('SCALE', "Scale"), ('TILT', "Tilt"), ('DIRECTOR', "Symmetry Director")):
                op = layout.operator("depict.edit_handles", text=f"Add {label} Handle Here")
                op.primitive_id, op.action, op.handle, op.t = p.id, 'ADD', handle, t
            if _menu_handle:
                kind = _menu_handle["kind"]
                op = layout.operator("depict.edit_handles", text=f"Remove This {kind.title()} Handle", icon='X')
                op.primitive_id, op.action, op.handle, op.index = p.id, 'REMOVE', kind, _menu_handle["index"]
        layout.separator()
        for kind, label in (('SAME_TILT', "Same Tilt from Here..."), ('SAME_SCALE', "Same Scale from Here...")):
            op = layout.operator("depict.pick_sections", text=label)
            op.kind, op.start = kind, 'ACTIVE'


classes = (
    DEPICT_OT_draw_cross_section,
    DEPICT_OT_pick_sections,
    DEPICT_OT_annotate_context_menu,
    DEPICT_MT_section_palette,
    DEPICT_MT_annotate_context,
)
