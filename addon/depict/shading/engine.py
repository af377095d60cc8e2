# SPDX-License-Identifier: GPL-3.0-or-later
"""One shading stroke on a Blender mesh (thesis ch. 2 §2.4-2.6), start to end.

    Blender mesh -> world-space triangle arrays -> depict_native.shading
    ShadingEditor.apply_stroke -> positions (and refinement's new vertices
    and faces) back into the mesh, in one go.

Everything the stroke needs is in a StrokeParams (plain numbers, float32
where Blender stores float32), so the operator, the modal tool and the
stroke list's replay run exactly the same computation. Any problem raises
ShadingFailure with a sentence for the user before the mesh is touched.
"""

import hashlib
from dataclasses import dataclass

import numpy as np

from ..bridge import mesh as bridge_mesh
from ..bridge import triangles, validation
from . import mesh_data, refined_write
from .failure import ShadingFailure

FROZEN_THRESHOLD = 0.5
# The live preview solves only the part of the ROI within this many stroke
# widths of the stroke (docs/performance.md, "Shading add-on": at 4 widths
# about 4x faster at a 10k ROI, intensities along the stroke within about
# 0.04 of a whole-ROI preview); the applied stroke always solves the whole ROI.
PREVIEW_BAND_WIDTHS = 4.0


@dataclass
class StrokeParams:
    kind: str = 'SHADING'          # SHADING, SILHOUETTE, HIGHLIGHT_MOTION
    mode: str = 'MULTIPLY'         # MULTIPLY, REPLACE
    width: float = 20.0            # pixels
    softness: float = 0.5
    opacity: float = 1.0
    value: float = 0.7
    flip_slope: bool = False
    points: np.ndarray = None      # (k, 2) float64, pixels of the view below
    view_matrix: np.ndarray = None    # (4, 4) world -> view (Blender's RegionView3D.view_matrix)
    window_matrix: np.ndarray = None  # (4, 4) view -> clip
    region_size: tuple = (1.0, 1.0)   # pixels
    object_matrix: np.ndarray = None  # (4, 4) the object's matrix_world
    light: np.ndarray = None       # (3,) towards the light, world
    glossiness: float = 0.0
    exponent: float = 32.0
    roi_radius: float = 0.0        # pixels, 0: unlimited
    refine: bool = True
    refine_pixels: float = 4.0
    frozen: str = 'NONE'           # NONE, GROUP, MASK
    frozen_group: str = ""


@dataclass
class StrokeOutcome:
    roi_size: int
    crossings: int
    refined: bool
    new_vertices: int
    new_faces: int
    terminated_at_highlight: bool
    rotation_sign: int
    seconds: dict
    result: dict
    session: object = None  # the Session that applied it (sessions.py keeps it for resolve_last)
    fingerprint: str = ""  # mesh_hash of the mesh it left

    def summary(self):
        text = f"{self.crossings} edges constrained, {self.roi_size} vertices moved"
        if self.refined:
            text += f", refined (+{self.new_vertices} vertices)"
        clipped = clip_note(self.result)
        if clipped:
            text += ", " + clipped
        return text


def clip_note(result):
    """What of a stroke the solver left out (a darkening stroke stops at a highlight, every
    stroke at a silhouette), in words; "" if nothing."""
    notes = []
    if result.get("started_past_highlight"):
        notes.append(f"started past a highlight (its first {result['started_at']:.0f} px left out)")
    if result.get("terminated_at_highlight"):
        notes.append(f"cut before a highlight {result['terminated_at']:.0f} px from its start")
    if result.get("clipped_at_silhouette"):
        notes.append(f"clipped at a silhouette {result['clipped_at']:.0f} px from its start")
    return ", ".join(notes)


def camera(core, params):
    try:
        cam = core.shading.Camera.from_view_and_window(
            np.ascontiguousarray(params.view_matrix, dtype=np.float64),
            np.ascontiguousarray(params.window_matrix, dtype=np.float64),
            float(params.region_size[0]), float(params.region_size[1]))
        cam.validate()
    except ValueError as error:
        raise ShadingFailure(f"The view cannot be used for strokes: {error}")
    return cam


