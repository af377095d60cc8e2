# SPDX-License-Identifier: GPL-3.0-or-later
"""A stroke of the list as stored in the .blend (properties.DepictShadingStroke) and back.

Every applied stroke keeps all it was solved with, so that a replay solves
the very same stroke: store() writes a StrokeParams into a list item,
params_of() reads it back. ``applied`` holds the attributes the stroke was
last solved with (JSON), restored when a re-solve of an edited stroke fails.
While the add-on itself writes stroke properties (suspended()), their update
callbacks do nothing.
"""

import json

import numpy as np

from .engine import StrokeParams

ATTRIBUTES = ("kind", "mode", "width", "softness", "opacity", "value", "flip_slope")
# Attributes whose change keeps the stroke's constraints' structure: the last
# stroke can then be re-solved with its factorization (api.resolve_last, §2.6.2).
TARGET_ONLY = ("mode", "value", "opacity", "flip_slope")
_suspended = 0  # > 0 while the add-on itself writes stroke properties


class Suspend:
    """Within it, writes to stroke properties do not re-solve (is_suspended())."""

    def __enter__(self):
        global _suspended
        _suspended += 1

    def __exit__(self, *exc):
        global _suspended
        _suspended -= 1


def is_suspended():
    return _suspended > 0


def store(item, params):
    """Write StrokeParams into a stroke item of the list."""
    with Suspend():
        for name in ATTRIBUTES:
            setattr(item, name, getattr(params, name))
        item.points.clear()
        for co in np.asarray(params.points).tolist():
            item.points.add().co = co
        item.view_matrix = np.asarray(params.view_matrix).ravel().tolist()
        item.window_matrix = np.asarray(params.window_matrix).ravel().tolist()
        item.region_size = tuple(params.region_size)
        item.object_matrix = np.asarray(params.object_matrix).ravel().tolist()
        item.light = np.asarray(params.light).tolist()
        item.glossiness = params.glossiness
        item.exponent = params.exponent
        item.roi_radius = params.roi_radius
        item.refine = params.refine
        item.refine_pixels = params.refine_pixels
        item.frozen = params.frozen
        item.frozen_group = params.frozen_group
        item.applied = attributes_json(item)


def attributes_json(item):
    return json.dumps({name: getattr(item, name) for name in ATTRIBUTES})


def applied_attributes(item):
    """The attributes the item was last solved with, or None before its first solve."""
    return json.loads(item.applied) if item.applied else None


def restore_attributes(item):
    applied = applied_attributes(item)
    if applied is None:
        return
    with Suspend():
        for name, value in applied.items():
            setattr(item, name, value)


def params_of(item):
    """StrokeParams of a stored stroke (the same numbers it was applied with)."""
    def matrix(values):
        return np.array(values[:], dtype=np.float32).astype(np.float64).reshape(4, 4)

    points = np.empty(len(item.points) * 2, dtype=np.float32)
    item.points.foreach_get("co", points)
    return StrokeParams(
        kind=item.kind, mode=item.mode, width=item.width, softness=item.softness, opacity=item.opacity,
        value=item.value, flip_slope=item.flip_slope,
        points=points.astype(np.float64).reshape(-1, 2),
        view_matrix=matrix(item.view_matrix), window_matrix=matrix(item.window_matrix),
        region_size=tuple(item.region_size), object_matrix=matrix(item.object_matrix),
        light=np.array(item.light[:], dtype=np.float32), glossiness=item.glossiness, exponent=item.exponent,
        roi_radius=item.roi_radius, refine=item.refine, refine_pixels=item.refine_pixels,
        frozen=item.frozen, frozen_group=item.frozen_group)
