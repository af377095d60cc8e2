# SPDX-License-Identifier: GPL-3.0-or-later
"""The shading system's Python API: strokes on an object and its stroke list
(thesis ch. 2 §2.4: "an applied stroke can be modified after application").

What scripts, the workflow, the operators and the tool call:

    build_params(context, source, points, view)  a StrokeParams from brush settings and a view
    stroke_view(context, space)                  the view of a 3D viewport or of the scene camera
    apply_and_record(core, obj, params)          apply a stroke, append it to the list
    solve_edit / flip_slope / delete_stroke      edit the list: re-solve or replay
    clear_strokes(obj)                           forget the list (the mesh stays)
    replay_on / commit_rebase                    the list on a rebuilt surface (workflow.py)

The first stroke on an object keeps a copy of its mesh as the base
(``Object.depict_shading.base_mesh``, a hidden mesh datablock with a fake
user, saved in the .blend). Every applied stroke is stored with all it needs
(stroke_store.py). Editing a stored stroke's attribute, its slope flip, or
deleting it replays the list on a copy of the base and, when every stroke
still applies, copies the result into the object's mesh at once; otherwise
the mesh and the list stay as they were and the problem is shown in the
panel.

A fingerprint of the mesh after the last stroke guards against losing
other edits: if the mesh was changed by another tool since, a replay is
refused, and a new stroke starts a new list from the current mesh.

Every function raises ShadingFailure (a sentence for the user) and leaves
the mesh and the list untouched when a stroke cannot be applied.
"""

import bpy
import numpy as np

from .. import native
from ..bridge import mesh as bridge_mesh
from . import engine, mesh_data, sessions, stroke_store, views
from .engine import StrokeParams
from .failure import ShadingFailure

# "resolve" or "replay": how the last edit was solved (for tests and reports).
last_method = None


def stroke_view(context, space):
    """(view, problem): the view of the stroke's points ('REGION': the context's 3D viewport,
    'CAMERA': the scene camera at the render resolution) and None, or None and why not."""
    if space == 'REGION':
        region, rv3d = context.region, context.region_data
        if region is None or region.type != 'WINDOW' or rv3d is None or context.area is None \
                or context.area.type != 'VIEW_3D':
            return None, ("Points in 'Region' space need a 3D viewport (run the operator in one, or use "
                          "space='CAMERA' with the scene camera)")
        return views.region_view(region, rv3d), None
    view = views.camera_view(context.scene, context.evaluated_depsgraph_get())
    if view is None:
        return None, "Points in 'Camera' space need a scene camera"
    return view, None


