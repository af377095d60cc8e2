# SPDX-License-Identifier: GPL-3.0-or-later
"""depict.analyze_mesh: validate the active mesh and store its mean curvature.

The first operator through the whole stack: Blender mesh -> triangle arrays
(bridge) -> native validation, cotangent Laplacian, mixed Voronoi areas and
vertex normals -> point attributes back on the mesh. Shading-based editing
(thesis ch. 2) starts from this curvature.
"""

import time

import bpy

from .. import native, preferences
from ..bridge import mesh as bridge_mesh
from ..bridge import triangles, validation
from ..utils import curvature
from ..utils.context import poll_mesh

CURVATURE_ATTRIBUTE = "depict_mean_curvature"
COLOR_ATTRIBUTE = "depict_mean_curvature_color"


class DEPICT_OT_analyze_mesh(bpy.types.Operator):
    """Validate the active mesh and store its mean curvature as point attributes"""

    bl_idname = "depict.analyze_mesh"
    bl_label = "Analyze Mesh"
    bl_options = {'REGISTER', 'UNDO'}

    @classmethod
    def poll(cls, context):
        return poll_mesh(cls, context)

    def execute(self, context):
        core = native.require(self)
        if core is None:
            return {'CANCELLED'}
        obj = context.active_object
        mesh = obj.data
        prefs = preferences.get(context)

        # Compute everything before writing anything: on any error the mesh
        # is left exactly as it was.
        tris = bridge_mesh.triangulate(mesh)
        vertex_count = tris.V.shape[0]
        if tris.F.shape[0] == 0:
            self.report({'ERROR'}, f"Mesh '{mesh.name}' has no faces to analyze")
            return {'CANCELLED'}
        used, F = triangles.compact(tris.F, vertex_count)
        V = triangles.as_vertices(tris.V[used])
        start = time.perf_counter()
        try:
            inward = validation.validate(core, V, F, mesh, tris, used)
            H = curvature.mean_curvature(core, V, F, triangles.boundary_vertices(F, used.size), validated=True)
        except validation.MeshProblem as problem:
            self.report({'ERROR'}, f"Cannot analyze: {problem}")
            return {'CANCELLED'}
        elapsed = time.perf_counter() - start
        H = triangles.scatter(H, used, vertex_count)
        colors = curvature.diverging_colors(H, prefs.color_percentile)

        bridge_mesh.write_attribute(mesh, CURVATURE_ATTRIBUTE, H, 'FLOAT', 'POINT')
        bridge_mesh.write_attribute(mesh, COLOR_ATTRIBUTE, colors, 'FLOAT_COLOR', 'POINT')
        bridge_mesh.set_active_color(mesh, COLOR_ATTRIBUTE)

        message = (
            f"Mean curvature of '{mesh.name}' ({used.size} vertices, {F.shape[0]} triangles) "
            f"stored in '{CURVATURE_ATTRIBUTE}'"
        )
        if prefs.report_timings:
            message += f"; native core {elapsed * 1e3:.1f} ms"
        self.report({'INFO'}, message)
        if inward:
            self.report({'WARNING'}, inward)
        return {'FINISHED'}
