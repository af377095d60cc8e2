# SPDX-License-Identifier: GPL-3.0-or-later
"""The cache of live sessions, one per (mesh, layer): get_session() returns
the cached LiveSession while the layer's stored state, the mesh's topology
and its positions are what it was built from, and rebuilds it otherwise
(undo, redo, save-and-reopen, edits outside Depict)."""

from . import geometry, images, layers
from .errors import TextureOperationError, require_core
from .live import LiveSession

_sessions = {}  # (mesh pointer, layer uid) -> LiveSession


def get_session(obj, layer=None, core=None):
    """The live session of ``layer`` (default: the active one) of obj's mesh,
    rebuilt from the stored state if it is missing or stale."""
    core = require_core(core)
    layer = layer or layers.active_layer(obj)
    if layer is None:
        raise TextureOperationError(f"'{obj.name}' has no Depict texture")
    geo = geometry.mesh_geometry(core, obj)
    key = (obj.data.as_pointer(), layer.uid)
    session = _sessions.get(key)
    if session is None or session.token != layer.state_token or session.geometry is not geo:
        session = LiveSession.from_layer(core, geo, obj, layer)
        _sessions[key] = session
    session.obj = obj
    if session.mask_token != layer.mask_token or (layer.mask is not None
                                                  and not images.is_current(layer.mask, layer.mask_token)):
        if layer.mask is not None:
            images.forget_buffer(layer.mask, layer.mask_token)
        session.forget_mask_edits(layer.mask_token)
    return session


def cached_session(obj):
    """The active layer's session if one is cached and its stored state has not
    changed since, else get_session(obj). For what runs on every redraw (the
    tools' overlay): it skips get_session's check of the mesh's triangles and
    positions, which the tools and operators make before every edit."""
    layer = layers.active_layer(obj)
    if layer is not None:
        session = _sessions.get((obj.data.as_pointer(), layer.uid))
        if session is not None and session.token == layer.state_token:
            return session
    return get_session(obj)


def keep_session(session):
    """Cache a session just built for a new layer."""
    _sessions[(session.obj.data.as_pointer(), session.uid)] = session


def drop_session(obj, layer):
    _sessions.pop((obj.data.as_pointer(), layer.uid), None)


def clear_caches():
    """Forget every cached session and mesh array (after loading a file)."""
    _sessions.clear()
    geometry.forget_all()
    images.forget_all()
