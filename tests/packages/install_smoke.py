# SPDX-License-Identifier: GPL-3.0-or-later
"""Install a Depict package into a clean Blender profile and use it.

    run_clean_profile.sh blender --background --factory-startup --python-exit-code 1 \
        --python tests/packages/install_smoke.py -- --legacy-zip build/dist/depict-...-legacy-....zip
    run_clean_profile.sh .venv/bin/python tests/packages/install_smoke.py --extension-zip build/dist/depict-0.1.0.zip

The first installs the legacy add-on zip the way Preferences > Add-ons >
Install does (Blender 3.x); the second installs the extension zip the way
Preferences > Get Extensions > Install from Disk does (Blender 4.2+, the
bpy module). The profile must be empty (run_clean_profile.sh makes one), so
the add-on that runs is the one inside the package; with the Blender
binary, the preferences are then saved with the add-on enabled and Blender
is started again in the background, where add-ons register before any key
configuration exists. The smoke scenario, one real operation of each
system: the native core loads from the package, depict.analyze_mesh writes
its curvature attribute, depict.add_texture and depict.place_texture lay a
generated picture on a sphere (ch. 1), depict.shading_stroke darkens a flat
patch to its target intensity (ch. 2), depict.load_annotations builds the
bundled teddy bear's parts (ch. 3), and the texture layer survives saving
and reopening the file. Exits 0 on success, 1 with a message otherwise.
"""

import argparse
import os
import sys
import tempfile
import traceback
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
TEDDY_BEAR = ROOT / "blender_scripts" / "data" / "drawings" / "teddy_bear.json"

def arguments():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else sys.argv[1:]
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    kind = parser.add_mutually_exclusive_group(required=True)
    kind.add_argument("--legacy-zip", type=Path)
    kind.add_argument("--extension-zip", type=Path)
    return parser.parse_args(argv)


def check(condition, message):
    if not condition:
        raise AssertionError(message)


def install(bpy, addon_utils, args):
    if args.legacy_zip:
        result = bpy.ops.preferences.addon_install(filepath=str(args.legacy_zip.resolve()))
        check(result == {'FINISHED'}, f"addon_install returned {result}")
        addon_utils.modules_refresh()
        errors = []
        addon_utils.enable("depict", default_set=True, handle_error=errors.append)
        check(not errors, f"enabling the add-on failed: {errors}")
        return "depict"
    result = bpy.ops.extensions.package_install_files(
        filepath=str(args.extension_zip.resolve()), repo="user_default", enable_on_install=True)
    check(result == {'FINISHED'}, f"package_install_files returned {result}")
    return "bl_ext.user_default.depict"


