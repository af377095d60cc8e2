# SPDX-License-Identifier: GPL-3.0-or-later
"""One Surface: the model's parts as one closed, manifold mesh with smooth blends where they meet.

The union is Blender's own voxel remesh (OpenVDB's mesh -> level set ->
mesh, the Remesh modifier in Voxel mode, triangulated): it resolves every
overlap of the parts, whatever their triangles, and its output is closed and
manifold by construction. The blends are the native core's
(annotate/blend.h): umbrella smoothing weighted by the distance to a second
part's surface, so only a band of ``blend radius`` around each junction
rounds into a fillet and the rest of every part keeps its remeshed shape.
docs/annotate.md ("One surface") explains the choice.

The surface is one object, ``Depict Surface``, in the model's collection;
the parts stay, hidden, as the editable source. Every rebuild of the model
makes the surface again (a drag of the Annotate tool once, on release), and
it goes through workflow.write_part like a part: its shading strokes are
replayed on the new surface, its textures keep it while its triangles stay.
"""

import bpy
import numpy as np

from .. import native, workflow
from ..utils import long_work
from ..bridge import mesh as bridge_mesh
from . import armature, model

SURFACE_NAME = "Depict Surface"
SURFACE_KEY = "depict_surface"
MAX_ITERATIONS = 400


class SurfaceProblem(ValueError):
    pass


def drawing_extent(scene):
    s = model.settings(scene)
    return max(s.width, s.height) * model.double(s, "pixel_size")


def resolved(scene, blend_radius=None, voxel_size=None):
    """(blend radius, voxel size) in world units: the settings (or the values given), or their
    defaults (0 = automatic)."""
    s = model.settings(scene)
    extent = drawing_extent(scene)
    blend_radius = s.blend_radius if blend_radius is None else blend_radius
    voxel_size = s.voxel_size if voxel_size is None else voxel_size
    radius = blend_radius if blend_radius > 0 else 0.02 * extent
    voxel = voxel_size if voxel_size > 0 else min(0.004 * extent, radius / 2.0)
    return radius, voxel


def _triangles(mesh):
    tri = bridge_mesh.triangulate(mesh)
    return np.asarray(tri.V, dtype=np.float64), np.asarray(tri.F, dtype=np.int32)


def part_surfaces(scene):
    """[(V world, F)] of every part object, in the part order."""
    out = []
    merged = model.merged_object(scene)
    for obj in list(model.part_objects(scene).values()) + ([merged] if merged is not None else []):
        if obj.type != 'MESH' or not len(obj.data.polygons):
            continue
        V, F = _triangles(obj.data)
        M = np.array(obj.matrix_world, dtype=np.float64)
        out.append((np.ascontiguousarray(V @ M[:3, :3].T + M[:3, 3]), np.ascontiguousarray(F)))
    return out


def voxel_union(scene, parts, voxel):
    """Blender's voxel remesh of all parts together, triangulated: (V, F) of their closed union."""
    offsets = np.cumsum([0] + [len(V) for V, _ in parts])
    V = np.vstack([V for V, _ in parts])
    F = np.vstack([F + o for (_, F), o in zip(parts, offsets)])
    source = bpy.data.meshes.new(".depict_union")
    obj = bpy.data.objects.new(".depict_union", source)
    result = None
    try:
        bridge_mesh.set_mesh(source, V, F)
        scene.collection.objects.link(obj)
        remesh = obj.modifiers.new("Remesh", 'REMESH')
        remesh.mode = 'VOXEL'
        remesh.voxel_size = voxel
        remesh.adaptivity = 0.0
        obj.modifiers.new("Triangulate", 'TRIANGULATE')
        depsgraph = bpy.context.evaluated_depsgraph_get()
        depsgraph.update()
        result = bpy.data.meshes.new_from_object(obj.evaluated_get(depsgraph))
        return _triangles(result)
    finally:
        bpy.data.objects.remove(obj)
        bpy.data.meshes.remove(source)
        if result is not None:
            bpy.data.meshes.remove(result)


