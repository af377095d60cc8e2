"""Two texture layers on a curved grid, rendered with Cycles (the image at the top of docs/texture.md).

    blender --background --factory-startup --python blender_scripts/texture_layers.py -- \
        [--output out/texture_layers.png] [--width 1280] [--height 800] [--samples 16]

Everything is made with Depict's operators, as docs/texture.md's scripting
examples do: a checker placed on a curved 64 x 64 grid, dragged and
released into a pin, held by a second pin and a glue stroke; a flower
placed over it and faded out on one side with the airbrush
(depict.blend_texture). The Depict add-on must be installed; it is enabled
here if it is not yet.
"""

import argparse
import math
import sys
from pathlib import Path

import bpy
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from annotate_drawing import enable_addon, empty_scene  # noqa: E402

FLOWER = Path(__file__).resolve().parent / "data" / "drawings" / "flower.png"


def parse_arguments():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    parser = argparse.ArgumentParser(prog="texture_layers.py", description=__doc__.splitlines()[0])
    parser.add_argument("--output", type=Path, default=Path("out") / "texture_layers.png")
    parser.add_argument("--width", type=int, default=1280)
    parser.add_argument("--height", type=int, default=800)
    parser.add_argument("--samples", type=int, default=16, help="Cycles samples per pixel")
    return parser.parse_args(argv)


def checker(path, squares=8, side=256):
    """An orange and dark grey checker PNG at ``path``."""
    ij = np.indices((side, side)) * squares // side
    light = ((ij[0] + ij[1]) % 2 == 0)[..., None]
    pixels = np.where(light, (0.95, 0.55, 0.15, 1.0), (0.1, 0.1, 0.12, 1.0)).astype(np.float32)
    image = bpy.data.images.new("checker", side, side)
    image.pixels.foreach_set(pixels.ravel())
    image.filepath_raw = str(path)
    image.file_format = 'PNG'
    image.save()
    bpy.data.images.remove(image)
    return str(path)


def curved_grid():
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=64, y_subdivisions=64, size=2.0)
    obj = bpy.context.object
    co = np.empty(3 * len(obj.data.vertices))
    obj.data.vertices.foreach_get("co", co)
    co = co.reshape(-1, 3)
    co[:, 2] = 0.3 * (co[:, 0] ** 2 + co[:, 1] ** 2)
    obj.data.vertices.foreach_set("co", co.ravel())
    obj.data.update()
    return obj


def run(operator, **properties):
    if operator(**properties) != {'FINISHED'}:
        raise SystemExit(f"texture_layers: {operator.idname_py()} did not finish")


def make_layers(obj, api, picture):
    def at(x, y):
        p = api.surface_point_near(obj, (x, y, 0.3 * (x * x + y * y)))
        return {"face": p.face, "barycentric": p.barycentric}

    def stroke(points):
        return [{"name": "", "location": (-1, -1), **at(x, y)} for x, y in points]

    ops = bpy.ops.depict
    run(ops.add_texture, filepath=picture, height=1.2, up=(0, 1, 0), **at(0.0, 0.0))
    run(ops.add_pin, **at(-0.45, -0.45))
    run(ops.glue_texture, stroke=stroke([(0.45, y) for y in np.linspace(-0.5, 0.5, 12)]), radius=0.06)
    start, end = at(0.0, 0.1), at(0.2, 0.25)
    run(ops.drag_texture, face=start["face"], barycentric=start["barycentric"],
        face_to=end["face"], barycentric_to=end["barycentric"])
    run(ops.add_texture, filepath=str(FLOWER), height=0.7, up=(0, 1, 0), **at(-0.35, 0.35))
    run(ops.blend_texture, stroke=stroke([(-0.55, y) for y in np.linspace(0.1, 0.6, 8)]), radius=0.18,
        unit='SCENE', flow=0.8)


def render(scene, obj, args):
    camera = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    scene.collection.objects.link(camera)
    camera.location = (0.0, -3.7, 3.1)
    camera.rotation_euler = (math.radians(54.0), 0.0, 0.0)
    scene.camera = camera
    sun = bpy.data.objects.new("Sun", bpy.data.lights.new("Sun", 'SUN'))
    sun.data.energy = 3.0
    sun.rotation_euler = (math.radians(35.0), math.radians(-20.0), 0.0)
    scene.collection.objects.link(sun)
    scene.world = scene.world or bpy.data.worlds.new("World")
    scene.world.color = (0.35, 0.35, 0.37)
    scene.render.engine = 'CYCLES'
    scene.cycles.samples = args.samples
    scene.cycles.device = 'CPU'
    scene.cycles.use_denoising = False
    scene.render.resolution_x, scene.render.resolution_y = args.width, args.height
    scene.render.resolution_percentage = 100
    args.output.parent.mkdir(parents=True, exist_ok=True)
    scene.render.filepath = str(args.output.resolve())
    bpy.ops.render.render(write_still=True)
    if not args.output.is_file():
        raise SystemExit(f"texture_layers: the render did not write {args.output}")


def main():
    args = parse_arguments()
    package = enable_addon()
    empty_scene()
    api = sys.modules[package + ".texture.api"]
    obj = curved_grid()
    make_layers(obj, api, checker(Path(bpy.app.tempdir) / "checker.png"))
    render(bpy.context.scene, obj, args)
    print(f"texture_layers: wrote {args.output}")


if __name__ == "__main__":
    main()