def smoke(bpy, name, profile):
    import importlib

    import numpy as np

    check(name in bpy.context.preferences.addons, f"{name} is not enabled")
    package = importlib.import_module(name)
    check(Path(package.__file__).resolve().is_relative_to(profile),
          f"the add-on ran from {package.__file__}, not from the clean profile {profile}")
    check(package.native.available(), f"native core unavailable: {package.native.problem()}")
    native_file = Path(package.native.load().__file__).resolve()
    check(native_file.is_relative_to(profile), f"the native core came from {native_file}, not from the package")
    # The thread controls of the BLAS and OpenMP runtime CHOLMOD calls are
    # found, also when they are the package's own renamed copies.
    native = package.native.load()
    check(native.blas_threads() > 0 and native.openmp_max_threads() > 0,
          f"no BLAS/OpenMP thread control: {native.blas_threads()}, {native.openmp_max_threads()}")

    blender_names(package)

    bpy.ops.wm.read_homefile(use_factory_startup=True)
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    bpy.ops.mesh.primitive_uv_sphere_add(segments=32, ring_count=16, radius=1.0)
    sphere = bpy.context.object
    check(bpy.ops.depict.analyze_mesh() == {'FINISHED'}, "analyze_mesh failed")
    check("depict_mean_curvature" in sphere.data.attributes, "no curvature attribute")
    curvature = np.zeros(len(sphere.data.vertices))
    sphere.data.attributes["depict_mean_curvature"].data.foreach_get("value", curvature)
    # A unit sphere's mean curvature is 1 everywhere (up to the mesh's discretisation).
    check(abs(np.median(np.abs(curvature)) - 1.0) < 0.05, f"median |H| = {np.median(np.abs(curvature))}")

    folder = Path(tempfile.mkdtemp(prefix="depict_smoke_"))
    picture = bpy.data.images.new("smoke_picture", 32, 32)
    pixels = np.ones((32, 32, 4), np.float32)
    pixels[:, :16, :3] = (1.0, 0.0, 0.0)
    picture.pixels.foreach_set(pixels.ravel())
    picture.filepath_raw = str(folder / "smoke_picture.png")
    picture.file_format = 'PNG'
    picture.save()
    bpy.data.images.remove(picture)

    session = importlib.import_module(name + ".texture.api")
    front = session.surface_point_near(sphere, (0.0, -1.0, 0.0))
    check(bpy.ops.depict.add_texture(filepath=str(folder / "smoke_picture.png"), height=0.8,
                                     face=front.face, barycentric=front.barycentric) == {'FINISHED'},
          "add_texture failed")
    first = session.surface_point_near(sphere, (-0.3, -0.95, 0.0))
    second = session.surface_point_near(sphere, (0.3, -0.95, 0.0))
    check(bpy.ops.depict.place_texture(face=first.face, barycentric=first.barycentric,
                                       face_2=second.face, barycentric_2=second.barycentric,
                                       texture_point=(0.2, 0.5), texture_point_2=(0.8, 0.5)) == {'FINISHED'},
          "place_texture failed")
    layers = sphere.data.depict_texture.layers
    check(len(layers) == 1 and layers[0].uv_map in sphere.data.uv_layers, "no texture layer with its UV map")

    shading_stroke(bpy, np)
    annotated_model(bpy, np)

    path, sphere_name = folder / "smoke.blend", sphere.name
    bpy.ops.wm.save_as_mainfile(filepath=str(path))
    bpy.ops.wm.open_mainfile(filepath=str(path))
    reopened = bpy.data.objects[sphere_name]
    check(len(reopened.data.depict_texture.layers) == 1, "the texture layer did not survive reopening")
    if bpy.app.binary_path:  # the Blender binary; the bpy module ("") does not load saved add-ons on import
        restart_with_the_addon_enabled(bpy, name)
    print(f"install_smoke: {name} installed into {profile} and working")


def blender_names(package):
    """Every Blender name the installed add-on uses exists in this Blender,
    and so does every built-in shader it asks for (tests/blender/blender_api.py)."""
    sys.path.insert(0, str(ROOT / "tests" / "blender"))
    import blender_api

    uses = blender_api.scan(Path(package.__file__).parent)
    check(len(uses) > 300, f"only {len(uses)} Blender API uses read from the add-on")
    missing = blender_api.missing_names(uses)
    check(not missing, "this Blender lacks: " + "; ".join(map(str, missing)))
    shaders, how = blender_api.missing_shaders(uses)
    check(not shaders, f"this Blender ({how}) lacks the shaders: " + "; ".join(map(str, shaders or [])))
    print(f"install_smoke: {len(uses)} Blender API uses resolve; shaders {how}")


