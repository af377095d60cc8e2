"""Every Blender API name the add-on uses exists in this Blender (tests/blender/blender_api.py),
its shaders compile and the Shading Edit display draws rho where a GPU context can be had."""

import importlib
import textwrap
from pathlib import Path

import bpy
import gpu
import numpy as np
import pytest
from gpu_extras.batch import batch_for_shader
from mathutils import Matrix

import blender_api

SAMPLE_MODULE = """
import bpy
import gpu
from bpy.props import FloatProperty

FUTURE = bpy.app.version >= (99, 0, 0)


def draw():
    if bpy.app.version >= (99, 0, 0):
        bpy.types.TypeOfAFutureBlender
    else:
        bpy.types.Operator
    if not FUTURE:
        gpu.state.blend_set('ALPHA')
        return
    bpy.utils.only_after_the_return
    shader = gpu.shader.from_builtin('FUTURE_SHADER' if FUTURE else 'UNIFORM_COLOR')
    gpu.shader.from_builtin('UNIFORM_COLOR' if FUTURE else 'NO_SUCH_SHADER')
    bpy.utils.no_such_function()
    mask = gpu.state.no_such_getter() if hasattr(gpu.state, "no_such_getter") else False
    bpy.context.scene.anything_at_all
"""


def package_dir(addon):
    return Path(addon.__file__).resolve().parent


def test_the_scan_follows_this_blenders_branches(tmp_path):
    (tmp_path / "sample.py").write_text(textwrap.dedent(SAMPLE_MODULE))
    uses = blender_api.scan(tmp_path)
    names = {u.name for u in uses if not u.shader}
    assert {"bpy.types.Operator", "gpu.state.blend_set", "bpy.props.FloatProperty"} <= names
    # Not run in this Blender: the branch for a later version, the code after
    # an early return, a hasattr-guarded call; scene data is not checked.
    assert not {"bpy.types.TypeOfAFutureBlender", "bpy.utils.only_after_the_return",
                "gpu.state.no_such_getter"} & names
    assert not any(name.startswith("bpy.context") for name in names)
    assert not [u for u in uses if u.shader]


def test_the_scan_reports_missing_names_and_shaders(tmp_path):
    (tmp_path / "sample.py").write_text(textwrap.dedent(SAMPLE_MODULE.replace("if not FUTURE:", "if FUTURE:")))
    uses = blender_api.scan(tmp_path)
    assert [u.name for u in blender_api.missing_names(uses)] == [
        "bpy.utils.only_after_the_return", "bpy.utils.no_such_function"]
    assert sorted(u.name for u in uses if u.shader) == ["NO_SUCH_SHADER", "UNIFORM_COLOR"]
    missing, how = blender_api.missing_shaders(uses)
    if missing is None:
        pytest.skip(how)
    assert [u.name for u in missing] == ["NO_SUCH_SHADER"], how


def test_every_blender_name_the_addon_uses_exists(addon):
    uses = blender_api.scan(package_dir(addon))
    assert len({u.file for u in uses}) > 30 and len(uses) > 300  # the whole add-on was read
    assert {"gpu.state.blend_set", "bpy.types.WorkSpaceTool", "bpy.utils.register_tool"} <= {u.name for u in uses}
    missing = blender_api.missing_names(uses)
    assert not missing, f"Blender {bpy.app.version_string} lacks: " + "; ".join(map(str, missing))


def test_every_builtin_shader_the_addon_uses_exists(addon):
    uses = blender_api.scan(package_dir(addon))
    assert any(u.shader for u in uses)
    missing, how = blender_api.missing_shaders(uses)
    if missing is None:
        pytest.skip(how)
    assert not missing, f"Blender {bpy.app.version_string} ({how}) lacks: " + "; ".join(map(str, missing))


def srgb_to_linear(c):
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def draw_rho_sphere(addon, size=64, radius=0.8):
    """The Shading Edit display's shader drawing a sphere lit from the viewer,
    offscreen; returns the linear grey per pixel (size x size)."""
    display = importlib.import_module(addon.__name__ + ".shading.display")
    bpy.ops.mesh.primitive_uv_sphere_add(segments=64, ring_count=32, radius=radius)
    V, N, F = display.mesh_arrays(addon.native.load(), bpy.context.object)
    program = display.shader()
    batch = batch_for_shader(program, 'TRIS', {"position": V, "normal": N}, indices=F)
    offscreen = gpu.types.GPUOffScreen(size, size)
    with offscreen.bind():
        framebuffer = gpu.state.active_framebuffer_get()
        framebuffer.clear(color=(0.0, 0.0, 0.0, 0.0), depth=1.0)
        gpu.state.depth_test_set('LESS_EQUAL')
        gpu.state.depth_mask_set(True)
        program.bind()
        # Clip space = world space with z flipped: the viewer looks down -z.
        program.uniform_float("view_projection", Matrix.Diagonal((1.0, 1.0, -1.0, 1.0)))
        program.uniform_float("light", (0.0, 0.0, 1.0))
        program.uniform_float("eye", (0.0, 0.0, 1.0))
        program.uniform_float("perspective", 0.0)
        program.uniform_float("glossiness", 0.0)
        program.uniform_float("exponent", 1.0)
        batch.draw(program)
        pixels = np.array(framebuffer.read_color(0, 0, size, size, 4, 0, 'FLOAT').to_list(), dtype=np.float64)
        gpu.state.depth_test_set('NONE')
        gpu.state.depth_mask_set(False)
    offscreen.free()
    return pixels.reshape(size, size, 4)[:, :, 0]


def check_rho_sphere(grey, size=64, radius=0.8):
    """rho = <n, l> = n_z on the sphere: 1 at the centre, sqrt(1 - r^2) at r."""
    def at(x):  # pixel (row, column) of clip-space point (x, 0)
        return grey[size // 2, int(round((x + 1.0) / 2.0 * size - 0.5))]

    for fraction in (0.0, 0.5, 0.8):
        x = fraction * radius
        expected = srgb_to_linear(np.sqrt(1.0 - fraction ** 2))
        assert abs(at(x) - expected) < 0.06, (fraction, at(x), expected)
    assert grey[1, 1] == 0.0  # outside the sphere: the clear colour


def test_shading_display_draws_rho(addon):
    if not blender_api.gpu_context():
        pytest.skip("no GPU context in background mode before Blender 5.1 (tests/gui/test_blender_api.py draws it)")
    check_rho_sphere(draw_rho_sphere(addon))
