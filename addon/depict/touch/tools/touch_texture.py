# SPDX-License-Identifier: GPL-3.0-or-later
"""depict.touch_texture: the multi-touch texture session (thesis §1.2, §1.3).

A modal operator that opens the touch device (native TouchReader: a reader
thread, frames polled without blocking on a window-manager timer) and hands
every frame to a TouchDispatcher. Mouse and keyboard events pass through,
so the mouse tools keep working while fingers place, deform or airbrush
the texture. Esc ends the session as if every finger lifted. Its overlay
(utils/draw.py): the radius widget and a circle per finger, coloured by role.
"""

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty

from ... import native, preferences
from ...utils import context as context_checks
from ...utils import draw
from .. import api, devices, dispatch, mapping

WIDGET_COLOR = (1.0, 0.8, 0.2, 0.9)
FINGER_COLORS = {'CONSTRAINT': (0.2, 0.9, 0.3, 0.9), 'PLACE': (0.3, 0.6, 1.0, 0.9), 'WIDGET': WIDGET_COLOR,
                 'IDLE': (0.7, 0.7, 0.7, 0.6)}
FINGER_RADIUS = 12.0
TIMER_PERIOD = 1.0 / 120.0  # docs/performance.md "Multi-touch": a 60 Hz timer adds up to a frame

_HINT = {
    'AUTO': "Two fingers on a pin-free texture: place it · one or more fingers: live constraints, "
            "pinned on lift",
    'DEFORM': "Each finger (up to 10): a live constraint, pinned on lift",
    'BLEND': "Each finger: airbrush, pressure sets radius and flow",
}


