"""What the operation benchmarks share: the add-on enabled, real meshes as objects."""

import os
import sys
from pathlib import Path

import addon_utils
import bpy

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
import real_data  # noqa: E402


def ensure_addon(script):
    """The enabled Depict add-on's module name; exits naming ``script`` if it is not installed.

    With DEPICT_EXTENSION_ZIP set (Blender 4.2+ or the bpy module), that
    extension package is installed and enabled first."""
    for name in ("depict", "bl_ext.user_default.depict"):
        if name in bpy.context.preferences.addons:
            return name
    if os.environ.get("DEPICT_EXTENSION_ZIP"):
        bpy.ops.extensions.package_install_files(
            filepath=os.environ["DEPICT_EXTENSION_ZIP"], repo="user_default", enable_on_install=True)
        if "bl_ext.user_default.depict" in bpy.context.preferences.addons:
            return "bl_ext.user_default.depict"
        sys.exit(f"{script}: the extension {os.environ['DEPICT_EXTENSION_ZIP']} did not enable")
    errors = []
    addon_utils.enable("depict", default_set=True, handle_error=errors.append)
    if "depict" not in bpy.context.preferences.addons:
        sys.exit(f"{script}: the Depict add-on is not installed: {errors}")
    return "depict"


def real_object(name):
    """One of tests/real_data.py's meshes as a new, active, selected object."""
    V, F = real_data.mesh(name)
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(V.tolist(), [], F.tolist())
    mesh.update()
    obj = bpy.data.objects.new(name, mesh)
    bpy.context.collection.objects.link(obj)
    bpy.context.view_layer.objects.active = obj
    obj.select_set(True)
    return obj


def front_ortho_camera(ortho_scale, resolution):
    """The scene's camera (made if missing) looking down -Z from z = 5, orthographic."""
    scene = bpy.context.scene
    if scene.camera is None:
        camera = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
        scene.collection.objects.link(camera)
        scene.camera = camera
    cam = scene.camera
    cam.location = (0.0, 0.0, 5.0)
    cam.rotation_euler = (0.0, 0.0, 0.0)
    cam.data.type = 'ORTHO'
    cam.data.ortho_scale = ortho_scale
    scene.render.resolution_x = scene.render.resolution_y = resolution
    scene.render.resolution_percentage = 100
    return cam