def shading_stroke(bpy, np):
    """Thesis Fig. 2.2: a darkening stroke (multiply by 0.7) on a flat patch
    lit from the view tilts the faces under it to rho = <n, z> = 0.7."""
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=24, y_subdivisions=24, size=1.0, location=(0.0, 0.0, -3.0))
    patch = bpy.context.object
    scene = bpy.context.scene
    bpy.ops.object.camera_add(location=(0.0, 0.0, 2.0), rotation=(0.0, 0.0, 0.0))
    scene.camera = bpy.context.object
    scene.camera.data.type, scene.camera.data.ortho_scale = 'ORTHO', 1.25
    scene.render.resolution_x = scene.render.resolution_y = 400
    scene.render.resolution_percentage = 100
    bpy.context.view_layer.objects.active = patch
    patch.select_set(True)
    x, image = 0.03, (lambda w: 0.5 + w / 1.25)
    points = [{"name": "", "co": (image(x), image(y))} for y in np.linspace(-0.6, 0.6, 25)]
    result = bpy.ops.depict.shading_stroke(space='CAMERA', points=points, kind='SHADING', mode='MULTIPLY',
                                           value=0.7, opacity=1.0, width=40.0, softness=0.0,
                                           light_source='VIEW', glossiness=0.0)
    check(result == {'FINISHED'}, f"shading_stroke returned {result}")
    mesh = patch.data
    mesh.update()
    centers = np.empty(len(mesh.polygons) * 3)
    normals = np.empty(len(mesh.polygons) * 3)
    mesh.polygons.foreach_get("center", centers)
    mesh.polygons.foreach_get("normal", normals)
    centers, normals = centers.reshape(-1, 3), normals.reshape(-1, 3)
    under = [np.argmin(np.linalg.norm(centers[:, :2] - (x, y), axis=1)) for y in np.linspace(-0.3, 0.3, 7)]
    rho = normals[under, 2]
    check(np.all(np.abs(rho - 0.7) < 0.05), f"rho under the stroke {rho}, not 0.7")


def annotated_model(bpy, np):
    """The bundled drawing's annotations build its parts, each a mesh."""
    result = bpy.ops.depict.load_annotations(filepath=str(TEDDY_BEAR))
    check(result == {'FINISHED'}, f"load_annotations returned {result}")
    parts = [o for o in bpy.data.objects if o.get("depict_part") is not None]
    check(len(parts) >= 8, f"{len(parts)} parts built from {TEDDY_BEAR.name}")
    for obj in parts:
        co = np.empty(len(obj.data.vertices) * 3)
        obj.data.vertices.foreach_get("co", co)
        check(len(obj.data.polygons) > 50 and np.all(np.isfinite(co)), f"part {obj.name} is not a mesh")


RESTART_CHECK = """
import sys, bpy
enabled = {name!r} in bpy.context.preferences.addons
operators = hasattr(bpy.types, "DEPICT_OT_add_texture") and hasattr(bpy.types, "DEPICT_OT_shading_stroke")
print("restart:", "enabled" if enabled else "NOT enabled", "operators" if operators else "NO operators")
sys.stdout.flush()
import os
os._exit(0 if enabled and operators else 1)
"""


def restart_with_the_addon_enabled(bpy, name):
    """Save the preferences with the add-on enabled, start Blender again in
    the background with them (no --factory-startup: the add-on registers
    during start-up, before any key configuration exists), and check that
    it registered cleanly."""
    import subprocess

    bpy.context.preferences.use_preferences_save = True
    check(bpy.ops.wm.save_userpref() == {'FINISHED'}, "saving the preferences failed")
    script = RESTART_CHECK.format(name=name)
    command = [bpy.app.binary_path, "--background", "--python-exit-code", "1", "--python-expr", script]
    result = subprocess.run(command, capture_output=True, text=True, timeout=240)
    output = result.stdout + result.stderr
    check(result.returncode == 0 and "Exception in module register()" not in output
          and "Traceback" not in output,
          f"a restart with the add-on enabled failed ({result.returncode}):\n{output[-3000:]}")


def main():
    args = arguments()
    check(os.environ.get("BLENDER_USER_RESOURCES"), "run me through run_clean_profile.sh")
    profile = Path(os.environ["BLENDER_USER_RESOURCES"]).resolve()
    # Blender (the binary, already running, or the bpy module, imported
    # below) has written nothing into it yet.
    check(not any(profile.iterdir()), f"the profile {profile} is not empty")
    import bpy  # noqa: E402  (the bpy module reads BLENDER_USER_RESOURCES here)
    import addon_utils  # noqa: E402

    name = install(bpy, addon_utils, args)
    smoke(bpy, name, profile)


try:
    main()
except Exception:  # noqa: BLE001  (any failure is the verdict)
    traceback.print_exc()
    sys.stdout.flush()
    os._exit(1)
sys.stdout.flush()
os._exit(0)
