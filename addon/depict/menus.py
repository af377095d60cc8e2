# SPDX-License-Identifier: GPL-3.0-or-later
"""Depict in Blender's menus, where Blender users look for an operation;
menu search (F3) finds what the editors' menus hold, so it finds these too.

    3D Viewport > Add > Depict Model       the annotated model: a drawing to annotate,
                                           annotations to load, its armature
    3D Viewport > Object > Depict          every operation, by system (Annotate, Shading,
                                           Texture), also in the Object context menu
    Image Editor > Image                   annotate the image being shown
    File > Import / Export                 annotations (.json), the baked model (.glb)
    right click in the Depict tools        the Annotate tool's menu (annotate/tools/context_menu.py),
                                           DEPICT_MT_shading and DEPICT_MT_texture_context

Operators that only scripts and tool strokes call (a stroke's points, a
surface point to pin) carry 'INTERNAL' instead: they are the tools' and
the scripts' API, not menu entries (tests/blender/test_menus.py checks
that every other Depict operator is in one of these menus).
"""

import os

import bpy

from .annotate import api as annotate


def _entry(layout, idname, text=None, icon='NONE', **props):
    op = layout.operator(idname, text=text, icon=icon) if text is not None else layout.operator(idname, icon=icon)
    for name, value in props.items():
        setattr(op, name, value)
    return op


# ---------------------------------------------------------------- Object > Depict


class DEPICT_MT_annotate(bpy.types.Menu):
    """Depict's structured annotations: the model built from primitives over a drawing"""
    bl_idname = "DEPICT_MT_annotate"
    bl_label = "Annotate"

    def draw(self, context):
        layout = self.layout
        _entry(layout, "depict.annotate_drawing", "Annotate Drawing...", 'IMAGE_REFERENCE')
        _entry(layout, "depict.load_annotations", "Load Annotations...", 'IMPORT')
        _entry(layout, "depict.save_annotations", "Save Annotations...", 'EXPORT')
        layout.separator()
        _entry(layout, "depict.rebuild_model", icon='FILE_REFRESH')
        _entry(layout, "depict.make_armature", icon='ARMATURE_DATA')
        _entry(layout, "depict.make_surface", icon='MOD_REMESH')
        _entry(layout, "depict.remove_surface", icon='X')
        _entry(layout, "depict.project_drawing", icon='BRUSH_DATA')
        layout.operator_menu_enum("depict.annotate_selected", "kind", text="Annotate Selected Parts")
        layout.menu(DEPICT_MT_annotations.bl_idname)
        layout.separator()
        p = annotate.active_primitive(context.scene) if context.scene is not None else None
        row = layout.row()
        row.enabled = p is not None
        _entry(row, "depict.remove_primitive", "Remove Active Primitive" + (f" '{p.name}'" if p else ""), 'X',
               primitive_id=p.id if p is not None else 0)


class DEPICT_MT_annotations(bpy.types.Menu):
    """The model's annotations: remove one, or move a same-tilt or same-scale cross-section"""
    bl_idname = "DEPICT_MT_annotations"
    bl_label = "Annotations"

    def draw(self, context):
        layout = self.layout
        annotations = annotate.settings(context.scene).annotations if context.scene is not None else ()
        if not len(annotations):
            layout.label(text="No annotations yet")
        for i, a in enumerate(annotations):
            d = annotate.annotation_dict(a)
            _entry(layout, "depict.remove_annotation", f"Remove {annotate.describe(d)}", 'X', index=i)
            if a.kind in ('SAME_TILT', 'SAME_SCALE'):
                for k, ref in enumerate(d["sections"]):
                    _entry(layout, "depict.edit_annotation_section",
                           f"    Cross-Section of {ref['primitive']} at t = {ref['t']:.2f}...",
                           index=i, action='SET', position=k)


class DEPICT_MT_shading(bpy.types.Menu):
    """Depict's shading-based surface editing (also the Shading Stroke tool's right-click menu)"""
    bl_idname = "DEPICT_MT_shading"
    bl_label = "Shading"

    def draw(self, context):
        layout = self.layout
        _entry(layout, "depict.shading_draw", icon='BRUSH_DATA')
        _entry(layout, "depict.shading_second_view", icon='WINDOW')
        layout.separator()
        _entry(layout, "depict.shading_stroke_delete", "Delete Active Stroke", 'REMOVE')
        _entry(layout, "depict.shading_flip_slope", "Flip Active Stroke's Slope", 'ARROW_LEFTRIGHT')
        _entry(layout, "depict.shading_strokes_clear", icon='TRASH')
        layout.separator()
        _entry(layout, "depict.analyze_mesh", icon='MOD_SMOOTH')


