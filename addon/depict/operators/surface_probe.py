# SPDX-License-Identifier: GPL-3.0-or-later
"""Surface probe: the modal picking tool that later pushpins and live
constraints are built on.

While the mouse moves, a ray through the cursor is cast against the active
mesh with the native BVH (built once, at invoke, from the evaluated mesh in
world space). A marker shows the hit point and its interpolated normal. Each
left click drops a probe Empty there, oriented along that normal, carrying the
hit as custom properties so that it survives save and reload:

    depict_target        the probed mesh object
    depict_face          row of F in the bridge's triangulation of the
                         evaluated mesh
    depict_polygon       the Blender polygon that triangle belongs to
    depict_vertices      F[depict_face]: the triangle's three vertex indices
    depict_barycentric   (w0, w1, w2), sum 1; the point is
                         sum_k w_k * V[depict_vertices[k]] in world space

Enter or Space keeps the probes (one undo step); Esc or right click removes
everything this invocation added.
"""

import bpy
import gpu
import numpy as np
from bpy_extras import view3d_utils
from gpu_extras.batch import batch_for_shader
from mathutils import Matrix, Vector

from .. import native
from ..bridge import mesh as bridge_mesh
from ..bridge import validation

PROBE_COLLECTION = "Depict Probes"

_STATUS_HINTS = "LMB: drop probe    Enter/Space: confirm    Esc/RMB: cancel    MMB/Wheel: navigate"
_NAVIGATION_EVENTS = {
    'MIDDLEMOUSE', 'WHEELUPMOUSE', 'WHEELDOWNMOUSE', 'WHEELINMOUSE', 'WHEELOUTMOUSE',
    'TRACKPADPAN', 'TRACKPADZOOM', 'NDOF_MOTION',
}
_CONFIRM_EVENTS = {'RET', 'NUMPAD_ENTER', 'SPACE'}
_CANCEL_EVENTS = {'ESC', 'RIGHTMOUSE'}

# Marker size on screen, in pixels.
_RING_RADIUS_PX = 12.0
_NORMAL_LENGTH_PX = 40.0
_DOT_RADIUS_PX = 3.0
_RING_SEGMENTS = 32
_MARKER_COLOR = (1.0, 0.55, 0.05, 1.0)


class SurfaceHit:
    """A ray's closest hit: world position and unit normal, the triangle and
    its barycentric coordinates."""

    __slots__ = ("face", "polygon", "vertices", "barycentric", "location", "normal")

    def __init__(self, face, polygon, vertices, barycentric, location, normal):
        self.face = face
        self.polygon = polygon
        self.vertices = vertices
        self.barycentric = barycentric
        self.location = location
        self.normal = normal


class ProbeTarget:
    """The probed mesh in world space with its BVH. Pure NumPy and native
    code: no bpy, so the picking itself can be tested outside Blender.

    V: (n, 3) float64 world positions; F: (m, 3) int32 triangles;
    corner_normals: (m, 3, 3) float64 unit world normals at each triangle
    corner (Blender's split normals, so flat faces and sharp edges stay
    flat); triangle_polygons: (m,) int32, the polygon of each triangle.
    """

    def __init__(self, core, V, F, corner_normals, triangle_polygons):
        self.V = V
        self.F = F
        self.corner_normals = corner_normals
        self.triangle_polygons = triangle_polygons
        self.bvh = core.TriangleBvh(V, F)

    def pick(self, origin, direction):
        """Closest hit of origin + t * direction (t >= 0), or None."""
        hit = self.bvh.intersect(np.asarray(origin, dtype=np.float64),
                                 np.asarray(direction, dtype=np.float64))
        if hit is None:
            return None
        face, w, _t = hit
        face = int(face)
        w = np.asarray(w, dtype=np.float64)
        tri = self.F[face]
        location = w @ self.V[tri]
        normal = w @ self.corner_normals[face]
        length = np.linalg.norm(normal)
        if length < 1e-12:  # opposite corner normals cancel: fall back to the face normal
            a, b, c = self.V[tri]
            normal = np.cross(b - a, c - a)
            length = np.linalg.norm(normal)
        return SurfaceHit(face, int(self.triangle_polygons[face]), tuple(int(i) for i in tri),
                          tuple(float(x) for x in w), location, normal / length)


def _corner_normals(mesh, triangle_loops):
    """Split (corner) normals of mesh, gathered per triangle corner: (m, 3, 3)."""
    normals = np.empty(len(mesh.loops) * 3, dtype=np.float64)
    if hasattr(mesh, "corner_normals"):  # Blender 4.1+
        mesh.corner_normals.foreach_get("vector", normals)
    else:
        mesh.calc_normals_split()
        mesh.loops.foreach_get("normal", normals)
    return normals.reshape(-1, 3)[triangle_loops]


