# SPDX-License-Identifier: GPL-3.0-or-later
"""depict.export_model: the whole annotated model as one glTF mesh with one
baked texture, skinned to its armature (the workflow's last step).

The parts stay separate, editable objects (thesis ch. 3 keeps them
segmented); the export works on a joined copy: every part's look (its
colour, its Depict textures or their bake, its shading detail in the
geometry) is baked into one image on a fresh UV map, one material shows it,
the copy goes out with the armature and is deleted again. The scene is left
as it was.
"""

import os

import bpy
import numpy as np
from bpy_extras.io_utils import ExportHelper

from .. import native
from ..annotate import api as annotate
from ..bridge import validation
from ..utils import redo
from ..texture import bake, material

ATLAS_UV_MAP = "Depict Atlas"


class ExportProblem(RuntimeError):
    pass


def _untouched(copy):
    """A part no Depict tool has edited: the joined mesh keeps its own data."""
    return not len(copy.data.depict_texture.layers) and not len(copy.depict_shading.strokes)


def _check_finite(parts):
    """Refuse a part with a NaN or infinite vertex: the bake would leave it out of the model."""
    for obj in parts:
        co = np.empty(len(obj.data.vertices) * 3)
        obj.data.vertices.foreach_get("co", co)
        bad = np.flatnonzero(~np.isfinite(co.reshape(-1, 3)).all(axis=1))
        if bad.size:
            # The shared message (vertex index as Blender shows it, what to do), naming the part.
            raise ExportProblem(validation.describe(f"non-finite coordinate at vertex {bad[0]}", obj))


def _check_writable(filepath):
    """Refuse a path the glTF export could not write, before any baking."""
    existed = os.path.exists(filepath)
    try:
        with open(filepath, "ab"):
            pass
    except OSError as error:
        raise ExportProblem(f"Cannot write '{filepath}': {error.strerror or error}. "
                            f"Choose a file in a folder you can write to") from None
    if not existed:
        os.remove(filepath)


def export_model(context, filepath, resolution=1024, margin=4, use_surface=True):
    """Write the model's parts as one baked mesh (+ armature) to ``filepath``
    (.glb or .gltf); its one surface instead when it has one and use_surface
    (closed and manifold: annotate/one_surface.py). Returns (parts, bones)."""
    scene = context.scene
    surface = annotate.surface_object(scene) if use_surface else None
    parts = [surface] if surface is not None else \
        [o for o in annotate.part_objects(scene).values() if o.type == 'MESH'] + \
        [o for o in (annotate.merged_object(scene),) if o is not None]
    if not parts:
        raise ExportProblem("The scene has no annotated model to export (Annotate panel: load or draw one)")
    _check_finite(parts)
    _check_writable(filepath)
    bake.check_bake_memory(resolution)
    armatures = [o for o in scene.objects if o.type == 'ARMATURE' and any(p.parent == o for p in parts)]
    copies = []
    for obj in parts:
        copy = obj.copy()
        copy.data = obj.data.copy()
        scene.collection.objects.link(copy)
        copies.append(copy)
    joined = next((c for c in copies if _untouched(c)), copies[0])
    # The join removes every copy but ``joined`` and leaves their meshes without users.
    copy_names = [c.name for c in copies]
    mesh_names = [c.data.name for c in copies]
    saved_selection = [o for o in context.view_layer.objects if o.select_get()]
    saved_active = context.view_layer.objects.active
    baked = image = None
    try:
        with context.temp_override(active_object=joined, object=joined, selected_objects=copies,
                                   selected_editable_objects=copies):
            bpy.ops.object.join()
        for key in list(joined.keys()):
            del joined[key]  # a part's model keys: the copy is not part of the editable model
        image = bake.bake_appearance(context, joined, resolution, margin, uv_map=ATLAS_UV_MAP,
                                     name="Depict model baked")
        image.pack()
        mesh = joined.data
        baked = material.baked_material(mesh, image, ATLAS_UV_MAP)
        mesh.materials.clear()
        mesh.materials.append(baked)
        mesh.polygons.foreach_set("material_index", [0] * len(mesh.polygons))
        for obj in context.view_layer.objects:
            obj.select_set(obj == joined or obj in armatures)
        export_format = 'GLTF_SEPARATE' if filepath.lower().endswith(".gltf") else 'GLB'
        with context.temp_override(active_object=joined, object=joined):
            try:
                result = bpy.ops.export_scene.gltf(filepath=filepath, use_selection=True,
                                                   export_format=export_format)
            except RuntimeError as error:  # the exporter's own traceback: its last line says why
                raise ExportProblem(f"Cannot write '{filepath}': {str(error).strip().splitlines()[-1]}") from None
        if result != {'FINISHED'}:
            raise ExportProblem(f"Blender's glTF export did not finish ({result})")
    finally:
        for name in copy_names:
            copy = bpy.data.objects.get(name)
            if copy is not None:
                bpy.data.objects.remove(copy)
        for name in mesh_names:
            mesh = bpy.data.meshes.get(name)
            if mesh is not None and mesh.users == 0:
                bpy.data.meshes.remove(mesh)
        if baked is not None and baked.users == 0:
            bpy.data.materials.remove(baked)
        if image is not None and image.users == 0:
            bpy.data.images.remove(image)
        for obj in context.view_layer.objects:
            obj.select_set(obj in saved_selection)
        context.view_layer.objects.active = saved_active
    return len(parts), sum(len(a.data.bones) for a in armatures)


class DEPICT_OT_export_model(redo.FileBrowserOperator, bpy.types.Operator, ExportHelper):
    """Export the annotated model as one glTF mesh with one baked texture and its armature"""

    bl_idname = "depict.export_model"
    bl_label = "Export Baked Model (glTF)"
    bl_options = {'REGISTER', 'UNDO'}  # the scene ends as it was; undo also covers a failed export

    filename_ext = ".glb"
    filter_glob: bpy.props.StringProperty(default="*.glb;*.gltf", options={'HIDDEN'})
    resolution: bpy.props.IntProperty(name="Texture Size", default=1024, min=64, max=bake.MAX_RESOLUTION,
                                      soft_max=4096,
                                      description="Width and height of the baked texture in pixels")
    margin: bpy.props.IntProperty(name="Margin", default=4, min=0, max=64,
                                  description="Pixels baked past the edge of each UV island")
    use_surface: bpy.props.BoolProperty(name="One Surface", default=True,
                                        description="Export the model's one surface (Make One Surface) "
                                                    "instead of its separate parts, when it has one")

    @classmethod
    def poll(cls, context):
        if context.mode != 'OBJECT':
            cls.poll_message_set("Switch to Object Mode first")
            return False
        return context.scene is not None

    def execute(self, context):
        if native.require(self) is None:
            return {'CANCELLED'}
        try:
            parts, bones = export_model(context, self.filepath, self.resolution, self.margin, self.use_surface)
        except (ExportProblem, bake.BakeProblem) as problem:
            self.report({'ERROR'}, str(problem))
            return {'CANCELLED'}
        self.report({'INFO'}, f"Exported {parts} parts as one mesh with one {self.resolution}² texture"
                    + (f" and {bones} bones" if bones else "") + f" to {self.filepath}")
        return {'FINISHED'}
