# SPDX-License-Identifier: GPL-3.0-or-later
"""Shading Edit display: the active mesh drawn with the shading widget's rho (§2.5).

    rho(n) = (1 - beta) <n, l>+ + beta <n, h>+^p,   h = (e + l) / |e + l|

per pixel, with the solver's vertex normals (area-weighted, the native
vertex_normals) interpolated over each triangle, e the unit direction to
the eye (the view's +z for an orthographic view, towards the eye position
for a perspective one) and l from the Light setting: the viewer
(headlight), the Sun lamp, or a direction. The grey on screen is
a <n, e>+ + (1 - a) rho, a the Ambient setting: a fill light from the
viewer, so the side the light does not reach shows its shape instead of
black. Under the default headlight (l = e) that is rho itself, the image
the solver matches; a = 0 shows rho under any light.

One POST_VIEW draw handler for every 3D viewport, active while
Scene.depict_shading.display is on (or the stroke tool runs). The GPU batch
is rebuilt when the mesh or the object's transform changes.
"""

import bpy
import gpu
import numpy as np
from gpu_extras.batch import batch_for_shader

from .. import native
from ..bridge import mesh as bridge_mesh
from . import views

_VERTEX_SOURCE = """
void main()
{
  world_position = position;
  world_normal = normal;
  gl_Position = view_projection * vec4(position, 1.0);
  /* Drawn over Blender's own drawing of the same surface: a small depth bias. */
  gl_Position.z -= 2e-4 * gl_Position.w;
}
"""

_FRAGMENT_SOURCE = """
void main()
{
  vec3 n = normalize(world_normal);
  vec3 e = perspective > 0.5 ? normalize(eye - world_position) : eye;
  vec3 h = normalize(e + light);
  float rho = (1.0 - glossiness) * max(dot(n, light), 0.0)
            + glossiness * pow(max(dot(n, h), 0.0), exponent);
  /* Ambient: a fill light from the viewer shows the shape where the light does not reach
   * (display only: strokes edit rho; under a headlight the grey is rho itself). The
   * viewport stores linear values and shows them sRGB-encoded: encode the grey so that
   * the grey on screen is this value itself. */
  float c = clamp(ambient * max(dot(n, e), 0.0) + (1.0 - ambient) * rho, 0.0, 1.0);
  float linear = c <= 0.04045 ? c / 12.92 : pow((c + 0.055) / 1.055, 2.4);
  frag_color = vec4(vec3(linear), 1.0);
}
"""

_shader = None
_handler = None
_cache = {"key": None, "batch": None}
_holds = 0  # hold() calls not yet released: the stroke tool while it runs
# The Shading Stroke toolbar tool: the display is on while it is the active tool.
TOOL_IDNAME = "depict.shading_stroke_tool"
# Live preview of the stroke being drawn: (object pointer, batch) or None.
_preview = None


def shader():
    """The rho shader, built once (GPUShaderCreateInfo exists from Blender 3.4 on)."""
    global _shader
    if _shader is None:
        interface = gpu.types.GPUStageInterfaceInfo("depict_rho_interface")
        interface.smooth('VEC3', "world_position")
        interface.smooth('VEC3', "world_normal")
        info = gpu.types.GPUShaderCreateInfo()
        info.push_constant('MAT4', "view_projection")
        info.push_constant('VEC3', "light")
        info.push_constant('VEC3', "eye")
        info.push_constant('FLOAT', "perspective")
        info.push_constant('FLOAT', "glossiness")
        info.push_constant('FLOAT', "exponent")
        info.push_constant('FLOAT', "ambient")
        info.vertex_in(0, 'VEC3', "position")
        info.vertex_in(1, 'VEC3', "normal")
        info.vertex_out(interface)
        info.fragment_out(0, 'VEC4', "frag_color")
        info.vertex_source(_VERTEX_SOURCE)
        info.fragment_source(_FRAGMENT_SOURCE)
        _shader = gpu.shader.create_from_info(info)
    return _shader


def mesh_arrays(core, obj):
    """World positions, the solver's vertex normals and triangles of obj's mesh."""
    tris = bridge_mesh.triangulate(obj.data)
    M = np.array([list(r) for r in obj.matrix_world], dtype=np.float64)
    V = np.ascontiguousarray(tris.V @ M[:3, :3].T + M[:3, 3])
    N = core.vertex_normals(V, tris.F)
    if np.linalg.det(M[:3, :3]) < 0.0:  # mirrored: the faces' winding is backwards in the world
        N = -N
    return V.astype(np.float32), np.asarray(N, dtype=np.float32), tris.F


