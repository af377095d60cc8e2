"""annotate/schema.py: the JSON format of an annotated drawing, without Blender."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

import depict_native

from conftest import load

schema = load("annotate/schema.py")
an = depict_native.annotate

SAMPLE = Path(__file__).resolve().parents[2] / "blender_scripts" / "data" / "drawings" / "teddy_bear.json"
DRAWING = {"image": "d.png", "width": 400, "height": 200, "pixel_size": 0.01}


def canonical_model():
    return {
        "format": "depict-annotations", "version": 1, "drawing": dict(DRAWING),
        "primitives": [
            {"id": 4, "name": "body", "type": "ellipsoid", "center": [0.1, -0.2], "major": 0.7, "minor": 0.4,
             "angle": 0.3, "tilt": -0.2, "depth": 0.0, "sheet": "long_axis"},
            {"id": 9, "name": "arm", "type": "cylinder",
             "spine": [[-0.5, 0.1], [-0.3, 0.15000000000000002], [-0.1, 0.1]],
             "scale_handles": [{"t": 0.0, "scale": 0.1}, {"t": 1.0, "scale": 0.07}],
             "tilt_handles": [{"t": 0.0, "angle": 0.25}, {"t": 1.0, "angle": 0.0}],
             "director_handles": [{"t": 0.5, "angle": 0.0}],
             "sections": [{"t": 0.5, "shape": "ellipse"}, {"t": 1.0, "points": [[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0]]}],
             "cap_start": 1.0, "cap_end": 0.5, "depth": 0.01},
        ],
        "annotations": [
            {"type": "connection", "first": 4, "second": 9, "curve": [[-0.2, 0.1]], "first_side": "front",
             "second_side": "back"},
            {"type": "mirror", "sheet_owner": 4, "primitive": 9, "with_attached": False},
            {"type": "alignment", "sheet_owner": 4, "primitives": [9]},
            {"type": "same_length", "primitives": [4, 9]},
            {"type": "same_tilt", "sections": [{"primitive": 9, "t": 0.0}, {"primitive": 9, "t": 1.0}]},
            {"type": "same_scale", "sections": [{"primitive": 9, "t": 0.0}, {"primitive": 4, "t": 0.0}]},
        ],
    }


def test_canonical_form_round_trips_exactly():
    model = canonical_model()
    assert schema.canonical(model) == model
    text = schema.dumps(model)
    assert json.loads(text) == model
    assert schema.loads(text) == model
    assert schema.dumps(schema.loads(text)) == text
    # number lists stay on one line
    assert '"curve": [[-0.2, 0.1]]' in text


def test_floats_keep_every_bit():
    model = canonical_model()
    x = 0.1 + 0.2  # 0.30000000000000004
    model["primitives"][0]["major"] = x
    assert schema.loads(schema.dumps(model))["primitives"][0]["major"] == x


def test_pixel_units_become_world_units():
    data = {"units": "pixels", "drawing": dict(DRAWING),
            "primitives": [{"id": 1, "type": "ellipsoid", "center": [300, 50], "major": 40, "minor": 20,
                            "angle": 30, "depth": 10}],
            "annotations": [{"type": "connection", "first": 1, "second": 1, "curve": [[0, 200]]}]}
    data["primitives"][0]["angle"] = math.radians(30)
    model = schema.canonical(data)
    e = model["primitives"][0]
    # native view.h: x = (px - w/2) s, y = (h/2 - py) s
    assert e["center"] == pytest.approx([1.0, 0.5])
    assert e["major"] == pytest.approx(0.4) and e["minor"] == pytest.approx(0.2) and e["depth"] == pytest.approx(0.1)
    assert e["angle"] == pytest.approx(-math.radians(30))  # y flips
    assert model["annotations"][0]["curve"] == [[-2.0, -1.0]]
    view = an.View(width=400.0, height=200.0, pixel_size=0.01)
    np.testing.assert_allclose(an.image_to_world(view, np.array([[300.0, 50.0]]))[0], e["center"])


def test_stroke_goes_through_the_native_defaults():
    stroke = [[50, 100], [200, 90], [350, 100]]
    data = {"units": "pixels", "drawing": dict(DRAWING),
            "primitives": [{"id": 1, "type": "cylinder", "stroke": stroke}]}
    cyl = schema.canonical(data, an)["primitives"][0]
    view = an.View(width=400.0, height=200.0, pixel_size=0.01)
    spec = an.cylinder_from_stroke(np.array(stroke, dtype=np.float64), view)
    np.testing.assert_allclose(cyl["spine"], spec.spine, atol=1e-12)
    assert [h["scale"] for h in cyl["scale_handles"]] == pytest.approx([0.2, 0.2])  # 5% of 4 world units
    with pytest.raises(schema.SchemaError, match="needs the native core"):
        schema.canonical(data)


def test_errors_name_the_place():
    def bad(mutate, match):
        model = canonical_model()
        mutate(model)
        with pytest.raises(schema.SchemaError, match=match):
            schema.canonical(model)

    bad(lambda m: m["primitives"][1].update(id=4), r"primitives\[1\]\.id: id 4 is used by two")
    bad(lambda m: m["primitives"][0].update(type="cone"), r"primitives\[0\]\.type")
    bad(lambda m: m["primitives"][1].update(spine=[[0, 0], [1, "x"], [2, 2]]), r"primitives\[1\]\.spine\[1\]")
    bad(lambda m: m["annotations"][0].update(first_side="left"), r"annotations\[0\]\.first_side")
    bad(lambda m: m["annotations"][3].update(primitives=[4]), r"annotations\[3\]\.primitives")
    bad(lambda m: m["drawing"].update(pixel_size=0), r"drawing")
    bad(lambda m: m["primitives"][0].update(sheet="sideways"), r"primitives\[0\]\.sheet: expected one of")
    bad(lambda m: m["annotations"][1].update(with_attached="no"), r"annotations\[1\]\.with_attached")
    bad(lambda m: m.update(version=2), r"version")
    with pytest.raises(schema.SchemaError, match="not valid JSON"):
        schema.loads("{")


def test_handles_are_stored_in_t_order():
    model = canonical_model()
    model["primitives"][1]["scale_handles"] = [{"t": 1.0, "scale": 0.1}, {"t": 0.0, "scale": 0.2},
                                               {"t": 0.5, "scale": 0.3}]
    handles = schema.canonical(model)["primitives"][1]["scale_handles"]
    assert handles == [{"t": 0.0, "scale": 0.2}, {"t": 0.5, "scale": 0.3}, {"t": 1.0, "scale": 0.1}]


def test_missing_references_are_reported_per_annotation():
    model = canonical_model()
    model["primitives"] = model["primitives"][:1]  # primitive 9 deleted
    problems = schema.missing_references(model)
    assert sorted(problems) == [0, 1, 2, 3, 4, 5]
    assert problems[3] == "same-length annotation refers to deleted primitive 9"
    native = schema.to_native(an, model, skip=problems)
    an.validate_model(native)
    with pytest.raises(an.AnnotateError) as error:
        an.validate_model(schema.to_native(an, model))
    assert error.value.kind == "missing_primitive"


def test_native_model_matches_the_dict():
    model = canonical_model()
    native = schema.to_native(an, model)
    e, c = native.primitives
    assert e.id == 4 and e.kind == an.PrimitiveKind.ELLIPSOID and e.ellipsoid.ellipse.angle == 0.3
    assert c.cylinder.spine.tolist() == model["primitives"][1]["spine"]
    assert [h.scale for h in c.cylinder.scale_handles] == [0.1, 0.07]
    assert len(c.cylinder.sections) == 2
    ann = native.annotations
    assert ann.connections[0].second_side == an.FaceSide.BACK
    assert (len(ann.mirrors), len(ann.alignments), len(ann.same_length), len(ann.same_tilt),
            len(ann.same_scale)) == (1, 1, 1, 1, 1)


def test_sample_annotation_file_builds():
    model = schema.loads(SAMPLE.read_text(), an)
    assert schema.missing_references(model) == {}
    result = an.build_model(schema.to_native(an, model))
    copies = sum(1 for p in result.parts if p.mirror >= 0)
    assert len(result.parts) == len(model["primitives"]) + copies == 20  # the foot's mirror copies its pad and toes
    assert schema.loads(schema.dumps(model)) == model


def test_out_of_range_numbers_are_refused_where_they_are():
    def bad(mutate, match):
        model = canonical_model()
        mutate(model)
        with pytest.raises(schema.SchemaError, match=match):
            schema.loads(json.dumps(model), an)

    largest = schema.LARGEST_INTEGER
    bad(lambda m: m["primitives"][1].update(id=2 ** 70), rf"primitives\[1\]\.id: {2 ** 70} is out of range")
    bad(lambda m: m["primitives"][1].update(id=-(largest + 1)), r"primitives\[1\]\.id: .* out of range")
    bad(lambda m: m["annotations"][3].update(primitives=[4, 2 ** 31]), r"annotations\[3\]\.primitives\[1\]")
    bad(lambda m: m["drawing"].update(width=2 ** 64), r"drawing\.width")
    bad(lambda m: m["primitives"][0].update(major=10 ** 400), r"primitives\[0\]\.major: .*401 digits")
    bad(lambda m: m["primitives"][0].update(major=2e6), r"primitives\[0\]\.major: 2e\+06 is out of range")
    model = canonical_model()
    model["primitives"][1]["id"] = largest  # the bounds themselves are in range
    model["primitives"][0]["major"] = schema.LARGEST_NUMBER
    assert schema.canonical(model)["primitives"][1]["id"] == largest


def test_deep_nesting_and_huge_integers_are_not_valid_json():
    text = json.dumps(canonical_model()).replace('"name": "arm"', '"name": ' + "[" * 100000 + "]" * 100000)
    with pytest.raises(schema.SchemaError, match="nested too deeply"):
        schema.loads(text, an)
    text = json.dumps(canonical_model()).replace('"id": 9', '"id": ' + "9" * 5000)
    with pytest.raises(schema.SchemaError, match="not valid JSON"):
        schema.loads(text, an)


def test_check_primitive_names_a_non_finite_field():
    ellipsoid, cylinder = canonical_model()["primitives"]
    schema.check_primitive(ellipsoid)
    schema.check_primitive(cylinder)
    for key, value in (("major", math.nan), ("minor", math.inf), ("center", [0.0, math.nan])):
        with pytest.raises(schema.SchemaError, match=rf"body\.{key}"):
            schema.check_primitive(dict(ellipsoid, **{key: value}))
    with pytest.raises(schema.SchemaError, match=r"arm\.scale_handles\[1\]\.scale"):
        schema.check_primitive(dict(cylinder, scale_handles=[{"t": 0.0, "scale": 0.1}, {"t": 1.0, "scale": math.nan}]))


def test_a_stroke_asks_for_at_most_so_many_spine_samples():
    data = {"units": "pixels", "drawing": dict(DRAWING),
            "primitives": [{"id": 1, "type": "cylinder", "stroke": [[50, 100], [350, 100]], "samples": 2 ** 30}]}
    with pytest.raises(schema.SchemaError, match=r"primitives\[0\]\.samples: 1073741824 is more than the 10000"):
        schema.canonical(data, an)
    data["primitives"][0]["samples"] = schema.MOST_SPINE_SAMPLES
    assert len(schema.canonical(data, an)["primitives"][0]["spine"]) == schema.MOST_SPINE_SAMPLES
