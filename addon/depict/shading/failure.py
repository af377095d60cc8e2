# SPDX-License-Identifier: GPL-3.0-or-later
"""ShadingFailure: a stroke that cannot be applied, raised by every shading module."""


class ShadingFailure(Exception):
    """A stroke that cannot be applied; str() is the message for the user, kind its native
    StrokeError kind ("mesh", "topology", ... for the add-on's own checks)."""

    def __init__(self, message, kind="invalid"):
        super().__init__(message)
        self.kind = kind
        self.inward = None  # the mesh's inside-out warning (engine.Session.inward), when its session found one
