# SPDX-License-Identifier: GPL-3.0-or-later
"""User-facing messages for the native core's AnnotateError kinds (no bpy)."""

_LEADS = {
    "stroke_too_short": "Stroke too short: draw a longer stroke.",
    "self_intersecting_spine": "The spine crosses itself: draw it without loops or crossings.",
    "degenerate_ellipse": "No ellipse fits this stroke: draw a closed, rounded loop.",
    "not_star_shaped": "The cross-section must be star-shaped about its centre.",
    "last_handle": "Each primitive keeps at least one handle of each type.",
    "duplicate_primitive_id": "Two primitives share an id.",
    "missing_primitive": "An annotation refers to a primitive that does not exist.",
    "cyclic_connections": "Connections may not form a cycle: this one would close a loop in the connection graph.",
    "connection_outside_overlap": "The connection curve does not lie over both primitives.",
}


def explain(error):
    """One line for a ValueError from the core: a plain lead for known kinds, then the core's detail."""
    kind = getattr(error, "kind", None)
    lead = _LEADS.get(kind)
    detail = str(error)
    return f"{lead} ({detail})" if lead else detail
