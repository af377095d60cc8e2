# SPDX-License-Identifier: GPL-3.0-or-later
"""The texture system's one error for a report, and the native core it needs."""

from .. import native


class TextureOperationError(RuntimeError):
    """A texture operation cannot be done; the message says why, for a report."""


def require_core(core=None):
    """The native module (native.py checks its build), or TextureOperationError saying why not."""
    core = core or native.load()
    if core is None:
        raise TextureOperationError(native.problem())
    return core
