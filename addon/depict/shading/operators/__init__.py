# SPDX-License-Identifier: GPL-3.0-or-later
"""The shading system's operators (thesis ch. 2), one module per group; each is a thin
shell over shading.api.

  stroke       depict.shading_stroke: a stroke from its points (scripts, the toolbar tool)
  stroke_list  flip the active stroke's slope, delete it, clear the list
  second_view  depict.shading_second_view
"""

from . import second_view, stroke, stroke_list

classes = (
    *stroke.classes,
    *stroke_list.classes,
    *second_view.classes,
)