def _batch(obj):
    core = native.load()
    if core is None:
        return None  # the panels show why
    mesh = obj.data
    key = (mesh.as_pointer(), len(mesh.vertices), len(mesh.polygons), tuple(map(tuple, obj.matrix_world)),
           _generation)
    if _cache["key"] != key:
        _cache["key"], _cache["batch"] = key, None
        try:
            V, N, F = mesh_arrays(core, obj)
        except core.MeshError:  # NaN or inf vertices: nothing to draw, the tools say what is wrong
            return None
        if len(F):
            _cache["batch"] = batch_for_shader(shader(), 'TRIS', {"position": V, "normal": N}, indices=F)
    return _cache["batch"]


def set_preview(obj, V, N, F):
    """Draw these world arrays instead of obj's mesh until clear_preview()."""
    global _preview
    batch = batch_for_shader(shader(), 'TRIS', {"position": np.asarray(V, dtype=np.float32),
                                                 "normal": np.asarray(N, dtype=np.float32)}, indices=F)
    _preview = (obj.as_pointer(), batch)


def clear_preview():
    global _preview
    _preview = None


def hold():
    """Show the display until the matching release(), whatever the panel's setting."""
    global _holds
    _holds += 1


def release():
    global _holds
    _holds = max(0, _holds - 1)


def tool_active(context):
    """True if the Shading Stroke tool is the active tool of the 3D viewport."""
    workspace = context.workspace
    if workspace is None or context.mode != 'OBJECT':
        return False
    tool = workspace.tools.from_space_view3d_mode('OBJECT', create=False)
    return tool is not None and tool.idname == TOOL_IDNAME


def enabled(context):
    settings = getattr(context.scene, "depict_shading", None)
    return settings is not None and (settings.display or _holds > 0 or tool_active(context))


def _draw():
    context = bpy.context
    obj = context.active_object
    if not enabled(context) or obj is None or obj.type != 'MESH' or context.mode != 'OBJECT':
        return
    region, rv3d = context.region, context.region_data
    if rv3d is None:
        return
    previewing = _preview is not None and _preview[0] == obj.as_pointer()
    batch = _preview[1] if previewing else _batch(obj)
    if batch is None:
        return
    settings = context.scene.depict_shading
    view = np.array([list(r) for r in rv3d.view_matrix], dtype=np.float64)
    light, problem = views.resolve_light(context, settings.light_source, settings.light_direction, view)
    if problem:
        return
    perspective = rv3d.is_perspective
    if perspective:
        eye = np.array(rv3d.view_matrix.inverted().translation)
    else:
        eye = views.eye_direction(view)
    program = shader()
    depth = gpu.state.depth_test_get()
    mask = gpu.state.depth_mask_get() if hasattr(gpu.state, "depth_mask_get") else False
    if previewing:
        # The preview surface may lie behind the mesh Blender draws: it gets
        # a depth buffer of its own, so it covers the mesh while drawing.
        gpu.state.active_framebuffer_get().clear(depth=1.0)
        gpu.state.depth_mask_set(True)
    gpu.state.depth_test_set('LESS_EQUAL')
    try:
        program.bind()
        program.uniform_float("view_projection", rv3d.perspective_matrix)
        program.uniform_float("light", tuple(float(x) for x in light))
        program.uniform_float("eye", tuple(float(x) for x in eye))
        program.uniform_float("perspective", 1.0 if perspective else 0.0)
        program.uniform_float("glossiness", settings.glossiness)
        program.uniform_float("exponent", settings.exponent)
        program.uniform_float("ambient", settings.ambient)
        batch.draw(program)
    finally:
        gpu.state.depth_test_set(depth)
        gpu.state.depth_mask_set(mask)


_generation = 0


@bpy.app.handlers.persistent  # stays registered across file loads
def _on_depsgraph_update(scene, depsgraph):
    global _generation
    # Geometry only: the cached batch's key already holds the object's matrix,
    # so moving objects, the camera or the view does not rebuild it.
    for update in depsgraph.updates:
        if update.is_updated_geometry:
            _generation += 1
            return


def tag_redraw(context):
    for window in context.window_manager.windows:
        for area in window.screen.areas:
            if area.type == 'VIEW_3D':
                area.tag_redraw()


def register():
    global _handler
    if not bpy.app.background:
        _handler = bpy.types.SpaceView3D.draw_handler_add(_draw, (), 'WINDOW', 'POST_VIEW')
    bpy.app.handlers.depsgraph_update_post.append(_on_depsgraph_update)


def unregister():
    global _handler, _shader
    if _on_depsgraph_update in bpy.app.handlers.depsgraph_update_post:
        bpy.app.handlers.depsgraph_update_post.remove(_on_depsgraph_update)
    if _handler is not None:
        bpy.types.SpaceView3D.draw_handler_remove(_handler, 'WINDOW')
        _handler = None
    _cache["key"], _cache["batch"] = None, None
    clear_preview()
    _shader = None
