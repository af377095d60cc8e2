# SPDX-License-Identifier: GPL-3.0-or-later
"""Finding a mesh's texture layers (properties.py stores them) and the
tokens that mark a layer's stored state as changed."""

import random


def settings(obj):
    return obj.data.depict_texture


def active_layer(obj):
    """The active texture layer of obj's mesh, or None."""
    s = settings(obj)
    if 0 <= s.active_index < len(s.layers):
        return s.layers[s.active_index]
    return None


def layer_by_uid(mesh, uid):
    for layer in mesh.depict_texture.layers:
        if layer.uid == uid:
            return layer
    return None


def new_token():
    """A fresh state_token or mask_token (never 0, the unset value)."""
    return random.getrandbits(31) or 1