def make(an, scene):
    """(V, F) of the one surface of the scene's current parts. Raises SurfaceProblem."""
    V, F, _parts = long_work.run_to_end(make_steps(an, scene))
    return V, F


def make_steps(an, scene, token=None, blend_radius=None, voxel_size=None):
    """make() as long work (utils/long_work.py), with these settings (resolved()): it writes
    nothing; returns (V, F, parts), parts what it was made from (part_surfaces)."""
    parts = part_surfaces(scene)
    if not parts:
        raise SurfaceProblem("The model has no parts: add a primitive first")
    radius, voxel = resolved(scene, blend_radius, voxel_size)
    extent = drawing_extent(scene)
    if not (np.isfinite(radius) and radius <= extent):
        raise SurfaceProblem(f"Blend Radius {radius:.4g} is not a length up to the drawing's width "
                             f"({extent:.4g}): lower it, or set 0 for the default")
    if not (np.isfinite(voxel) and voxel <= extent):
        raise SurfaceProblem(f"Voxel Size {voxel:.4g} is not a length up to the drawing's width "
                             f"({extent:.4g}): lower it, or set 0 for the default")
    if extent / voxel > 2000:
        raise SurfaceProblem(f"Voxel size {voxel:.4g} is too fine for a model {extent:.4g} wide "
                             f"(at most 2000 voxels across): raise it")
    yield long_work.step(0.05, "Remeshing the parts")
    union_V, F = voxel_union(scene, parts, voxel)
    if not len(F):
        raise SurfaceProblem(f"The voxel remesh left nothing: voxel size {voxel:.4g} is larger than the parts")
    iterations = int(np.clip(round(2.0 * (radius / voxel) ** 2), 0, MAX_ITERATIONS))
    yield long_work.step(0.4, "Blending the junctions")
    V = yield long_work.native(lambda: an.blend_junctions(union_V, F, parts, radius, iterations, cancel=token),
                               until=1.0)
    return V, F, parts


def surface_object(scene):
    s = model.settings(scene)
    obj = s.surface
    return obj if obj is not None and obj.name in bpy.data.objects and obj.type == 'MESH' else None


def _material():
    mat = bpy.data.materials.get("Depict Surface")
    if mat is None:
        mat = model._material(0).copy()
        mat.name = "Depict Surface"
    return mat


def show_parts(scene, visible):
    for obj in model.part_objects(scene).values():
        obj.hide_render = not visible
        if obj.name in bpy.context.view_layer.objects:
            obj.hide_set(not visible)


def update(an, scene, create=False):
    """Make the surface again from the current parts (create: even if the scene has none yet).

    Returns a note for the model's status ("" when nothing needed saying).
    """
    if surface_object(scene) is None and not create:
        return ""
    return write(scene, *make(an, scene))


def write(scene, V, F):
    """Put (V, F) in the scene's surface object (made if need be); returns update()'s note."""
    obj = surface_object(scene)
    if obj is None:
        mesh = bpy.data.meshes.new(SURFACE_NAME)
        obj = bpy.data.objects.new(SURFACE_NAME, mesh)
        obj[SURFACE_KEY] = True
        model.model_collection(scene).objects.link(obj)
        mesh.materials.append(_material())
        model.settings(scene).surface = obj
    note = workflow.write_part(obj, V, F)
    show_parts(scene, False)
    rebind(obj)
    return note


def rebind(obj):
    """A surface made again keeps following its armature: its weights from the armature's bones."""
    arm = obj.parent
    if arm is None or arm.type != 'ARMATURE' or not len(arm.data.bones):
        return
    M = arm.matrix_world
    bones = list(arm.data.bones)
    chains = [np.array([tuple(M @ b.head_local), tuple(M @ b.tail_local)], dtype=np.float64) for b in bones]
    armature.bind(obj, arm, chains, [[b.name] for b in bones])


def remove(scene):
    obj = surface_object(scene)
    if obj is not None:
        mesh = obj.data
        bpy.data.objects.remove(obj)
        if mesh.users == 0:
            bpy.data.meshes.remove(mesh)
    model.settings(scene).surface = None
    show_parts(scene, True)
