# SPDX-License-Identifier: GPL-3.0-or-later
"""Context checks every Depict operator shares (poll and invoke messages)."""

NO_TEXTURE = "The mesh has no Depict texture; add one first (Depict > Texture > Add Texture)"


def mesh_problem(context, needs_texture=False):
    """Why an operator on the active mesh cannot run here, or None: it must be
    a mesh in Object Mode (and carry a Depict texture with ``needs_texture``)."""
    obj = context.active_object
    if obj is None or obj.type != 'MESH':
        return "The active object must be a mesh"
    if context.mode != 'OBJECT':
        return "Switch to Object Mode first"
    if needs_texture and len(obj.data.depict_texture.layers) == 0:
        return NO_TEXTURE
    return None


def poll_mesh(operator_class, context, needs_texture=False):
    """poll() body: True, or False with the reason as the poll message."""
    problem = mesh_problem(context, needs_texture)
    if problem:
        operator_class.poll_message_set(problem)
    return problem is None


def window_region(area):
    """The main (WINDOW) region of an area, or None."""
    return next((r for r in area.regions if r.type == 'WINDOW'), None)