class DEPICT_MT_texture(bpy.types.Menu):
    """Depict's direct texture placement on the active mesh (also the texture tools' right-click menu)"""
    bl_idname = "DEPICT_MT_texture"
    bl_label = "Texture"

    def draw(self, context):
        layout = self.layout
        _entry(layout, "depict.add_texture", "Add Texture...", 'ADD')
        _entry(layout, "depict.remove_texture", icon='REMOVE')
        _entry(layout, "depict.move_texture_layer", "Move Texture Up", 'TRIA_UP', direction='UP')
        _entry(layout, "depict.move_texture_layer", "Move Texture Down", 'TRIA_DOWN', direction='DOWN')
        layout.separator()
        for mode, text in (('TRANSLATE', "Move Texture"), ('ROTATE', "Rotate Texture"), ('SCALE', "Scale Texture")):
            _entry(layout, "depict.texture_place", text, mode=mode)
        _entry(layout, "depict.place_texture", "Place Texture by Two Points")
        _entry(layout, "depict.transform_texture", "Transform Texture by Values")
        _entry(layout, "depict.make_plastic", icon='MOD_SOFT')
        layout.separator()
        _entry(layout, "depict.remove_pin", "Remove Active Pin", 'UNPINNED')
        _entry(layout, "depict.set_texture_radius", icon='PROP_CON')
        _entry(layout, "depict.texture_radius", "Resize Radius Widget", target='CONSTRAINT')
        _entry(layout, "depict.remove_glue", "Remove Active Glue Record", 'REMOVE')
        _entry(layout, "depict.clear_glue", icon='X')
        layout.separator()
        _entry(layout, "depict.touch_texture", "Touch Texture", 'HAND', mode='AUTO')
        _entry(layout, "depict.touch_texture", "Touch Blend", 'BRUSH_DATA', mode='BLEND')
        layout.separator()
        _entry(layout, "depict.bake_textures", icon='RENDER_STILL')


class DEPICT_MT_object(bpy.types.Menu):
    """Depict's operations, by system in the workflow's order"""
    bl_idname = "DEPICT_MT_object"
    bl_label = "Depict"

    def draw(self, context):
        layout = self.layout
        layout.menu(DEPICT_MT_annotate.bl_idname, icon='GREASEPENCIL')
        layout.menu(DEPICT_MT_shading.bl_idname, icon='BRUSH_DATA')
        layout.menu(DEPICT_MT_texture.bl_idname, icon='TEXTURE')
        layout.separator()
        _entry(layout, "depict.export_model", "Export Baked Model (glTF)...", 'EXPORT')


# ---------------------------------------------------------------- Add > Depict Model


class DEPICT_MT_add(bpy.types.Menu):
    """An annotated model: from a drawing, or from saved annotations"""
    bl_idname = "DEPICT_MT_add"
    bl_label = "Depict Model"

    def draw(self, context):
        layout = self.layout
        layout.operator_context = 'INVOKE_REGION_WIN'
        _entry(layout, "depict.annotate_drawing", "Drawing to Annotate...", 'IMAGE_REFERENCE')
        _entry(layout, "depict.load_annotations", "From Annotations...", 'IMPORT')
        _entry(layout, "depict.make_armature", "Armature from Model", 'ARMATURE_DATA')


# ---------------------------------------------------------------- right click in the texture tools


class DEPICT_MT_texture_context(bpy.types.Menu):
    """The texture tools' right-click menu: the active texture, its pins and glue"""
    bl_idname = "DEPICT_MT_texture_context"
    bl_label = "Depict Texture"

    def draw(self, context):
        DEPICT_MT_texture.draw(self, context)


# ---------------------------------------------------------------- in Blender's menus


def _draw_object(self, context):
    self.layout.separator()
    self.layout.menu(DEPICT_MT_object.bl_idname)


def _draw_add(self, context):
    if context.mode != 'OBJECT':
        return
    self.layout.separator()
    self.layout.menu(DEPICT_MT_add.bl_idname, icon='GREASEPENCIL')


def _draw_image(self, context):
    """Image Editor > Image: annotate the image on show (it needs a file on disk)."""
    space = context.space_data
    image = getattr(space, "image", None)
    path = bpy.path.abspath(image.filepath, library=image.library) if image is not None and image.filepath else ""
    layout = self.layout
    layout.separator()
    row = layout.row()
    row.enabled = bool(path) and os.path.isfile(path)
    row.operator_context = 'EXEC_DEFAULT'
    _entry(row, "depict.annotate_drawing", "Annotate Drawing in Depict", 'IMAGE_REFERENCE', filepath=path)


def _draw_import(self, context):
    _entry(self.layout, "depict.load_annotations", "Depict Annotations (.json)")


def _draw_export(self, context):
    _entry(self.layout, "depict.save_annotations", "Depict Annotations (.json)")
    _entry(self.layout, "depict.export_model", "Depict Baked Model (.glb)")


# (Blender menu, draw function): appended on register, removed on unregister.
APPENDED = (
    ("VIEW3D_MT_object", _draw_object),
    ("VIEW3D_MT_object_context_menu", _draw_object),
    ("VIEW3D_MT_add", _draw_add),
    ("IMAGE_MT_image", _draw_image),
    ("TOPBAR_MT_file_import", _draw_import),
    ("TOPBAR_MT_file_export", _draw_export),
)

classes = (
    DEPICT_MT_annotations,
    DEPICT_MT_annotate,
    DEPICT_MT_shading,
    DEPICT_MT_texture,
    DEPICT_MT_object,
    DEPICT_MT_add,
    DEPICT_MT_texture_context,
)


def register():
    """Append the entries to Blender's menus (after ``classes`` are registered)."""
    for menu, draw in APPENDED:
        getattr(bpy.types, menu).append(draw)


def unregister():
    for menu, draw in reversed(APPENDED):
        getattr(bpy.types, menu).remove(draw)
