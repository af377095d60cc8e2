"""The Annotate panel offers each connection's front/back sides, and changing one rebuilds the model."""

import bpy
import numpy as np

from test_registration import draw_panel
from test_workflow import load_teddy


def part_depth(obj):
    """Mean distance toward the drawing's viewer (who looks along +y)."""
    co = np.empty(len(obj.data.vertices) * 3)
    obj.data.vertices.foreach_get("co", co)
    return -co.reshape(-1, 3)[:, 1].mean()


def test_connection_sides_in_the_panel_and_a_back_connection_moves_the_part(addon):
    scene, parts = load_teddy()
    recorder = draw_panel("DEPICT_PT_annotate")
    sides = [name for kind, name in recorder.log if kind == "prop" and name in ("first_side", "second_side")]
    connections = [a for a in scene.depict_annotate.annotations if a.kind == 'CONNECTION']
    assert len(sides) == 2 * len(connections) > 0
    # The body-arm connection (ids 1 and 4): the arm attaches on the body's back instead.
    connection = next(a for a in connections if list(a["ids"]) == [1, 4])
    arm = parts["arm"]
    front = part_depth(arm)
    connection.first_side = 'BACK'
    assert part_depth(arm) < front - 1e-3  # behind the body now
    connection.first_side = 'FRONT'
    assert abs(part_depth(arm) - front) < 1e-9
