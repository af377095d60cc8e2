# SPDX-License-Identifier: GPL-3.0-or-later
"""The workflow's later stages when an earlier one changes (thesis conclusion:
drawing -> model -> detail -> texture).

When the annotated model (ch. 3) is rebuilt, every part's new surface goes
through ``write_part``:
  * a part no later tool has touched gets the new surface as it is;
  * a part with shading strokes (ch. 2) gets them replayed: the new surface
    becomes the stroke list's base and every stroke is applied again on it;
  * a part with textures (ch. 1) follows as long as its triangles stay the
    same (the texture session rebuilds itself when only positions move). A
    rebuild that would change its triangles would orphan the textures' pins
    and glue, so that part keeps its current surface, and the model's status
    says so: remove its textures (or clear its strokes) to let it follow.
Nothing is dropped silently: a stroke that no longer applies keeps the
part's current surface and its list, and the status names the stroke.
Returns a note for the model's status, or "" when nothing needed saying.
"""

import bpy

from . import native


def has_strokes(obj):
    state = getattr(obj, "depict_shading", None)
    return state is not None and len(state.strokes) > 0


def has_textures(obj):
    settings = getattr(obj.data, "depict_texture", None)
    return settings is not None and len(settings.layers) > 0


def _triangles(mesh):
    loops = [0] * len(mesh.loops)
    mesh.loops.foreach_get("vertex_index", loops)
    return len(mesh.vertices), len(mesh.polygons), loops


def write_part(obj, write_surface):
    """Give part ``obj`` its rebuilt surface; ``write_surface(mesh)`` writes it into a mesh."""
    if not has_strokes(obj) and not has_textures(obj):
        write_surface(obj.data)
        return ""
    from .shading import engine, history

    source = bpy.data.meshes.new(f".depict_rebuilt_{obj.name}")
    scratch = None
    try:
        write_surface(source)
        if has_strokes(obj):
            core = native.load()
            try:
                scratch = history.replay_on(core, obj, source)
            except engine.ShadingFailure as failure:
                return f"'{obj.name}' kept its surface: {failure}"
        result = scratch if scratch is not None else source
        if has_textures(obj) and _triangles(result) != _triangles(obj.data):
            return (f"'{obj.name}' kept its surface: its textures' pins and glue refer to its triangles, "
                    "which the rebuild would change; remove its textures to let it follow the model")
        if scratch is not None:
            history.commit_rebase(obj, source, scratch)
            return f"'{obj.name}': {len(obj.depict_shading.strokes)} shading stroke(s) replayed"
        write_surface(obj.data)
        return ""
    finally:
        if scratch is not None:
            bpy.data.meshes.remove(scratch)
        bpy.data.meshes.remove(source)