def build_target(core, obj, depsgraph):
    """ProbeTarget of obj's evaluated mesh, in world space."""
    obj_eval = obj.evaluated_get(depsgraph)
    mesh = obj_eval.to_mesh()
    try:
        tri = bridge_mesh.triangulate(mesh)
        corner_normals = _corner_normals(mesh, tri.triangle_loops)
    finally:
        obj_eval.to_mesh_clear()
    M = np.array(obj_eval.matrix_world, dtype=np.float64)
    V = tri.V @ M[:3, :3].T + M[:3, 3]
    # Normals transform with the inverse transpose.
    N = corner_normals @ np.linalg.inv(M[:3, :3])
    N /= np.maximum(np.linalg.norm(N, axis=2, keepdims=True), 1e-30)
    try:
        return ProbeTarget(core, np.ascontiguousarray(V), tri.F, N, tri.triangle_polygons)
    except core.MeshError as error:  # in Blender's terms; modifiers renumber, so then without edge indices
        raise validation.MeshProblem(validation.describe(error, None if obj.modifiers else obj.data, tri)) from None


def _orientation(normal):
    """Rotation taking the Empty's local +Z onto normal."""
    return Vector((0.0, 0.0, 1.0)).rotation_difference(Vector(normal)).to_matrix().to_4x4()


def drop_probe(collection, target_obj, hit, size):
    """An Empty at hit, its +Z along the normal, linked into collection."""
    empty = bpy.data.objects.new("Depict Probe", None)
    empty.empty_display_type = 'ARROWS'
    empty.empty_display_size = size
    empty.matrix_world = Matrix.Translation(Vector(hit.location)) @ _orientation(hit.normal)
    empty["depict_target"] = target_obj
    empty["depict_face"] = hit.face
    empty["depict_polygon"] = hit.polygon
    empty["depict_vertices"] = list(hit.vertices)
    empty["depict_barycentric"] = list(hit.barycentric)
    collection.objects.link(empty)
    return empty


def _context_problem(context):
    """Why the probe cannot run here, or None."""
    area = context.area
    if area is None or area.type != 'VIEW_3D':
        return "Surface Probe works in a 3D Viewport"
    obj = context.active_object
    if obj is None or obj.type != 'MESH':
        return "Surface Probe needs an active mesh object"
    if context.mode != 'OBJECT':
        return "Surface Probe works in Object Mode"
    return None


class DEPICT_OT_surface_probe(bpy.types.Operator):
    """Drop probe points on the active mesh with the mouse (Enter keeps them, Esc discards them)"""

    bl_idname = "depict.surface_probe"
    bl_label = "Surface Probe"
    bl_options = {'REGISTER', 'UNDO'}

    @classmethod
    def poll(cls, context):
        problem = _context_problem(context)
        if problem:
            cls.poll_message_set(problem)
        return problem is None

    def invoke(self, context, event):
        problem = _context_problem(context)
        if problem is None and (context.region is None or context.region.type != 'WINDOW'
                                or context.region_data is None):
            problem = "Surface Probe must start over the 3D Viewport's main region"
        if problem:
            self.report({'WARNING'}, problem)
            return {'CANCELLED'}
        core = native.require(self)
        if core is None:
            return {'CANCELLED'}

        self._object = context.active_object
        try:
            self._target = build_target(core, self._object, context.evaluated_depsgraph_get())
        except (ValueError, RuntimeError) as error:
            self.report({'WARNING'}, f"Surface Probe: cannot probe '{self._object.name}': {error}")
            return {'CANCELLED'}
        if len(self._target.F) == 0:
            self.report({'WARNING'}, f"Surface Probe: '{self._object.name}' has no faces")
            return {'CANCELLED'}

        self._hit = None
        self._dropped = []
        self._created_collection = None
        self._probe_size = 0.08 * max(max(self._object.dimensions), 1e-3)
        self._handler = bpy.types.SpaceView3D.draw_handler_add(
            _draw_marker, (self,), 'WINDOW', 'POST_VIEW')
        try:
            context.workspace.status_text_set(_STATUS_HINTS)
            self._update_hit(context, event)
        except Exception:
            self._finish(context)
            raise
        context.window_manager.modal_handler_add(self)
        return {'RUNNING_MODAL'}

    def modal(self, context, event):
        try:
            return self._handle(context, event)
        except Exception:
            self._discard()
            self._finish(context)
            raise

    def _handle(self, context, event):
        if event.type in _NAVIGATION_EVENTS:
            return {'PASS_THROUGH'}
        if event.type == 'MOUSEMOVE':
            self._update_hit(context, event)
        elif event.type == 'LEFTMOUSE' and event.value == 'PRESS':
            self._update_hit(context, event)
            if self._hit is not None:
                self._dropped.append(drop_probe(self._collection(context), self._object,
                                                self._hit, self._probe_size))
                self._update_header(context)
        elif event.type in _CONFIRM_EVENTS and event.value == 'PRESS':
            self._finish(context)
            if not self._dropped:
                return {'CANCELLED'}
            self.report({'INFO'}, f"Surface Probe: {len(self._dropped)} probe(s) on '{self._object.name}'")
            return {'FINISHED'}
        elif event.type in _CANCEL_EVENTS and event.value == 'PRESS':
            self._discard()
            self._finish(context)
            return {'CANCELLED'}
        return {'RUNNING_MODAL'}

    def cancel(self, context):
        # Blender calls this when the modal is aborted from outside (file
        # load, window closed): leave nothing behind.
        self._discard()
        self._finish(context)

    def _collection(self, context):
        collection = bpy.data.collections.get(PROBE_COLLECTION)
        if collection is None:
            collection = bpy.data.collections.new(PROBE_COLLECTION)
            context.scene.collection.children.link(collection)
            self._created_collection = collection
        return collection

    def _update_hit(self, context, event):
        # A modal handler runs in the context it was added in: this is the
        # region the tool started in, and mouse_region_x/y are relative to it.
        region, rv3d = context.region, context.region_data
        co = (event.mouse_region_x, event.mouse_region_y)
        self._hit = None
        if 0 <= co[0] < region.width and 0 <= co[1] < region.height:
            origin = view3d_utils.region_2d_to_origin_3d(region, rv3d, co)
            direction = view3d_utils.region_2d_to_vector_3d(region, rv3d, co)
            self._hit = self._target.pick(origin, direction)
        self._update_header(context)
        region.tag_redraw()

    def _update_header(self, context):
        dropped = f"{len(self._dropped)} dropped"
        hit = self._hit
        if hit is None:
            text = f"Surface Probe: no surface under cursor  |  {dropped}"
        else:
            w = hit.barycentric
            text = (f"Surface Probe: face {hit.face} (polygon {hit.polygon})  "
                    f"barycentric ({w[0]:.3f}, {w[1]:.3f}, {w[2]:.3f})  |  {dropped}")
        context.area.header_text_set(text)

    def _discard(self):
        """Remove everything this invocation added."""
        for empty in getattr(self, "_dropped", ()):
            bpy.data.objects.remove(empty, do_unlink=True)
        self._dropped = []
        created = getattr(self, "_created_collection", None)
        if created is not None:
            bpy.data.collections.remove(created)
            self._created_collection = None

    def _finish(self, context):
        """Idempotent cleanup shared by every exit path."""
        handler = getattr(self, "_handler", None)
        if handler is not None:
            bpy.types.SpaceView3D.draw_handler_remove(handler, 'WINDOW')
            self._handler = None
        self._hit = None
        if context.area is not None:
            context.area.header_text_set(None)
            context.area.tag_redraw()
        if context.workspace is not None:
            context.workspace.status_text_set(None)