class DEPICT_OT_touch_texture(bpy.types.Operator):
    """Place, deform and airbrush the active texture with a multi-touch screen or touchpad (Esc ends)"""

    bl_idname = "depict.touch_texture"
    bl_label = "Touch Texture"
    bl_options = {'REGISTER', 'UNDO'}

    mode: EnumProperty(name="Mode", default='AUTO', items=(
        ('AUTO', "Place / Deform", "Two fingers on a texture without pins place it; otherwise every finger is a "
                                   "live constraint"),
        ('DEFORM', "Deform", "Every finger is a live constraint that becomes a pushpin when lifted"),
        ('BLEND', "Blend", "Every finger airbrushes the texture's transparency"),
    ))
    radius: FloatProperty(name="Radius", default=40.0, min=4.0, max=1000.0, subtype='PIXEL',
                          description="Radius of influence (the radius widget; two fingers on it resize it)")
    use_rings: BoolProperty(name="Limit Influence", default=False,
                            description="Live constraints only move the texture inside the radius (glued ring)")
    flow: FloatProperty(name="Flow", default=0.5, min=0.0, max=1.0, subtype='FACTOR',
                        description="Airbrush flow at full pressure")
    use_pressure: BoolProperty(name="Pressure", default=True,
                               description="Finger pressure scales the radius of influence and the airbrush flow")

    @classmethod
    def poll(cls, context):
        return context_checks.poll_mesh(cls, context, needs_texture=True)

    # ---- start

    def invoke(self, context, event):
        return self._start(context, (event.mouse_x, event.mouse_y))

    def execute(self, context):
        # Without an event (scripts, background mode): touchpads map to the first viewport.
        return self._start(context, None)

    def _start(self, context, mouse):
        core = native.require(self)
        if core is None:
            return {'CANCELLED'}
        if not hasattr(core, "touch"):
            devices.set_status("Unavailable: " + devices.NO_TOUCH_MODULE)
            self.report({'WARNING'}, devices.NO_TOUCH_MODULE)
            return {'CANCELLED'}
        if context.window is None or context.area is None:
            self.report({'WARNING'}, "Touch Texture runs in a 3D viewport of a window")
            return {'CANCELLED'}
        prefs = preferences.get(context)
        source, device = api.open_frame_source(context, core, prefs)
        if source is None:
            devices.set_status("Unavailable: " + device)
            self.report({'WARNING'}, device + " Touch is off; the mouse tools work as usual.")
            return {'CANCELLED'}
        regions = api.view_regions(context.window)
        self._mapper = api.make_mapper(prefs, device, context.window, regions, mouse)
        self._areas = [a for a, _r, _v in regions]
        self._regions = [r for _a, r, _v in regions]
        self._commits_pushed = 0
        if not regions:
            source.stop()
            self.report({'WARNING'}, "Touch Texture needs a 3D viewport in this window")
            return {'CANCELLED'}
        # The radius widget in the bottom-right corner of the viewport, clear of the toolbar.
        corner = self._regions_width(regions) - 1.5 * self.radius - 40.0, 1.5 * self.radius + 40.0
        name = context.active_object.name
        self.dispatcher = dispatch.TouchDispatcher(
            core, lambda: bpy.data.objects.get(name), self._mapper, [(r, v) for _a, r, v in regions], mode=self.mode,
            radius=self.radius, use_rings=self.use_rings, flow=self.flow, use_pressure=self.use_pressure,
            widget_centre=corner, on_commit=self._push_undo)
        self._source = source
        self._device = device
        self._timer = context.window_manager.event_timer_add(TIMER_PERIOD, window=context.window)
        self._draw = bpy.types.SpaceView3D.draw_handler_add(self._draw_overlay, (), 'WINDOW', 'POST_PIXEL')
        self._area = context.area
        where = f" at {device['path']}" if device.get("path") else ""
        devices.set_status(f"In use: {devices.describe(device)}{where}")
        self._hints(context)
        context.window_manager.modal_handler_add(self)
        return {'RUNNING_MODAL'}

    def _regions_width(self, regions):
        return regions[self._mapper.active][1].width if 0 <= self._mapper.active < len(regions) else 400.0

    def _push_undo(self):
        bpy.ops.ed.undo_push(message="Touch Texture")
        self._commits_pushed += 1

    # ---- running

    def _hints(self, context):
        d = self.dispatcher
        fingers = len(d.finger_points())
        text = f"Touch ({self.mode.title()}): {fingers} finger(s) · radius {d.widget.radius:.0f} px · " \
               f"{_HINT[self.mode]} · two fingers on the circle: resize · Esc: end"
        if self._area is not None:
            self._area.header_text_set(text)
        if context.workspace is not None:
            context.workspace.status_text_set("Touch Texture: Esc end · mouse tools work as usual")

    def _report_messages(self):
        for level, text in self.dispatcher.messages:
            self.report({level}, text)
        self.dispatcher.messages.clear()

    def modal(self, context, event):
        if event.type == 'TIMER':  # ours or not: polling never blocks, and other timers pass on
            return self._poll(context)
        if event.type == 'ESC' and event.value == 'PRESS':
            return self._finish(context, "Touch session ended")
        if event.type == 'MOUSEMOVE' and not self._mapper.direct:
            hit = mapping.region_at((event.mouse_x, event.mouse_y), self._mapper.regions)
            if hit is not None and not self.dispatcher.busy:
                self._mapper.active = hit[0]
        return {'PASS_THROUGH'}

    def _follow_layout(self, context):
        """The window and viewports may have moved or been resized since the start."""
        try:
            self._mapper.window = mapping.Rect.of(context.window)
            self._mapper.regions = [mapping.Rect.of(r) for r in self._regions]
        except ReferenceError:  # a viewport was closed: keep the last layout
            pass

    def _poll(self, context):
        if not self.dispatcher.busy:
            self._follow_layout(context)
        frames = self._source.poll_frames()
        for frame in frames:
            self.dispatcher.feed(frame)
        self._report_messages()
        if frames:
            for area in self._areas:
                area.tag_redraw()
            self._hints(context)
        status = self._source.status()
        if status["state"] != 'running':
            message = status["message"] or f"The touch device stopped ({status['state']})"
            devices.set_status("Unavailable: " + message)
            return self._finish(context, message, level='WARNING')
        return {'PASS_THROUGH'}

    # ---- ending (every path)

    def _cleanup(self, context):
        if getattr(self, "_timer", None) is not None:
            context.window_manager.event_timer_remove(self._timer)
            self._timer = None
        if getattr(self, "_draw", None) is not None:
            bpy.types.SpaceView3D.draw_handler_remove(self._draw, 'WINDOW')
            self._draw = None
        if getattr(self, "_source", None) is not None:
            self._source.stop()
            self._source = None
        if getattr(self, "_area", None) is not None:
            self._area.header_text_set(None)
            for area in self._areas:
                area.tag_redraw()
        if context.workspace is not None:
            context.workspace.status_text_set(None)

    def _finish(self, context, message, level='INFO'):
        self.dispatcher.end_all()
        self._report_messages()
        self._cleanup(context)
        if level == 'INFO':
            devices.set_status("")
        self.report({level}, message)
        # Every gesture already pushed its own undo step (one per commit).
        return {'CANCELLED'}

    def cancel(self, context):
        self.dispatcher.end_all()
        self._cleanup(context)
        devices.set_status("")

    # ---- overlay

    def _draw_overlay(self):
        try:
            index = self._regions.index(bpy.context.region)
        except ValueError:
            return
        d = self.dispatcher
        if index == self._mapper.active or self._mapper.direct:
            held = d.widget.held is not None
            draw.circles([d.widget.centre], d.widget.radius, WIDGET_COLOR[:3] + (0.9 if held else 0.5,), 2)
        fingers = [(xy, role) for view, xy, role in d.finger_points() if view == index]
        for role, colour in FINGER_COLORS.items():
            draw.circles([xy for xy, r in fingers if r == role], FINGER_RADIUS, colour, 2)


classes = (DEPICT_OT_touch_texture,)
