"""At the sidebar's default width no label or button of the Annotate and Texture panels is clipped:
every text, measured with blf in the UI font, fits the width its row gives it; long text wraps."""

from types import SimpleNamespace

import bpy
import pytest

from test_registration import sub_panels
from test_workflow import load_teddy

# The add-on's widths (pixels at a UI scale of 1): margins around a text, an icon, a box's inner margin.
MARGINS = None


class WidthRecorder:
    """Stands in for UILayout: a tree of rows (items side by side) and columns (items stacked),
    whose leaves are the texts Blender would draw, with their icons."""

    def __init__(self, kind="column", boxed=False, split=False):
        self.kind, self.boxed, self.items = kind, boxed, []
        self.use_property_split = split  # children inherit it, as Blender's layouts do

    def _leaf(self, text, icon, fraction=1.0):
        """fraction: the part of the row's width the text gets (use_property_split gives a property's
        label the left 40% and its value, a checkbox's text included, the right 60%)."""
        self.items.append(SimpleNamespace(kind="leaf", text=text, icon=icon not in ('NONE', None),
                                          fraction=fraction))
        return SimpleNamespace()  # an operator's properties, set by the panel

    def label(self, text="", icon='NONE', **_kwargs):
        self._leaf(text, icon)

    def operator(self, idname, text=None, icon='NONE', **_kwargs):
        if text is None:
            module, name = idname.split(".")
            text = getattr(getattr(bpy.ops, module), name).get_rna_type().name
        return self._leaf(text, icon)

    def menu(self, _menu, text="", icon='NONE', **_kwargs):
        self._leaf(text, icon)

    def prop(self, data, name, text=None, icon='NONE', expand=False, **_kwargs):
        rna = data.bl_rna.properties[name]
        if self.use_property_split and not (rna.type == 'ENUM' and expand):
            label = rna.name if text is None else text
            row = self.column()  # the split's two parts: each text against its fraction of the width
            if rna.type == 'BOOLEAN':
                row._leaf(label, 'CHECKBOX', fraction=0.6)
                return
            if label:
                row._leaf(label, 'NONE', fraction=0.4)
            value = (rna.enum_items[getattr(data, name)].name if rna.type == 'ENUM'
                     else f"{getattr(data, name):.3f}" if rna.type in ('FLOAT', 'INT')
                     and not getattr(rna, "array_length", 0) else "")
            row._leaf(value, 'DOWNARROW_HLT' if rna.type == 'ENUM' else 'NONE', fraction=0.6)
            return
        if rna.type == 'ENUM' and expand:
            row = self.row()
            for item in rna.enum_items:
                row._leaf(item.name, 'NONE')
        elif rna.type == 'ENUM':  # its name beside a menu of the current item
            label = rna.name if text is None else text
            row = self.row() if label else self
            if label:
                row._leaf(label, 'NONE')
            row._leaf(rna.enum_items[getattr(data, name)].name, 'DOWNARROW_HLT')
        elif rna.type == 'BOOLEAN':
            self._leaf(rna.name if text is None else text, 'CHECKBOX')
        elif rna.type in ('FLOAT', 'INT') and not getattr(rna, "array_length", 0):
            label = rna.name if text is None else text
            self._leaf(f"{label}: {getattr(data, name):.3f}" if label else "", icon)
        else:
            self._leaf(rna.name if text is None else text, icon)

    def _child(self, kind, boxed=False):
        child = WidthRecorder(kind, boxed, self.use_property_split)
        self.items.append(child)
        return child

    def row(self, **_kwargs):
        return self._child("row")

    def column(self, **_kwargs):
        return self._child("column")

    def box(self):
        return self._child("column", boxed=True)

    def template_list(self, *_args, **_kwargs):
        self.items.append(SimpleNamespace(kind="list"))

    def __getattr__(self, name):
        # separator, split-free helpers and attributes the panels set (enabled, alert, ...).
        return lambda *_args, **_kwargs: None

    def texts(self):
        for item in self.items:
            if isinstance(item, WidthRecorder):
                yield from item.texts()
            elif item.kind == "leaf":
                yield item.text


def natural_width(item):
    """Pixels an item needs to show its text whole (lists stretch: they need none)."""
    if isinstance(item, WidthRecorder):
        widths = [natural_width(child) for child in item.items]
        if not widths:
            return 0
        return (sum(widths) if item.kind == "row" else max(widths)) + (MARGINS.BOX_MARGIN if item.boxed else 0)
    if item.kind == "list":
        return 0
    return (_text_width(item.text) + (MARGINS.TEXT_PADDING if item.text else 0)
            + (MARGINS.ICON_WIDTH if item.icon else 0)) / item.fraction


def _text_width(text):
    """Width of text in Blender's UI font (11 points) at a UI scale of 1."""
    import blf
    blf.size(0, 11)
    return blf.dimensions(0, text)[0]


def clipped(layout, width):
    """Texts of rows wider than the width they get: rows share theirs among their items in
    proportion to what each needs (as Blender's layout does when space is short)."""
    found = []
    inner = width - (MARGINS.BOX_MARGIN if layout.boxed else 0)
    needs = [natural_width(item) for item in layout.items]
    if layout.kind == "row" and sum(needs) > inner:
        found.append(" | ".join(t for item in layout.items for t in (
            item.texts() if isinstance(item, WidthRecorder) else [getattr(item, "text", "")])))
        return found
    for item, need in zip(layout.items, needs):
        share = inner * need / sum(needs) if layout.kind == "row" and sum(needs) else inner
        if isinstance(item, WidthRecorder):
            found += clipped(item, share)
        elif item.kind == "leaf" and need > share:
            found.append(item.text)
    return found