def shading_model(core, params):
    model = core.shading.ShadingModel()
    light = np.asarray(params.light, dtype=np.float64)
    length = np.linalg.norm(light)
    if not np.isfinite(length) or length < 1e-9:
        raise ShadingFailure("The light direction is zero")
    model.light = light / length
    model.glossiness = float(params.glossiness)
    model.exponent = float(params.exponent)
    try:
        model.validate()
    except ValueError as error:
        raise ShadingFailure(f"Invalid material: {error}")
    return model


def stroke_attributes(core, params):
    sh = core.shading
    a = sh.StrokeAttributes()
    a.kind = getattr(sh.StrokeKind, params.kind)
    a.mode = getattr(sh.BlendMode, params.mode)
    a.width = float(params.width)
    a.softness = float(params.softness)
    a.opacity = float(params.opacity)
    a.value = float(params.value)
    a.flip_slope = bool(params.flip_slope)
    try:
        a.validate()
    except ValueError as error:
        raise ShadingFailure(f"Invalid stroke attribute: {error}")
    return a


def stroke_options(core, params):
    o = core.shading.StrokeOptions()
    o.region.radius = float(params.roi_radius) if params.roi_radius > 0 else 1e300
    o.refine = bool(params.refine)
    o.refinement.max_edge_pixels = float(params.refine_pixels)
    o.refinement.base_curve_edge_pixels = float(params.refine_pixels)
    return o


def refinement_locks(mesh, tris, used):
    """(face_labels, locked_edges) for refinement on the session's triangles.

    face_labels: the material index of each triangle's polygon, so no edge
    between two materials is flipped (material borders stay where they are).
    locked_edges: the mesh's UV seams and sharp edges as (k, 2) int32 pairs of
    session vertex indices (indices into ``used``); edges touching an unused
    vertex are dropped.
    """
    polygon_count = len(mesh.polygons)
    materials = np.zeros(polygon_count, dtype=np.int32)
    if polygon_count:
        mesh.polygons.foreach_get("material_index", materials)
    labels = np.ascontiguousarray(materials[tris.triangle_polygons], dtype=np.int32)
    edge_count = len(mesh.edges)
    seam = np.zeros(edge_count, dtype=bool)
    sharp = np.zeros(edge_count, dtype=bool)
    mesh.edges.foreach_get("use_seam", seam)
    mesh.edges.foreach_get("use_edge_sharp", sharp)
    # The locked edges' vertices one by one: Blender 3.4 reads every edge's in bulk slowly.
    edges = mesh.edges
    pairs = np.array([edges[i].vertices[:] for i in np.flatnonzero(seam | sharp).tolist()],
                     dtype=np.int32).reshape(-1, 2)
    remap = np.full(len(mesh.vertices), -1, dtype=np.int32)
    remap[used] = np.arange(used.size, dtype=np.int32)
    pairs = remap[pairs]
    pairs = pairs[np.all(pairs >= 0, axis=1)]
    return labels, np.ascontiguousarray(pairs, dtype=np.int32)


def to_world(V, M):
    return V @ M[:3, :3].T + M[:3, 3]


def to_local(V, M):
    return np.linalg.solve(M[:3, :3], (V - M[:3, 3]).T).T


def frozen_mask(mesh, group_index, params):
    """(n,) bool: the frozen region of params on mesh (Blender vertex indices)."""
    n = len(mesh.vertices)
    if params.frozen == 'NONE':
        return None
    if params.frozen == 'MASK':
        values = mesh_data.read_sculpt_mask(mesh)
        if values is None:
            raise ShadingFailure(f"The frozen region is the sculpt mask, but '{mesh.name}' has no mask")
        return values >= FROZEN_THRESHOLD
    if group_index is None:
        raise ShadingFailure(f"The frozen region's vertex group '{params.frozen_group}' does not exist")
    return mesh_data.vertex_group_weights(mesh, group_index, n) >= FROZEN_THRESHOLD


