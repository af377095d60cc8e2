"""Depict's main job, headless: a bundled mesh through the add-on to a .blend and a PNG.

    blender --background --python blender_scripts/main_job.py -- --output out

Loads data/elephant.off, runs depict.analyze_mesh (native validation, cotangent
Laplacian, mixed Voronoi areas: mean curvature as point attributes), colours
the surface by the curvature attribute, and writes <output>/depict_main.blend
and <output>/depict_main.png (Cycles, CPU). The Depict add-on must be
installed (tools/main_job.sh does that); it is enabled here if it is not yet.
Later issues grow this into the drawing -> model -> detail -> texture pipeline.
"""

import argparse
import math
import sys
import time
from pathlib import Path

import addon_utils
import bpy
import numpy as np
from mathutils import Vector

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from off_format import read_off  # noqa: E402

COLOR_ATTRIBUTE = "depict_mean_curvature_color"
CURVATURE_ATTRIBUTE = "depict_mean_curvature"


def parse_arguments():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    parser = argparse.ArgumentParser(prog="main_job.py", description=__doc__.splitlines()[0])
    parser.add_argument("--output", type=Path, default=Path("out"), help="output folder (default: out)")
    parser.add_argument("--mesh", type=Path, default=HERE / "data" / "elephant.off", help="an OFF triangle mesh")
    parser.add_argument("--samples", type=int, default=24, help="Cycles samples per pixel")
    parser.add_argument("--resolution", type=int, nargs=2, default=(800, 600), metavar=("X", "Y"))
    return parser.parse_args(argv)


def ensure_addon():
    for name in ("depict", "bl_ext.user_default.depict"):
        if name in bpy.context.preferences.addons:
            return name
    errors = []
    addon_utils.enable("depict", default_set=True, handle_error=errors.append)
    if "depict" not in bpy.context.preferences.addons:
        sys.exit(f"main_job: the Depict add-on is not installed (run tools/main_job.sh): {errors}")
    return "depict"


def clear_scene():
    for collection in (bpy.data.objects, bpy.data.meshes, bpy.data.materials, bpy.data.cameras, bpy.data.lights):
        for block in list(collection):
            collection.remove(block)


def load_mesh(path):
    V, F = read_off(path)
    mesh = bpy.data.meshes.new(path.stem)
    mesh.from_pydata(V.tolist(), [], F.tolist())
    mesh.polygons.foreach_set("use_smooth", np.ones(len(mesh.polygons), dtype=bool))
    mesh.update()
    obj = bpy.data.objects.new(path.stem, mesh)
    bpy.context.scene.collection.objects.link(obj)
    bpy.context.view_layer.objects.active = obj
    obj.select_set(True)
    return obj


def curvature_material():
    material = bpy.data.materials.new("Depict mean curvature")
    material.use_nodes = True
    nodes, links = material.node_tree.nodes, material.node_tree.links
    shader = next(node for node in nodes if node.type == 'BSDF_PRINCIPLED')
    shader.inputs["Roughness"].default_value = 0.6
    attribute = nodes.new("ShaderNodeAttribute")
    attribute.attribute_name = COLOR_ATTRIBUTE
    attribute.location = (shader.location.x - 300, shader.location.y)
    links.new(attribute.outputs["Color"], shader.inputs["Base Color"])
    return material


def add_camera_and_light(obj):
    bpy.context.view_layer.update()  # matrix_world after the rotation
    corners = np.array([obj.matrix_world @ Vector(c) for c in obj.bound_box])
    center = Vector(corners.mean(axis=0))
    radius = float(np.linalg.norm(corners - np.array(center), axis=1).max())
    camera = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    bpy.context.scene.collection.objects.link(camera)
    direction = Vector((0.6, 1.0, 0.35)).normalized()  # three-quarter view of the face
    fov = camera.data.angle
    camera.location = center + direction * (radius / math.sin(fov / 2) * 1.05)
    camera.rotation_euler = (-direction).to_track_quat('-Z', 'Y').to_euler()
    bpy.context.scene.camera = camera
    sun = bpy.data.objects.new("Sun", bpy.data.lights.new("Sun", 'SUN'))
    sun.data.energy = 2.0
    sun.rotation_euler = Vector((0.2, 1.0, 0.8)).normalized().to_track_quat('Z', 'Y').to_euler()
    bpy.context.scene.collection.objects.link(sun)


def configure_render(scene, samples, resolution, png):
    scene.render.engine = 'CYCLES'
    scene.cycles.device = 'CPU'
    scene.cycles.samples = samples
    scene.cycles.use_denoising = False
    scene.render.resolution_x, scene.render.resolution_y = resolution
    scene.render.resolution_percentage = 100
    scene.render.image_settings.file_format = 'PNG'
    scene.render.filepath = str(png)
    if scene.world is None:
        scene.world = bpy.data.worlds.new("World")
    scene.world.use_nodes = True
    background = scene.world.node_tree.nodes.get("Background")
    if background is not None:
        background.inputs["Color"].default_value = (0.35, 0.36, 0.38, 1.0)
        background.inputs["Strength"].default_value = 0.6
    scene.view_settings.view_transform = 'Standard'


def main():
    args = parse_arguments()
    output = args.output.resolve()
    output.mkdir(parents=True, exist_ok=True)
    addon = ensure_addon()
    print(f"main_job: add-on '{addon}' enabled")

    clear_scene()
    obj = load_mesh(args.mesh)
    # The sample's up axis is +y; Blender's is +z.
    obj.rotation_euler = (math.pi / 2, 0.0, 0.0)

    start = time.perf_counter()
    result = bpy.ops.depict.analyze_mesh()
    if result != {'FINISHED'}:
        sys.exit(f"main_job: depict.analyze_mesh returned {result}")
    values = np.empty(len(obj.data.vertices), dtype=np.float32)
    obj.data.attributes[CURVATURE_ATTRIBUTE].data.foreach_get("value", values)
    print(
        f"main_job: mean curvature of {args.mesh.name} in {time.perf_counter() - start:.2f} s: "
        f"median {np.median(values):.3f}, 5-95% [{np.percentile(values, 5):.3f}, {np.percentile(values, 95):.3f}]"
    )

    obj.data.materials.append(curvature_material())
    add_camera_and_light(obj)
    scene = bpy.context.scene
    png = output / "depict_main.png"
    configure_render(scene, args.samples, args.resolution, png)

    blend = output / "depict_main.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend), check_existing=False)
    start = time.perf_counter()
    bpy.ops.render.render(write_still=True)
    if not png.is_file():
        sys.exit(f"main_job: render did not write {png}")
    print(f"main_job: rendered in {time.perf_counter() - start:.1f} s")
    print(f"main_job: wrote {blend}")
    print(f"main_job: wrote {png}")


main()
