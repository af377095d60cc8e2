# SPDX-License-Identifier: GPL-3.0-or-later
"""The engine.Session kept from one stroke to the next, in memory only.

For the object stroked last (as_pointer): (mesh fingerprint after its last
stroke, the engine.Session that applied it, with its factorization). One
entry at most, to bound memory. It serves two things while the object's
stored fingerprint and its mesh still match it: re-solving the last stroke
(api.resolve_last), and the next stroke (session_for), which loads the mesh
into it instead of opening a new session. Any mismatch (undo, redo, reload,
an edit by another tool, another object or mesh) drops it.

A tool stroke's live-preview session is handed on to the registered
depict.shading_stroke that applies the stroke (hand_to_next_stroke), and
taken by the next stroke applied to that object only (take_handed).
"""

from . import engine

_last_session = {}
_handed = None  # (object pointer, session) or None


def hand_to_next_stroke(obj, session):
    """Let the next stroke applied to obj use ``session`` (one of session_for's, that applied nothing)."""
    global _handed
    _handed = (obj.as_pointer(), session) if session is not None else None


def take_handed(obj):
    """The session handed on for obj's next stroke, or None; any handed session is dropped."""
    global _handed
    handed, _handed = _handed, None
    return handed[1] if handed is not None and handed[0] == obj.as_pointer() else None


def remember(obj, session):
    """Keep ``session`` as the one of obj's last stroke (its mesh fingerprint as stored now)."""
    _last_session.clear()
    if session is not None:
        _last_session[obj.as_pointer()] = (obj.depict_shading.result_hash, session)


def forget(obj):
    _last_session.pop(obj.as_pointer(), None)


def forget_sessions():
    _last_session.clear()


def kept_session(obj, fingerprint=None):
    """The session kept from obj's last stroke if obj's mesh is still what it left, else None.

    fingerprint: engine.mesh_hash(obj.data) if the caller has it (else computed
    here, only when there is a kept session to check)."""
    cached = _last_session.get(obj.as_pointer())
    if cached is None or not cached[0]:
        return None
    kept_hash, session = cached
    if kept_hash != obj.depict_shading.result_hash or session.mesh_pointer != obj.data.as_pointer():
        return None
    if kept_hash != (engine.mesh_hash(obj.data) if fingerprint is None else fingerprint):
        return None
    return session


def group_index(obj, name):
    group = obj.vertex_groups.get(name) if name else None
    return None if group is None else group.index


def session_for(core, obj, params, fingerprint=None):
    """An engine.Session on obj's mesh as it is now, for a new stroke with params.

    The session of obj's last stroke, loaded with the mesh again (cheap), when
    the mesh is still what that stroke left; a new one otherwise. The session
    leaves the cache (its editor no longer holds the last stroke) until
    api.apply_and_record or keep_session gives it back. fingerprint:
    engine.mesh_hash(obj.data) if the caller has it. Raises ShadingFailure.
    """
    fingerprint = engine.mesh_hash(obj.data) if fingerprint is None else fingerprint
    session = kept_session(obj, fingerprint)
    forget(obj)
    gi = group_index(obj, params.frozen_group)
    if session is None:
        session = engine.Session(core, obj.data, params, gi)
    else:
        session.load(obj.data, params, gi)
    session.fingerprint = fingerprint
    return session


def keep_session(obj, session):
    """Give back a session of session_for that applied no stroke (a cancelled or failed one)."""
    if session is not None and session.fingerprint == obj.depict_shading.result_hash:
        remember(obj, session)