def mesh_hash(mesh, positions=None, loop_vertices=None):
    """Fingerprint of a mesh's positions and faces (stroke list consistency). positions ((n, 3)
    float32) and loop_vertices ((loops,) int32): the mesh's own, when the caller has them."""
    positions = bridge_mesh.read_positions_float32(mesh) if positions is None else positions
    loop_vertices = bridge_mesh.loop_vertices(mesh) if loop_vertices is None else loop_vertices
    digest = hashlib.sha1()
    digest.update(np.ascontiguousarray(positions, dtype=np.float32).tobytes())
    digest.update(np.ascontiguousarray(loop_vertices, dtype=np.int32).tobytes())
    return digest.hexdigest()


class Session:
    """A mesh prepared for strokes: world-space arrays, the native editor and the solver inputs.

    One session can serve many strokes of one mesh: the tool previews and
    applies a stroke with the same session, and sessions.py keeps it from one
    stroke to the next. ``load`` reads the mesh again (the native editor's
    set_mesh: cheaper than a new editor, same results bit for bit);
    ``configure`` takes a stroke's settings without reading the mesh.
    """

    def __init__(self, core, mesh, params, group_index=None):
        self.core = core
        self.editor = None
        self.fingerprint = None  # engine.mesh_hash of the loaded mesh, when the caller set it (sessions.session_for)
        # The triangulation of the mesh as the last stroke through this object wrote it (apply_stroke), or
        # None: the next load takes it instead of triangulating and checking the mesh again.
        self.written = None
        self.inward = None  # check_geometry's warning for the loaded mesh, until a stroke reports it
        self.load(mesh, params, group_index)

    def load(self, mesh, params, group_index=None):
        """(Re)read ``mesh`` as it is now, then configure for params.

        The caller guarantees that a mesh the last stroke through this object wrote has
        not changed since (api compares fingerprints). Raises ShadingFailure
        when the mesh or params cannot be used; after a mesh problem the session
        is as it was."""
        if mesh.shape_keys is not None:
            raise ShadingFailure(f"'{mesh.name}' has shape keys; apply or remove them before shading strokes")
        M = np.asarray(params.object_matrix, dtype=np.float64).reshape(4, 4)
        if abs(np.linalg.det(M[:3, :3])) < 1e-12:
            raise ShadingFailure("The object's transform is degenerate (zero scale)")
        written = self.written if self.editor is not None and mesh.as_pointer() == self.mesh_pointer \
            and np.array_equal(M, self.M) else None
        self.written = None
        tris = bridge_mesh.triangulate(mesh) if written is None else written[0]
        if tris.F.shape[0] == 0:
            raise ShadingFailure(f"'{mesh.name}' has no faces")
        used, F = triangles.compact(tris.F, tris.V.shape[0])
        V = triangles.as_vertices(to_world(tris.V[used], M))
        if written is None:  # a written mesh is the checked one, its positions moved by a stroke
            try:
                self.inward = validation.check_geometry(tris.V[used], F, mesh)  # the mesh's scale and orientation
                validation.check_geometry(V, F, mesh, orientation=False)  # and scale in the world
            except validation.MeshProblem as problem:
                raise ShadingFailure(f"No shading strokes here: {problem}", "mesh") from None
        # Refinement must not flip edges across material borders, UV seams or sharp edges.
        locks = refinement_locks(mesh, tris, used) if written is None else written[1]
        # A mirrored object (negative scale) turns its faces inward in the world: the editor
        # gets them re-wound, and solve() winds its results back.
        mirrored = bool(np.linalg.det(M[:3, :3]) < 0.0)
        F_world = np.ascontiguousarray(F[:, ::-1]) if mirrored else F
        try:
            if self.editor is None:
                editor = self.core.shading.ShadingEditor(V, F_world)
            elif written is not None:  # the editor has these faces: its last stroke's
                editor = self.editor
                editor.set_vertices(V)
            else:
                editor = self.editor
                editor.set_mesh(V, F_world)
        except self.core.MeshError as error:
            raise ShadingFailure("No shading strokes here: " + validation.describe(error, mesh, tris, used), "mesh")
        self.editor, self.tris, self.used, self.F, self.V, self.M, self._locks = editor, tris, used, F, V, M, locks
        self.mirrored = mirrored
        self.mesh_pointer = mesh.as_pointer()
        self.configure(mesh, params, group_index)

    def configure(self, mesh, params, group_index=None):
        """Take params' stroke settings and frozen region for the mesh as loaded."""
        self.camera = camera(self.core, params)
        self.model = shading_model(self.core, params)
        self.attributes = stroke_attributes(self.core, params)
        self.options = stroke_options(self.core, params)
        self.options.face_labels, self.options.locked_edges = self._locks
        frozen = frozen_mask(mesh, group_index, params)
        self.editor.frozen = None if frozen is None else np.ascontiguousarray(frozen[self.used])

    def solve(self, points, preview=False):
        """The native result dict for these points (pixels); ShadingFailure if the stroke cannot apply."""
        sh = self.core.shading
        points = np.ascontiguousarray(points, dtype=np.float64)
        if points.ndim != 2 or points.shape[1] != 2 or points.shape[0] < 2:
            raise ShadingFailure("A stroke needs at least two points", "zero_length")
        if not np.isfinite(points).all():
            raise ShadingFailure("A stroke point is not a finite number (NaN or infinite)", "points")
        solve = self.editor.preview_stroke if preview else self.editor.apply_stroke
        try:
            result = solve(points, self.attributes, self.camera, self.model, self.options)
        except sh.StrokeError as error:
            raise ShadingFailure(str(error), error.kind)
        return unmirrored(result) if self.mirrored else result

    def preview(self, points, band=True):
        """World positions, the solver's vertex normals and faces of the stroke's result: refined
        as the stroke would be on apply, with the ROI cut to PREVIEW_BAND_WIDTHS stroke widths
        around the stroke (band) or the stroke's own ROI."""
        region = self.options.region
        radius = region.radius
        if band:
            region.radius = min(radius, PREVIEW_BAND_WIDTHS * self.attributes.width)
        try:
            result = self.solve(points, preview=True)
        finally:
            region.radius = radius
        self.last_preview_roi = len(result["roi"])
        N = self.core.vertex_normals(result["V"], result["F"])
        return result["V"], -N if self.mirrored else N, result["F"]


