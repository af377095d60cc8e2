"""Annotations that explain themselves: what a mirror makes and when it will surprise, a refused connection
naming its parts and marking where they overlap (annotate/api.py)."""

from types import SimpleNamespace

import bpy
import numpy as np

from test_annotate_model import annotate, ellipse_stroke, line_stroke, model_module, points_arg, refs_arg, settings

OK = {'FINISHED'}


class Reports(SimpleNamespace):
    """An operator stand-in that keeps its reports."""

    def __init__(self):
        super().__init__(log=[])

    def report(self, kinds, message):
        self.log.append((next(iter(kinds)), message))

    def of(self, kind):
        return [m for k, m in self.log if k == kind]


def add(addon, d):
    op = Reports()
    status = addon.annotate.api.add_annotation(op, bpy.context, annotate(addon), d)
    return status, op


def head_and_eye():
    assert bpy.ops.depict.add_ellipsoid(points=points_arg(ellipse_stroke((500, 400), 80, 140)), name="head") == OK
    # Beside the centre and a little above it: the offset is nearly parallel to the head's default sheet.
    assert bpy.ops.depict.add_ellipsoid(points=points_arg(ellipse_stroke((440, 390), 14, 12)), name="eye") == OK
    assert bpy.ops.depict.add_annotation(kind='CONNECTION', refs=refs_arg([1, 2]), curve=points_arg([(440, 390)]),
                                         second_side='BACK') == OK


def test_a_mirror_across_a_sheet_parallel_to_the_offset_warns(addon):
    head_and_eye()
    status, op = add(addon, {"type": "mirror", "sheet_owner": 1, "primitive": 2, "with_attached": True})
    assert status == OK
    assert op.of('INFO') == ["Mirror of 'eye': 1 new part(s)"]
    warning, = op.of('WARNING')
    assert "'eye'" in warning and "'head'" in warning and "Through Long Axis" in warning
    model = model_module(addon)
    # The tall head's sheet is perpendicular to its long (vertical) axis: the copy lands 20 px below the eye.
    copy = next(o for o in settings().collection.objects if o.get("depict_mirror") == 0)
    eye = next(o for o in settings().collection.objects if o.get("depict_part") == "2:-1")

    def centre(obj):
        co = np.empty(len(obj.data.vertices) * 3)
        obj.data.vertices.foreach_get("co", co)
        return model.world_to_pixels(bpy.context.scene, co.reshape(-1, 3).mean(axis=0))[0]

    assert abs(centre(copy)[0] - centre(eye)[0]) < 1.0 and abs(centre(copy)[1] - centre(eye)[1] - 20) < 2.0
    # Through its long axis, the head mirrors left to right and nothing warns.
    assert bpy.ops.depict.remove_annotation(index=1) == OK
    settings().primitives[0].sheet = 'LONG_AXIS'
    status, op = add(addon, {"type": "mirror", "sheet_owner": 1, "primitive": 2, "with_attached": True})
    assert status == OK and op.of('WARNING') == []
    copy = next(o for o in settings().collection.objects if o.get("depict_mirror") == 0)
    assert abs(centre(copy)[0] - (1000 - centre(eye)[0])) < 1.0 and abs(centre(copy)[1] - centre(eye)[1]) < 1.0


def test_a_mirror_copies_its_chain_or_the_one_part(addon):
    assert bpy.ops.depict.add_ellipsoid(points=points_arg(ellipse_stroke((500, 500), 150, 200)), name="body") == OK
    assert bpy.ops.depict.add_cylinder(points=points_arg(line_stroke((400, 450), (220, 600))), name="arm") == OK
    assert bpy.ops.depict.add_cylinder(points=points_arg(line_stroke((225, 595), (150, 700))), name="hand") == OK
    for ids, at in (([1, 2], (390, 460)), ([2, 3], (222, 598))):
        assert bpy.ops.depict.add_annotation(kind='CONNECTION', refs=refs_arg(ids), curve=points_arg([at])) == OK
    settings().primitives[0].sheet = 'LONG_AXIS'
    status, op = add(addon, {"type": "mirror", "sheet_owner": 1, "primitive": 2, "with_attached": True})
    assert status == OK and op.of('INFO') == ["Mirror of 'arm': 2 new part(s) (with the attached 'hand')"]
    assert bpy.ops.depict.remove_annotation(index=2) == OK
    status, op = add(addon, {"type": "mirror", "sheet_owner": 1, "primitive": 2, "with_attached": False})
    assert status == OK and op.of('INFO') == ["Mirror of 'arm': 1 new part(s)"]
    assert sorted(o["depict_part"] for o in settings().collection.objects if o["depict_mirror"] >= 0) == ["2:0"]


