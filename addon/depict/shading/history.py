# SPDX-License-Identifier: GPL-3.0-or-later
"""The stroke list (thesis ch. 2 §2.4: "an applied stroke can be modified
after application").

The first stroke on an object keeps a copy of its mesh as the base
(``Object.depict_shading.base_mesh``, a hidden mesh datablock with a fake
user, saved in the .blend). Every applied stroke is stored with all it needs
(properties.DepictShadingStroke). Editing a stored stroke's attribute, its
slope flip, or deleting it replays the list on a copy of the base and, when
every stroke still applies, copies the result into the object's mesh at
once; otherwise the mesh and the list stay as they were and the problem is
shown in the panel.

A fingerprint of the mesh after the last stroke guards against losing
other edits: if the mesh was changed by another tool since, a replay is
refused, and a new stroke starts a new list from the current mesh.
"""

import json

import bmesh
import bpy
import numpy as np

from .. import native
from ..bridge import mesh as bridge_mesh
from . import engine

_ATTRIBUTES = ("kind", "mode", "width", "softness", "opacity", "value", "flip_slope")
# Attributes whose change keeps the stroke's constraints' structure: the last
# stroke can then be re-solved with its factorization (resolve_last, §2.6.2).
_TARGET_ONLY = ("mode", "value", "opacity", "flip_slope")
_suspended = 0  # > 0 while the add-on itself writes stroke properties
# For the object stroked last (as_pointer): (mesh fingerprint after its last
# stroke, the engine.Session that applied it, with its factorization). One
# entry at most, to bound memory; in memory only. It serves two things while
# the object's stored fingerprint and its mesh still match it: re-solving the
# last stroke (resolve_last), and the next stroke (session_for), which loads
# the mesh into it instead of opening a new session. Any mismatch (undo, redo,
# reload, an edit by another tool, another object or mesh) drops it.
_last_session = {}


# A tool stroke's live-preview session handed on to the registered depict.shading_stroke that
# applies the stroke (shading/tool.py): (object pointer, session), taken by the next
# apply_and_record, on that object only.
_handed = None


def hand_to_next_stroke(obj, session):
    """Let the next stroke applied to obj use ``session`` (one of session_for's, that applied nothing)."""
    global _handed
    _handed = (obj.as_pointer(), session) if session is not None else None


def _remember(obj, session):
    _last_session.clear()
    if session is not None:
        _last_session[obj.as_pointer()] = (obj.depict_shading.result_hash, session)


def _kept_session(obj, fingerprint=None):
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


def session_for(core, obj, params, fingerprint=None):
    """An engine.Session on obj's mesh as it is now, for a new stroke with params.

    The session of obj's last stroke, loaded with the mesh again (cheap), when
    the mesh is still what that stroke left; a new one otherwise. The session
    leaves the cache (its editor no longer holds the last stroke) until
    apply_and_record or keep_session gives it back. fingerprint:
    engine.mesh_hash(obj.data) if the caller has it. Raises engine.ShadingFailure.
    """
    fingerprint = engine.mesh_hash(obj.data) if fingerprint is None else fingerprint
    session = _kept_session(obj, fingerprint)
    _last_session.pop(obj.as_pointer(), None)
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
        _remember(obj, session)


def forget_sessions():
    _last_session.clear()
# "resolve" or "replay": how the last edit was solved (for tests and reports).
last_method = None


class _Suspend:
    def __enter__(self):
        global _suspended
        _suspended += 1

    def __exit__(self, *exc):
        global _suspended
        _suspended -= 1


def group_index(obj, name):
    group = obj.vertex_groups.get(name) if name else None
    return None if group is None else group.index


def store(item, params):
    """Write StrokeParams into a stroke item of the list."""
    with _Suspend():
        for name in _ATTRIBUTES:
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
        item.applied = _attributes_json(item)


def _attributes_json(item):
    return json.dumps({name: getattr(item, name) for name in _ATTRIBUTES})


def _restore_attributes(item):
    if not item.applied:
        return
    with _Suspend():
        for name, value in json.loads(item.applied).items():
            setattr(item, name, value)