class Context:
    """bpy.context with a sidebar region of the given width (Blender's default: 220 pixels at a UI scale of 1)."""

    def __init__(self, width):
        self.region = SimpleNamespace(width=width)

    def __getattr__(self, name):
        return getattr(bpy.context, name)


@pytest.fixture
def interface(addon):
    import importlib
    global MARGINS
    MARGINS = importlib.import_module(addon.__name__ + ".utils.ui")
    return MARGINS


def check_panel(interface, name, width=220):
    recorder = WidthRecorder()
    context = Context(width)
    # Each panel draws into a layout of its own (use_property_split is per panel).
    for panel in [getattr(bpy.types, name)] + sub_panels(name):
        panel.draw(SimpleNamespace(layout=recorder.column()), context)
    texts = list(recorder.texts())
    assert texts, name
    return clipped(recorder, width - interface.PANEL_MARGIN), texts


def test_annotate_panel_has_no_clipped_text_at_the_default_width(interface):
    scene, _parts = load_teddy()
    s = scene.depict_annotate
    s.status = "Built 6 parts from 9 primitives and 8 annotations in the drawing's frame"
    # A same-scale annotation draws a row per cross-section (its primitive, its t, remove).
    refs = [{"name": "", "primitive": 4, "t": t} for t in (0.0, 1.0)]
    assert bpy.ops.depict.add_annotation(kind='SAME_SCALE', refs=refs) == {'FINISHED'}
    cylinder = next(i for i, p in enumerate(s.primitives) if p.kind == 'CYLINDER')
    for active in (cylinder, 0):
        s.active_primitive = active
        found, texts = check_panel(interface, "DEPICT_PT_annotate")
        assert not found, found
    assert "Same Tilt" in texts and "t = 1.00" in texts and any(text.startswith("teddy") for text in texts)
    # The check sees a clipped row: five annotation buttons side by side do not fit.
    row = WidthRecorder("row")
    for label in ("Mirror", "Align", "Length", "Same Tilt", "Same Scale"):
        row.operator("depict.annotate_selected", text=label)
    assert clipped(row, 220 - interface.PANEL_MARGIN)
    # The sub-panel headers fit, too (their fold arrow takes an icon's width).
    for panel in sub_panels("DEPICT_PT_annotate") + sub_panels("DEPICT_PT_texture"):
        assert _text_width(panel.bl_label) + interface.ICON_WIDTH <= 220 - interface.PANEL_MARGIN, panel.bl_label


def test_texture_panel_has_no_clipped_text_at_the_default_width(interface, tmp_path):
    from test_texture_support import write_image
    picture = write_image(tmp_path / "picture.png", 64, 32)
    from test_texture_layers import add
    from test_texture_support import curved_grid
    obj = curved_grid(8)
    found, texts = check_panel(interface, "DEPICT_PT_texture")
    assert not found and any("Add Texture" in t for t in texts), found  # the empty panel's message wraps
    add(obj, picture)
    obj.data.depict_texture.layers[0].uv_map = "A rather long UV map name from an imported scan"
    found, texts = check_panel(interface, "DEPICT_PT_texture")
    assert not found, found
    assert "Radius Widget" not in texts and "Use Radius" in texts


def test_long_text_wraps_to_the_sidebar_width_at_any_width(interface):
    text = ("Drag features into place and release to pin them; glue protects areas; Make Plastic keeps a "
            "deformation without its pins.")
    counts = []
    for width in (160, 220, 400, 2000):
        context = Context(width)
        layout = WidthRecorder()
        interface.draw_wrapped(layout, context, text, icon='INFO')
        lines = list(layout.texts())
        assert " ".join(lines) == text  # nothing lost, words whole
        available = interface.label_width(context)
        assert all(_text_width(line) <= available for line in lines), (width, lines)
        # Greedy: each line is as full as the width allows (its next word would not fit).
        assert all(_text_width(a + " " + b.split()[0]) > available for a, b in zip(lines, lines[1:]))
        counts.append(len(lines))
    assert counts == sorted(counts, reverse=True) and counts[0] > counts[2] and counts[-1] == 1


def test_shading_panel_has_no_clipped_text_at_the_default_width(interface):
    from test_shading_stroke import flat_patch, vertical_stroke
    obj = flat_patch()
    settings = bpy.context.scene.depict_shading
    assert vertical_stroke(width=30.0) == {'FINISHED'}  # the Strokes list shows it and its result
    obj.depict_shading.message = ("Stroke 1 no longer applies: The mesh is too coarse for this stroke: edges under "
                                  "its boundary are 22.9 pixels long for a 16.0 pixel wide stroke.")
    for source in ('VIEW', 'SUN', 'DIRECTION'):
        settings.light_source = source
        for kind in ('SHADING', 'SILHOUETTE'):
            settings.kind = kind
            found, texts = check_panel(interface, "DEPICT_PT_shading")
            assert not found, (source, kind, found)
    assert any("Shading Edit" in t for t in texts) and any("coarse" in t for t in texts)
    for panel in sub_panels("DEPICT_PT_shading"):
        assert _text_width(panel.bl_label) + interface.ICON_WIDTH <= 220 - interface.PANEL_MARGIN, panel.bl_label