def test_a_connection_off_the_overlap_names_the_parts_and_marks_the_overlap(addon):
    assert bpy.ops.depict.add_ellipsoid(points=points_arg(ellipse_stroke((400, 500), 120, 80)), name="body") == OK
    assert bpy.ops.depict.add_ellipsoid(points=points_arg(ellipse_stroke((600, 500), 120, 80)), name="beak") == OK
    before = model_module(addon).read(bpy.context.scene)
    status, op = add(addon, {"type": "connection", "first": 1, "second": 2, "curve": [[-0.3, 0.0]],
                             "first_side": "front", "second_side": "front"})  # over the body only
    assert status == {'CANCELLED'}
    error, = op.of('ERROR')
    assert "'body' (1)" in error and "'beak' (2)" in error and "1 over 'body' (1); 0 over 'beak' (2)" in error
    assert "pixel (" in error  # where their overlap is nearest (around x = 500 px)
    assert model_module(addon).read(bpy.context.scene) == before
    s = settings()
    near = np.array(s["_failed_near"])
    assert abs(model_module(addon).drawing_to_pixels(bpy.context.scene, near)[0][0] - 500) < 25
    lines, tris = addon.annotate.tools.overlay.failed_connection(s, 0.01)
    assert len(tris) == 2 * 6  # a square on the curve's point and one on the overlap's
    # Over both: accepted, and the marks go.
    status, op = add(addon, {"type": "connection", "first": 1, "second": 2, "curve": [[0.0, 0.0]],
                             "first_side": "front", "second_side": "front"})
    assert status == OK and list(s["_failed_curve"]) == []


def test_a_new_cylinders_radius_fits_the_drawing_and_scale_takes_the_operators_units(addon):
    s = settings()
    image = bpy.data.images.new("bar", 200, 100, alpha=True)
    pixels = np.zeros((100, 200, 4), dtype=np.float32)
    pixels[40:60, 20:180] = 1.0  # an opaque bar 20 px thick (rows from the bottom; it is centred)
    image.pixels.foreach_set(pixels.ravel())
    s.image, s.width, s.height = image, 200, 100
    h = model_module(addon).double(s, "pixel_size")
    assert bpy.ops.depict.add_cylinder(points=points_arg(line_stroke((30, 50), (170, 50)))) == OK
    radii = [handle["scale"] for handle in model_module(addon).primitive_dict(s.primitives[-1])["scale_handles"]]
    assert np.allclose(radii, 10.0 * h, rtol=0.06)  # half the bar's width, not 5% of the drawing
    assert bpy.ops.depict.add_cylinder(points=points_arg(line_stroke((30, 90), (90, 90)))) == OK  # off the bar
    radii = [handle["scale"] for handle in model_module(addon).primitive_dict(s.primitives[-1])["scale_handles"]]
    assert np.allclose(radii, 0.1 * 60 * h, rtol=0.05)  # a tenth of the stroke (under 5% of the drawing)
    assert bpy.ops.depict.add_cylinder(points=points_arg(line_stroke((30, 20), (170, 20))), scale=7.0) == OK
    radii = [handle["scale"] for handle in model_module(addon).primitive_dict(s.primitives[-1])["scale_handles"]]
    assert np.allclose(radii, 7.0 * h)  # pixels, as the points are
