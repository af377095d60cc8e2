# SPDX-License-Identifier: GPL-3.0-or-later
"""The workflow's later stages when an earlier one changes (thesis conclusion:
drawing -> model -> detail -> texture).

When the annotated model (ch. 3) is rebuilt, every part's new surface goes
through ``write_part``:
  * a part no later tool has touched gets the new surface as it is;
  * a part whose surface did not change keeps everything (a drag of one
    primitive does not replay the strokes of the others);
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
import numpy as np

from . import native
from .bridge import mesh as bridge_mesh
from .shading import api as shading


def has_strokes(obj):
    state = getattr(obj, "depict_shading", None)
    return state is not None and len(state.strokes) > 0


def has_textures(obj):
    settings = getattr(obj.data, "depict_texture", None)
    return settings is not None and len(settings.layers) > 0


def write_part(obj, V, F):
    """Give part ``obj`` its rebuilt surface (V, F): the annotated model's triangles."""
    if not has_strokes(obj) and not has_textures(obj):
        bridge_mesh.set_mesh(obj.data, V, F)
        return ""
    if not has_strokes(obj):
        # Textured only: it follows while its triangles stay (positions only).
        if len(obj.data.vertices) == len(V) and bridge_mesh.same_triangles(obj.data, F):
            bridge_mesh.set_mesh(obj.data, V, F)
            return ""
        return _kept_for_textures(obj)
    base = obj.depict_shading.base_mesh
    if base is not None and bridge_mesh.same_surface(base, V, F):
        return ""  # this part's surface did not change: its strokes stand as they are
    source = bpy.data.meshes.new(f".depict_rebuilt_{obj.name}")
    scratch = None
    try:
        bridge_mesh.set_mesh(source, V, F)
        try:
            scratch = shading.replay_on(native.load(), obj, source)
        except shading.ShadingFailure as failure:
            return f"'{obj.name}' kept its surface: {failure}"
        if has_textures(obj) and not _same_topology(scratch, obj.data):
            return _kept_for_textures(obj)
        shading.commit_rebase(obj, source, scratch)
        return f"'{obj.name}': {len(obj.depict_shading.strokes)} shading stroke(s) replayed"
    finally:
        if scratch is not None:
            bpy.data.meshes.remove(scratch)
        bpy.data.meshes.remove(source)


def _kept_for_textures(obj):
    return (f"'{obj.name}' kept its surface: its textures' pins and glue refer to its triangles, "
            "which the rebuild would change; remove its textures to let it follow the model")


def _same_topology(a, b):
    return len(a.vertices) == len(b.vertices) and np.array_equal(bridge_mesh.loop_vertices(a),
                                                                  bridge_mesh.loop_vertices(b)) \
        and len(a.polygons) == len(b.polygons)