def _world_per_pixel(region, rv3d, location):
    """World length of one pixel at location's depth."""
    co = view3d_utils.location_3d_to_region_2d(region, rv3d, location)
    if co is None:
        return None
    a = view3d_utils.region_2d_to_location_3d(region, rv3d, co, location)
    b = view3d_utils.region_2d_to_location_3d(region, rv3d, co + Vector((1.0, 0.0)), location)
    return (b - a).length


def _draw_marker(op):
    """POST_VIEW callback: a ring in the tangent plane, a dot, and the normal."""
    hit = op._hit
    if hit is None:
        return
    region, rv3d = bpy.context.region, bpy.context.region_data
    if region is None or rv3d is None:
        return
    p = Vector(hit.location)
    n = Vector(hit.normal)
    px = _world_per_pixel(region, rv3d, p)
    if not px:
        return
    tangent = n.orthogonal().normalized()
    bitangent = n.cross(tangent)
    angles = np.linspace(0.0, 2.0 * np.pi, _RING_SEGMENTS + 1)
    ring = [p + (tangent * np.cos(a) + bitangent * np.sin(a)) * (_RING_RADIUS_PX * px) for a in angles]
    lines = [c for i in range(_RING_SEGMENTS) for c in (ring[i], ring[i + 1])]
    lines += [p, p + n * (_NORMAL_LENGTH_PX * px)]
    dot = [p + (tangent * np.cos(a) + bitangent * np.sin(a)) * (_DOT_RADIUS_PX * px) for a in angles]
    dot_tris = [c for i in range(_RING_SEGMENTS) for c in (p, dot[i], dot[i + 1])]

    blend, depth = gpu.state.blend_get(), gpu.state.depth_test_get()
    gpu.state.blend_set('ALPHA')
    gpu.state.depth_test_set('NONE')
    try:
        line_shader = gpu.shader.from_builtin('POLYLINE_UNIFORM_COLOR')
        line_shader.bind()
        line_shader.uniform_float("viewportSize", (region.width, region.height))
        line_shader.uniform_float("lineWidth", 2.0)
        line_shader.uniform_float("color", _MARKER_COLOR)
        batch_for_shader(line_shader, 'LINES', {"pos": lines}).draw(line_shader)

        fill_shader = gpu.shader.from_builtin('UNIFORM_COLOR')
        fill_shader.bind()
        fill_shader.uniform_float("color", _MARKER_COLOR)
        batch_for_shader(fill_shader, 'TRIS', {"pos": dot_tris}).draw(fill_shader)
    finally:
        gpu.state.blend_set(blend)
        gpu.state.depth_test_set(depth)