def params_of(item):
    """StrokeParams of a stored stroke (the same numbers it was applied with)."""
    def matrix(values):
        return np.array(values[:], dtype=np.float32).astype(np.float64).reshape(4, 4)

    points = np.empty(len(item.points) * 2, dtype=np.float32)
    item.points.foreach_get("co", points)
    return engine.StrokeParams(
        kind=item.kind, mode=item.mode, width=item.width, softness=item.softness, opacity=item.opacity,
        value=item.value, flip_slope=item.flip_slope,
        points=points.astype(np.float64).reshape(-1, 2),
        view_matrix=matrix(item.view_matrix), window_matrix=matrix(item.window_matrix),
        region_size=tuple(item.region_size), object_matrix=matrix(item.object_matrix),
        light=np.array(item.light[:], dtype=np.float32), glossiness=item.glossiness, exponent=item.exponent,
        roi_radius=item.roi_radius, refine=item.refine, refine_pixels=item.refine_pixels,
        frozen=item.frozen, frozen_group=item.frozen_group)


def copy_mesh_into(source, target):
    """Replace target's geometry and attributes with source's (keeps target's ID, materials list)."""
    bm = bmesh.new()
    try:
        bm.from_mesh(source)
        bm.to_mesh(target)
    finally:
        bm.free()
    target.update()


def _new_base(mesh):
    base = mesh.copy()
    base.name = ".depict_shading_base"
    base.use_fake_user = True
    return base


def _drop_base(state):
    base = state.base_mesh
    state.base_mesh = None
    if base is not None:
        base.use_fake_user = False
        if base.users == 0:
            bpy.data.meshes.remove(base)


def apply_and_record(core, obj, params, record=True, session=None):
    """Apply a new stroke to obj's mesh; with record, append it to the list.

    session: one of session_for(core, obj, ...) on the mesh as it is now (the
    tool's live preview), or None for session_for's. Returns (StrokeOutcome,
    note): note says when the list was restarted. Raises engine.ShadingFailure
    with the mesh and the list untouched.
    """
    global _handed
    if session is None and _handed is not None and _handed[0] == obj.as_pointer():
        session = _handed[1]
    _handed = None
    mesh = obj.data
    state = obj.depict_shading
    base = None
    note = None
    loop_vertices = bridge_mesh.loop_vertices(mesh)  # read once: the fingerprints before and after
    fingerprint = engine.mesh_hash(mesh, loop_vertices=loop_vertices)
    if record:
        if state.base_mesh is None or len(state.strokes) == 0:
            base = _new_base(mesh)
        elif state.result_hash != fingerprint:
            base = _new_base(mesh)
            note = "the mesh was edited by another tool since the last stroke, so the stroke list starts anew"
    try:
        if session is None or session.fingerprint != fingerprint:
            session = session_for(core, obj, params, fingerprint)  # loaded and set up for params
        else:
            session.configure(mesh, params, group_index(obj, params.frozen_group))  # the preview's settings
        # Without vertex groups (on any user of the mesh) refinement is written without bmesh.
        in_place = mesh.users == 1 and len(obj.vertex_groups) == 0
        outcome = engine.apply_stroke(core, mesh, params, session=session, in_place=in_place,
                                      loop_vertices=loop_vertices)
    except Exception:
        if base is not None:
            bpy.data.meshes.remove(base)
        keep_session(obj, session)
        raise
    if record:
        if base is not None:
            _drop_base(state)
            state.strokes.clear()
            state.base_mesh = base
        item = state.strokes.add()
        store(item, params)
        item.summary = outcome.summary()
        state.active_stroke = len(state.strokes) - 1
        state.result_hash = outcome.fingerprint
        state.message = ""
        _remember(obj, outcome.session)
    return outcome, note


def replay(core, obj, params_list):
    """Re-solve params_list from the base mesh; commit to obj's mesh if every stroke applies.

    Returns the outcomes; raises engine.ShadingFailure (naming the stroke) and
    leaves the mesh untouched otherwise.
    """
    state = obj.depict_shading
    base = state.base_mesh
    if base is None:
        raise engine.ShadingFailure(f"'{obj.name}' has no stored base mesh to replay its strokes from")
    scratch, outcomes = _replayed(core, obj, base, params_list)
    try:
        copy_mesh_into(scratch, obj.data)
    finally:
        bpy.data.meshes.remove(scratch)
    state.result_hash = engine.mesh_hash(obj.data)
    # The copy keeps the scratch mesh's elements in order: the last session still maps onto it.
    session = outcomes[-1].session if outcomes else None
    if session is not None:
        session.mesh_pointer = obj.data.as_pointer()
        session.written = None  # the scratch mesh's triangulation: obj's is read again
    _remember(obj, session)
    return outcomes


