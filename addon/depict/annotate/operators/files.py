# SPDX-License-Identifier: GPL-3.0-or-later
"""Load and save an annotated drawing as JSON (docs/annotate.md)."""

import os

import bpy
from bpy.props import BoolProperty, StringProperty
from bpy_extras.io_utils import ExportHelper, ImportHelper

from ... import native
from ...utils import long_work, redo
from .. import api, drawing, model, schema
from ..messages import explain
from . import base


def _resolve(path, base):
    if not path or os.path.isabs(path) or path.startswith("//"):
        return bpy.path.abspath(path) if path else path
    return os.path.normpath(os.path.join(base, path))


def _read_annotations(path, an):
    with open(path, encoding="utf-8") as f:
        return schema.loads(f.read(), an)


class DEPICT_OT_load_annotations(redo.FileBrowserOperator, long_work.LongWork, base.ModelOperator,
                                 bpy.types.Operator, ImportHelper):
    """Load an annotated drawing (JSON, docs/annotate.md) and build its model"""
    bl_idname = "depict.load_annotations"
    bl_label = "Load Annotations"
    long_work_text = "Loading the annotations"

    filename_ext = ".json"
    filter_glob: StringProperty(default="*.json", options={'HIDDEN'})
    setup_drawing: BoolProperty(name="Set Up Drawing", default=True,
                                description="Load the drawing as the underlay, with the 2D camera")

    def work(self, context, token):
        core = native.require(self)
        if core is None:
            return {'CANCELLED'}
        an, path = core.annotate, self.filepath
        try:
            data = yield long_work.python(lambda: _read_annotations(path, an), until=0.1,
                                          text="Reading the file")
        except (OSError, ValueError) as error:
            self.report({'ERROR'}, f"Cannot load '{path}': {explain(error)}")
            return {'CANCELLED'}
        try:
            _problems, native_model = model.check(an, data)
            # Built here, on a worker thread; the change below finds the parts in the builder's cache.
            builder = model.builder(an, context.scene, len(data["primitives"]))
            yield long_work.native(lambda: builder.build(native_model, cancel=token), until=0.9,
                                   text="Building the model")
        except ValueError as error:
            self.report({'ERROR'}, f"'{path}' is not a consistent model: {explain(error)}")
            return {'CANCELLED'}
        yield long_work.step(0.9, "Writing the parts")
        status = api.apply_change(self, context, an, lambda scene: (model.clear_parts(scene), model.write(scene, data)),
                                  converted=(data, native_model))
        if status != {'FINISHED'}:
            return status
        if self.setup_drawing and data["drawing"]["image"]:
            image_path = _resolve(data["drawing"]["image"], os.path.dirname(os.path.abspath(path)))
            image, problem = drawing.load_image(image_path)
            if image is None:
                self.report({'WARNING'}, problem + "; the model is loaded without its drawing")
            else:
                api.set_up_drawing(context, image, keep_size=True)
                hidden = drawing.hide_covering(context.scene)
                if hidden:
                    self.report({'INFO'}, f"Hid {', '.join(hidden)}, which covered the drawing (Alt+H shows it again)")
        return {'FINISHED'}


class DEPICT_OT_save_annotations(bpy.types.Operator, ExportHelper):
    """Save the annotated drawing (primitives, annotations, drawing) as JSON"""
    bl_idname = "depict.save_annotations"
    bl_label = "Save Annotations"
    bl_options = {'REGISTER'}

    filename_ext = ".json"
    filter_glob: StringProperty(default="*.json", options={'HIDDEN'})

    @classmethod
    def poll(cls, context):
        return context.scene is not None

    def execute(self, context):
        text = schema.dumps(model.read(context.scene))
        try:
            with open(self.filepath, "w", encoding="utf-8") as f:
                f.write(text)
        except OSError as error:
            self.report({'ERROR'}, f"Cannot write '{self.filepath}': {error}")
            return {'CANCELLED'}
        self.report({'INFO'}, f"Saved {self.filepath}")
        return {'FINISHED'}


classes = (
    DEPICT_OT_load_annotations,
    redo.file_browser_twin(DEPICT_OT_load_annotations),
    DEPICT_OT_save_annotations,
)
