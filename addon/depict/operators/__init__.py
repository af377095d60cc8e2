# SPDX-License-Identifier: GPL-3.0-or-later
"""Depict's operators, one module per operator.

To add one: create operators/<name>.py with its class, import the module
here and append the class to ``classes`` (the add-on registers them in this
order and unregisters them in reverse).
"""

from ..annotate import api as annotate
from ..utils import redo
from . import analyze_mesh, export_model

classes = (
    analyze_mesh.DEPICT_OT_analyze_mesh,
    export_model.DEPICT_OT_export_model,
    redo.file_browser_twin(export_model.DEPICT_OT_export_model),
)


def draw_panel(layout, context):
    """The workflow's last step, under the Texture panel: the whole model out."""
    if annotate.part_objects(context.scene):
        layout.separator()
        layout.operator("depict.export_model", icon='EXPORT')