def unmirrored(result):
    """A result of the editor's re-wound faces (Session.load) in the mesh's own winding:
    faces (a, b, c) back to (c, b, a), and each new corner's weights of its parent's
    corners reversed on both axes."""
    result["F"] = np.ascontiguousarray(result["F"][:, ::-1])
    if "corner_barycentric" in result:
        weights = np.asarray(result["corner_barycentric"])
        result["corner_barycentric"] = np.ascontiguousarray(weights.reshape(-1, 3, 3)[:, ::-1, ::-1].reshape(weights.shape))
    return result


def apply_stroke(core, mesh, params, group_index=None, session=None, in_place=False, loop_vertices=None):
    """Apply one stroke to ``mesh`` (in place); returns a StrokeOutcome.

    group_index: index of params.frozen_group among the object's vertex
    groups (None if it has none of that name). session: a Session loaded
    from ``mesh`` as it is now and set up for params (a new Session,
    Session.load or Session.configure), or None for a new one. in_place: the
    mesh has no vertex groups, so refinement may be written without bmesh
    (refined_write.write_refined_in_place). loop_vertices: the mesh's, when the
    caller has them (the outcome's fingerprint then needs no read of the
    mesh). After the stroke the session's editor holds the result (for
    resolve_last); load it again before its next stroke.
    """
    if session is None:
        session = Session(core, mesh, params, group_index)
    result = session.solve(params.points)
    tris, used, M = session.tris, session.used, session.M

    roi = np.asarray(result["roi"], dtype=np.int64)
    new_count = result["V"].shape[0] - used.size
    old_roi = roi[roi < used.size]
    positions = bridge_mesh.read_positions_float32(mesh)
    # Only ROI rows change: every other vertex keeps its float32 bits.
    positions[used[old_roi]] = to_local(result["V"][old_roi], M).astype(np.float32)
    new_positions = to_local(result["V"][used.size:], M).astype(np.float32)
    if not (np.all(np.isfinite(positions)) and np.all(np.isfinite(new_positions))):
        raise ShadingFailure("The solver returned non-finite positions; the mesh was left as it was", "solver")

    new_faces = 0
    written = None
    labels, locked = session.options.face_labels, session.options.locked_edges
    if not result["refined"]:
        bridge_mesh.write_positions(mesh, positions)
        written = bridge_mesh.TriangleArrays(V=triangles.as_vertices(positions), F=tris.F,
                                             triangle_polygons=tris.triangle_polygons,
                                             triangle_loops=tris.triangle_loops)
    elif in_place:
        written = refined_write.write_refined_in_place(mesh, tris, session.F, used, result, positions, new_positions)
        if written is not None:
            new_faces, written = written
            # Refinement keeps labels (a face's children take its label) and old edges.
            labels = np.ascontiguousarray(np.asarray(labels)[result["face_parent"]], dtype=np.int32)
            if loop_vertices is not None:  # the written loops: the old ones, the new faces' after them
                loop_vertices = np.concatenate([loop_vertices, np.zeros(len(mesh.loops) - len(loop_vertices),
                                                                         dtype=np.int32)])
                loop_vertices[written.triangle_loops] = written.F
    if result["refined"] and written is None:
        new_faces = refined_write.write_refined(mesh, tris, used, result, positions, new_positions)
        loop_vertices = None
    if written is not None and loop_vertices is not None:
        fingerprint = mesh_hash(mesh, written.V.astype(np.float32), loop_vertices)
    else:
        fingerprint = mesh_hash(mesh)
    # What the next load takes instead of reading the mesh again (Session.load).
    session.written = None if written is None else (written, (labels, locked))
    return StrokeOutcome(
        roi_size=int(roi.size), crossings=int(result["constrained_edges"].shape[0]),
        refined=bool(result["refined"]), new_vertices=int(new_count), new_faces=int(new_faces),
        terminated_at_highlight=bool(result["terminated_at_highlight"]),
        rotation_sign=int(result["rotation_sign"]), seconds=dict(result["seconds"]), result=result,
        session=session, fingerprint=fingerprint)


def write_resolved(mesh, session, result):
    """Write a ShadingEditor.resolve_last result of ``session``'s stroke into ``mesh``.

    The mesh must be the one that stroke produced (same vertices, refinement
    included): result rows map to Blender vertices as in apply_stroke. Only
    ROI rows are written.
    """
    used, n_before = session.used, session.tris.V.shape[0]
    nu = used.size
    positions = bridge_mesh.read_positions_float32(mesh)
    if positions.shape[0] != n_before + result["V"].shape[0] - nu:
        raise ShadingFailure(f"'{mesh.name}' no longer has the vertices of its last stroke")
    roi = np.asarray(result["roi"], dtype=np.int64)
    index = np.where(roi < nu, used[np.minimum(roi, nu - 1)], n_before + roi - nu)
    local = to_local(result["V"][roi], session.M).astype(np.float32)
    if not np.all(np.isfinite(local)):
        raise ShadingFailure("The solver returned non-finite positions; the mesh was left as it was", "solver")
    positions[index] = local
    bridge_mesh.write_positions(mesh, positions)
    session.written = None
