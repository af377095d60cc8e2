# SPDX-License-Identifier: GPL-3.0-or-later
"""The touch system's modal tool: touch_texture (depict.touch_texture, the multi-touch session)."""

from . import touch_texture

classes = (*touch_texture.classes,)