def _replayed(core, obj, source, params_list):
    """params_list applied in order to a copy of the mesh ``source``: (scratch mesh, outcomes).

    Refuses (engine.ShadingFailure, nothing made) when obj's mesh was edited by
    another tool after its last stroke, since committing would lose that edit,
    and names the stroke that no longer applies."""
    state = obj.depict_shading
    if state.result_hash and engine.mesh_hash(obj.data) != state.result_hash:
        raise engine.ShadingFailure(
            f"'{obj.name}' was edited by another tool after its last stroke; replaying would lose that edit. "
            "Clear the stroke list to keep the mesh as it is")
    scratch = source.copy()
    try:
        outcomes = []
        session = None  # one session for the whole list, loaded again before each stroke
        for number, params in enumerate(params_list, start=1):
            gi = group_index(obj, params.frozen_group)
            try:
                if session is not None:
                    session.load(scratch, params, gi)
                outcomes.append(engine.apply_stroke(core, scratch, params, gi, session))
                session = outcomes[-1].session
            except engine.ShadingFailure as failure:
                raise engine.ShadingFailure(f"Stroke {number} no longer applies: {failure}", failure.kind)
    except Exception:
        bpy.data.meshes.remove(scratch)
        raise
    return scratch, outcomes


def replay_on(core, obj, source):
    """Replay obj's stroke list on a new surface ``source`` (a mesh) into a
    scratch copy, without touching obj: the workflow's answer to an earlier
    stage rebuilding the surface (workflow.py). Returns the scratch mesh (the
    caller commits it with commit_rebase() or removes it); raises
    engine.ShadingFailure as replay() does."""
    scratch, _outcomes = _replayed(core, obj, source, [params_of(item) for item in obj.depict_shading.strokes])
    return scratch


def commit_rebase(obj, source, scratch):
    """Make ``source`` the stroke list's base and the replayed ``scratch`` obj's mesh."""
    state = obj.depict_shading
    copy_mesh_into(scratch, obj.data)
    _drop_base(state)
    state.base_mesh = _new_base(source)
    state.result_hash = engine.mesh_hash(obj.data)
    state.message = ""
    _last_session.pop(obj.as_pointer(), None)


def resolve_last(core, obj):
    """Re-solve the list's last stroke with its factorization, if only its targets changed.

    Returns the StrokeOutcome-like summary text, or None when the fast path
    does not apply (then replay). Raises engine.ShadingFailure, mesh untouched.
    """
    state = obj.depict_shading
    if not len(state.strokes) or not state.strokes[-1].applied:
        return None
    item = state.strokes[-1]
    applied = json.loads(item.applied)
    if any(applied[name] != getattr(item, name) for name in _ATTRIBUTES if name not in _TARGET_ONLY):
        return None  # before _kept_session's mesh hash: the replay hashes the mesh too
    session = _kept_session(obj)
    if session is None or session.editor.stroke_count == 0:
        return None
    attributes = engine.stroke_attributes(core, params_of(item))
    try:
        result = session.editor.resolve_last(attributes)
    except core.shading.StrokeError as error:
        raise engine.ShadingFailure(str(error), error.kind)
    engine.write_resolved(obj.data, session, result)
    state.result_hash = engine.mesh_hash(obj.data)
    _remember(obj, session)
    with _Suspend():
        item.applied = _attributes_json(item)
    state.message = ""
    return item.summary


def replay_items(core, obj, skip=None):
    """Replay the stored list (without index ``skip``); updates summaries and snapshots."""
    state = obj.depict_shading
    items = [item for i, item in enumerate(state.strokes) if i != skip]
    outcomes = replay(core, obj, [params_of(item) for item in items])
    with _Suspend():
        for item, outcome in zip(items, outcomes):
            item.summary = outcome.summary()
            item.applied = _attributes_json(item)
    state.message = ""
    return outcomes


def on_stroke_edited(item, context):
    """Update callback of a stored stroke's attributes: re-solve, replay the rest."""
    if _suspended:
        return
    obj = item.id_data
    core = native.load()
    if core is None or not isinstance(obj, bpy.types.Object):
        return
    try:
        solve_edit(core, obj, item)
    except engine.ShadingFailure as failure:
        _restore_attributes(item)
        obj.depict_shading.message = str(failure)


def solve_edit(core, obj, item):
    """After an edit of stored stroke ``item``: re-solve the last stroke cheaply when only its
    targets changed, replay the list otherwise. Raises engine.ShadingFailure, mesh untouched."""
    global last_method
    state = obj.depict_shading
    if item == state.strokes[-1] and resolve_last(core, obj) is not None:
        last_method = "resolve"
        return
    last_method = "replay"
    replay_items(core, obj)