def build_params(context, source, points, view, flip_slope=False):
    """StrokeParams for the active object from an object with the brush/widget properties
    (the operator or the scene settings), points in the view's pixels."""
    obj = context.active_object
    light, problem = views.resolve_light(context, source.light_source, source.light_direction, view[0])
    if problem:
        raise ShadingFailure(problem)
    return StrokeParams(
        kind=source.kind, mode=source.mode, width=source.width, softness=source.softness,
        opacity=source.opacity, value=source.value, flip_slope=flip_slope,
        points=np.asarray(points, dtype=np.float32).astype(np.float64).reshape(-1, 2),
        view_matrix=view[0], window_matrix=view[1], region_size=view[2],
        object_matrix=np.array([list(r) for r in obj.matrix_world], dtype=np.float32).astype(np.float64),
        light=light, glossiness=source.glossiness, exponent=source.exponent,
        roi_radius=source.roi_radius, refine=source.refine, refine_pixels=source.refine_pixels,
        frozen=source.frozen, frozen_group=source.frozen_group)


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

    session: one of sessions.session_for(core, obj, ...) on the mesh as it is
    now (the tool's live preview), or None for the one handed on by the tool
    or a new one. Returns (StrokeOutcome, note): note says when the list was
    restarted. Raises ShadingFailure with the mesh and the list untouched.
    """
    handed = sessions.take_handed(obj)
    session = handed if session is None else session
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
            session = sessions.session_for(core, obj, params, fingerprint)  # loaded and set up for params
        else:
            session.configure(mesh, params, sessions.group_index(obj, params.frozen_group))  # the preview's
        # Without vertex groups (on any user of the mesh) refinement is written without bmesh.
        in_place = mesh.users == 1 and len(obj.vertex_groups) == 0
        outcome = engine.apply_stroke(core, mesh, params, session=session, in_place=in_place,
                                      loop_vertices=loop_vertices)
    except Exception as error:
        if base is not None:
            bpy.data.meshes.remove(base)
        if isinstance(error, ShadingFailure) and session is not None:
            # A mesh that looks inside out is the likely reason: the report says so.
            error.inward, session.inward = session.inward, None
        sessions.keep_session(obj, session)
        raise
    if record:
        if base is not None:
            _drop_base(state)
            state.strokes.clear()
            state.base_mesh = base
        item = state.strokes.add()
        stroke_store.store(item, params)
        item.summary = outcome.summary()
        state.active_stroke = len(state.strokes) - 1
        state.result_hash = outcome.fingerprint
        state.message = ""
        sessions.remember(obj, outcome.session)
    return outcome, note


def replay(core, obj, params_list):
    """Re-solve params_list from the base mesh; commit to obj's mesh if every stroke applies.

    Returns the outcomes; raises ShadingFailure (naming the stroke) and leaves
    the mesh untouched otherwise.
    """
    state = obj.depict_shading
    base = state.base_mesh
    if base is None:
        raise ShadingFailure(f"'{obj.name}' has no stored base mesh to replay its strokes from")
    scratch, outcomes = _replayed(core, obj, base, params_list)
    try:
        mesh_data.copy_mesh_into(scratch, obj.data)
    finally:
        bpy.data.meshes.remove(scratch)
    state.result_hash = engine.mesh_hash(obj.data)
    # The copy keeps the scratch mesh's elements in order: the last stroke's solver state still maps onto it.
    session = outcomes[-1].session if outcomes else None
    if session is not None:
        session.mesh_pointer = obj.data.as_pointer()
        session.written = None  # the scratch mesh's triangulation: obj's is read again
    sessions.remember(obj, session)
    return outcomes


def _replayed(core, obj, source, params_list):
    """params_list applied in order to a copy of the mesh ``source``: (scratch mesh, outcomes).

    Refuses (ShadingFailure, nothing made) when obj's mesh was edited by
    another tool after its last stroke, since committing would lose that edit,
    and names the stroke that no longer applies."""
    state = obj.depict_shading
    if state.result_hash and engine.mesh_hash(obj.data) != state.result_hash:
        raise ShadingFailure(
            f"'{obj.name}' was edited by another tool after its last stroke; replaying would lose that edit. "
            "Clear the stroke list to keep the mesh as it is")
    scratch = source.copy()
    try:
        outcomes = []
        session = None  # one session for the whole list, loaded again before each stroke
        for number, params in enumerate(params_list, start=1):
            gi = sessions.group_index(obj, params.frozen_group)
            try:
                if session is not None:
                    session.load(scratch, params, gi)
                outcomes.append(engine.apply_stroke(core, scratch, params, gi, session))
                session = outcomes[-1].session
            except ShadingFailure as failure:
                raise ShadingFailure(f"Stroke {number} no longer applies: {failure}", failure.kind)
    except Exception:
        bpy.data.meshes.remove(scratch)
        raise
    return scratch, outcomes


def replay_on(core, obj, source):
    """Replay obj's stroke list on a new surface ``source`` (a mesh) into a
    scratch copy, without touching obj: the workflow's answer to an earlier
    stage rebuilding the surface (workflow.py). Returns the scratch mesh (the
    caller commits it with commit_rebase() or removes it); raises
    ShadingFailure as replay() does."""
    params_list = [stroke_store.params_of(item) for item in obj.depict_shading.strokes]
    scratch, _outcomes = _replayed(core, obj, source, params_list)
    return scratch


def commit_rebase(obj, source, scratch):
    """Make ``source`` the stroke list's base and the replayed ``scratch`` obj's mesh."""
    state = obj.depict_shading
    mesh_data.copy_mesh_into(scratch, obj.data)
    _drop_base(state)
    state.base_mesh = _new_base(source)
    state.result_hash = engine.mesh_hash(obj.data)
    state.message = ""
    sessions.forget(obj)


def resolve_last(core, obj):
    """Re-solve the list's last stroke with its factorization, if only its targets changed.

    Returns the stroke's summary text, or None when the fast path does not
    apply (then replay). Raises ShadingFailure, mesh untouched.
    """
    state = obj.depict_shading
    if not len(state.strokes):
        return None
    item = state.strokes[-1]
    applied = stroke_store.applied_attributes(item)
    if applied is None:
        return None
    if any(applied[name] != getattr(item, name) for name in stroke_store.ATTRIBUTES
           if name not in stroke_store.TARGET_ONLY):
        return None  # before kept_session's mesh hash: the replay hashes the mesh too
    session = sessions.kept_session(obj)
    if session is None or session.editor.stroke_count == 0:
        return None
    attributes = engine.stroke_attributes(core, stroke_store.params_of(item))
    try:
        result = session.editor.resolve_last(attributes)
    except core.shading.StrokeError as error:
        raise ShadingFailure(str(error), error.kind)
    engine.write_resolved(obj.data, session, result)
    state.result_hash = engine.mesh_hash(obj.data)
    sessions.remember(obj, session)
    with stroke_store.Suspend():
        item.applied = stroke_store.attributes_json(item)
    state.message = ""
    return item.summary


def replay_items(core, obj, skip=None):
    """Replay the stored list (without index ``skip``); updates summaries and snapshots."""
    state = obj.depict_shading
    items = [item for i, item in enumerate(state.strokes) if i != skip]
    outcomes = replay(core, obj, [stroke_store.params_of(item) for item in items])
    with stroke_store.Suspend():
        for item, outcome in zip(items, outcomes):
            item.summary = outcome.summary()
            item.applied = stroke_store.attributes_json(item)
    state.message = ""
    return outcomes


def on_stroke_edited(item, context):
    """Update callback of a stored stroke's attributes: re-solve, replay the rest."""
    if stroke_store.is_suspended():
        return
    obj = item.id_data
    core = native.load()
    if core is None or not isinstance(obj, bpy.types.Object):
        return
    try:
        solve_edit(core, obj, item)
    except ShadingFailure as failure:
        stroke_store.restore_attributes(item)
        obj.depict_shading.message = str(failure)


def solve_edit(core, obj, item):
    """After an edit of stored stroke ``item``: re-solve the last stroke cheaply when only its
    targets changed, replay the list otherwise. Raises ShadingFailure, mesh untouched."""
    global last_method
    state = obj.depict_shading
    if item == state.strokes[-1] and resolve_last(core, obj) is not None:
        last_method = "resolve"
        return
    last_method = "replay"
    replay_items(core, obj)


def flip_slope(core, obj, item):
    """Tilt the surface under stored stroke ``item`` the other way (§2.3) and re-solve;
    on failure the flag is as it was. Raises ShadingFailure, mesh untouched."""
    with stroke_store.Suspend():
        item.flip_slope = not item.flip_slope
    try:
        solve_edit(core, obj, item)
    except ShadingFailure:
        with stroke_store.Suspend():
            item.flip_slope = not item.flip_slope
        raise


def delete_stroke(core, obj, index):
    """Remove stroke ``index`` from obj's list after replaying the others from the base mesh.
    Raises ShadingFailure with the mesh and the list untouched."""
    state = obj.depict_shading
    replay_items(core, obj, skip=index)
    state.strokes.remove(index)
    state.active_stroke = min(index, len(state.strokes) - 1)


def clear_strokes(obj):
    """Forget obj's stroke list and its base mesh; the mesh keeps the strokes' effect.
    Returns the number of strokes forgotten."""
    state = obj.depict_shading
    count = len(state.strokes)
    state.strokes.clear()
    _drop_base(state)
    state.result_hash = ""
    state.message = ""
    return count
