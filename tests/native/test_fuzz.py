"""Bounded random fuzz of every binding of depict_native.

docs/architecture.md promises that bad input never crashes the native core,
never freezes it and never comes back as NaN: a mesh problem is a MeshError
naming the element, a wrong array a ValueError, a wrong type a TypeError
(TextureError, StrokeError and AnnotateError are ValueErrors too). Each test
below feeds one group of bindings random shapes, dtypes, layouts, indices
(negative, past the end, the int32 extremes), NaN and inf, and degenerate
geometry (collapsed, collinear and repeated vertices, duplicated and flipped
faces, bowties), and checks that every call either returns finite results
of the documented shape or raises one of those errors. A crash takes the
interpreter down and fails the run.

The runs are deterministic (derandomize=True, no example database) and
bounded: about 4500 cases in all, 15 to 30 seconds (DEPICT_FUZZ_SCALE
multiplies the count for a longer search).
test_every_binding_has_a_fuzz_case fails when a binding is added without
a case here.
"""
import inspect
import math
import os

import numpy as np
import pytest
# Every Python that runs the tests has it (tools/requirements-test.txt).
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import depict_native as dn
from test_shading import top_camera  # orthographic, looking down -z

tx, sh, an, tc = dn.texture, dn.shading, dn.annotate, dn.touch

# The errors bad input may raise: MeshError and the areas' errors are
# ValueErrors.
ALLOWED = (ValueError, TypeError)
# Scalar vertex queries of TriangleMesh keep Python's IndexError (C++
# std::out_of_range) for an index outside [0, n).
INDEX_QUERY = ALLOWED + (IndexError,)


# DEPICT_FUZZ_SCALE=10 searches ten times as many cases (still the same
# deterministic sequence, extended); the suite runs with 1.
FUZZ_SCALE = max(1, int(os.environ.get("DEPICT_FUZZ_SCALE", "1")))


def fuzz(examples):
    return settings(max_examples=examples * FUZZ_SCALE, derandomize=True, database=None, deadline=None,
                    suppress_health_check=list(HealthCheck))


# ---- every binding, and the test that names them

# name -> the test that fuzzes it. Enumerated against the module below, so a
# new binding without a case here fails test_every_binding_has_a_fuzz_case.
COVERED = {}


def covers(*names):
    def mark(test):
        for name in names:
            COVERED[name] = test.__name__
        return test
    return mark


def public_bindings():
    """Qualified names of the module's functions and classes (not
    exceptions, enums or constants), e.g. 'texture.patch_topology'."""
    out = set()
    for prefix, module in (("", dn), ("texture.", tx), ("shading.", sh), ("annotate.", an), ("touch.", tc)):
        for name in dir(module):
            if name.startswith("_"):
                continue
            obj = getattr(module, name)
            if inspect.ismodule(obj) or not callable(obj):
                continue
            if inspect.isclass(obj) and (issubclass(obj, BaseException) or hasattr(obj, "__members__")):
                continue
            out.add(prefix + name)
    return out


# ---- checking results

RAISED = object()


def call(fn, *args, allowed=ALLOWED, **kwargs):
    """fn(*args, **kwargs), or RAISED if it raised an allowed error. Any
    other exception propagates and fails the test."""
    try:
        return fn(*args, **kwargs)
    except allowed:
        return RAISED


def assert_finite(value, what="result", depth=0):
    """Every float in value (arrays, numbers, containers, the data fields
    of native objects) is finite."""
    if value is None or value is RAISED or isinstance(value, (bool, int, str, bytes)):
        return
    if isinstance(value, float):
        assert math.isfinite(value), f"{what} = {value}"
        return
    if isinstance(value, np.ndarray):
        if value.dtype.kind in "fc":
            assert np.isfinite(value).all(), f"{what} has non-finite entries: {value!r}"
        return
    if isinstance(value, dict):
        for key, item in value.items():
            assert_finite(item, f"{what}[{key!r}]", depth + 1)
        return
    if isinstance(value, (list, tuple)):
        for i, item in enumerate(value):
            assert_finite(item, f"{what}[{i}]", depth + 1)
        return
    if depth > 4 or type(value).__module__.split(".")[0] != "depict_native":
        return
    for name in dir(value):
        if name.startswith("_"):
            continue
        try:
            field = getattr(value, name)
        except ALLOWED:
            continue
        if callable(field) or hasattr(type(field), "__members__"):
            continue
        assert_finite(field, f"{what}.{name}", depth + 1)


def assert_coo(result, n):
    rows, cols, values, shape = result
    assert shape == (n, n)
    assert rows.dtype == np.int32 and cols.dtype == np.int32 and values.dtype == np.float64
    assert len(rows) == len(cols) == len(values)
    if len(rows):
        assert rows.min() >= 0 and rows.max() < n and cols.min() >= 0 and cols.max() < n
    assert np.isfinite(values).all(), f"non-finite matrix entries {values}"


# ---- random meshes, good and bad

def _two_triangles_sharing(kind):
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0], [-1, 0, 0.5]])
    if kind == "bowtie":
        V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0]])
        return V, np.array([[0, 1, 2], [0, 3, 4]], np.int32)
    if kind == "fin":  # one edge in three faces
        V = np.array([[0.0, 0, 0], [1, 0, 0], [0.5, 1, 0], [0.5, -1, 0], [0.5, 0, 1]])
        return V, np.array([[0, 1, 2], [1, 0, 3], [0, 1, 4]], np.int32)
    return V, np.array([[0, 1, 2], [0, 1, 3]], np.int32)  # inconsistent orientation


def _curved(V, F):
    V = V.copy()
    V[:, 2] = 0.3 * (V[:, 0] - 0.5) ** 2 + 0.2 * (V[:, 1] - 0.5) ** 2
    return np.ascontiguousarray(V), F


BASE_MESHES = [
    _curved(*dn.grid_mesh(4, 4)),
    _curved(*dn.grid_mesh(3, 2)),
    dn.grid_mesh(1, 1),
    (np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]]), np.array([[0, 1, 2]], np.int32)),
    dn.icosphere(0),
    dn.uv_sphere(5, 3),
    _two_triangles_sharing("bowtie"),
    _two_triangles_sharing("fin"),
    _two_triangles_sharing("flip"),
]

SPECIALS = [np.nan, np.inf, -np.inf]
BAD_INDICES = [-1, -2, -(2 ** 31), 2 ** 31 - 1, 2 ** 30]


@st.composite
def mesh_arrays(draw, bad_layout=True):
    """(V, F): mostly float64 (n, 3) / int32 (m, 3) C arrays, of a small
    good mesh with up to three defects, or of random soup."""
    rng = np.random.default_rng(draw(st.integers(0, 2 ** 32 - 1)))
    if draw(st.integers(0, 4)) < 4:
        V, F = BASE_MESHES[draw(st.integers(0, len(BASE_MESHES) - 1))]
        V, F = V.astype(np.float64).copy(), F.astype(np.int32).copy()
    else:
        n, m = draw(st.integers(0, 8)), draw(st.integers(0, 8))
        V = rng.uniform(-2.0, 2.0, (n, 3))
        F = rng.integers(-1, n + 1, (m, 3)).astype(np.int32)
    for _ in range(draw(st.integers(0, 3))):
        n, m = len(V), len(F)
        defect = draw(st.sampled_from(["special", "collapse", "collinear", "bad_index", "repeat", "duplicate",
                                       "flip", "loose", "no_faces", "no_vertices", "scale"]))
        if defect == "special" and n:
            V[rng.integers(n), rng.integers(3)] = draw(st.sampled_from(SPECIALS))
        elif defect == "collapse" and n > 1:
            V[rng.integers(n)] = V[rng.integers(n)]
        elif defect == "collinear" and m and n:
            a, b, c = F[rng.integers(m)] % n
            V[c] = 0.5 * (V[a] + V[b])
        elif defect == "bad_index" and m:
            F[rng.integers(m), rng.integers(3)] = draw(st.sampled_from(BAD_INDICES + [n, n + 1]))
        elif defect == "repeat" and m:
            f = rng.integers(m)
            F[f, 1] = F[f, 0]
        elif defect == "duplicate" and m:
            F = np.vstack([F, F[rng.integers(m)]])
        elif defect == "flip" and m:
            F[rng.integers(m)] = F[rng.integers(m)][::-1]
        elif defect == "loose":
            V = np.vstack([V, rng.uniform(-1, 1, (1, 3))])
        elif defect == "no_faces":
            F = F[:0]
        elif defect == "no_vertices":
            V = V[:0]
        elif defect == "scale":
            V = V * draw(st.sampled_from([0.0, 1e-150, 1e-9, 1e9]))
    V, F = np.ascontiguousarray(V, np.float64), np.ascontiguousarray(F, np.int32)
    if bad_layout and draw(st.integers(0, 9)) == 9:
        which = draw(st.sampled_from(["V_f32", "V_int", "V_fortran", "V_2col", "V_list", "F_int64", "F_float",
                                      "F_uint32", "F_strided", "F_1d", "F_none"]))
        V = {"V_f32": V.astype(np.float32), "V_int": V.astype(np.int64), "V_fortran": np.asfortranarray(V),
             "V_2col": np.ascontiguousarray(V[:, :2]), "V_list": V.tolist()}.get(which, V)
        F = {"F_int64": F.astype(np.int64), "F_float": F.astype(np.float64), "F_uint32": F.astype(np.uint32),
             "F_strided": np.vstack([F, F])[::2], "F_1d": F.ravel(), "F_none": None}.get(which, F)
    return V, F


finite_or_special = st.one_of(st.floats(-3.0, 3.0), st.sampled_from(SPECIALS + [0.0, 1e300, -1e300]))
# Shading, annotate and touch work in pixels and world units of a view or
# drawing: NaN, inf, values far outside it, and 1e300, whose squares
# overflow in any length or dot product; past 1e12 they refuse a value by
# name (kMaxMagnitude).
drawing_or_special = st.one_of(st.floats(-3.0, 3.0), st.sampled_from(SPECIALS + [0.0, 1e6, -1e6, 1e300, -1e300]))
index_like = st.one_of(st.integers(-3, 40), st.sampled_from(BAD_INDICES))


@st.composite
def barycentric(draw):
    if draw(st.integers(0, 5)) == 5:
        return np.array([draw(finite_or_special) for _ in range(3)])
    w = np.array([draw(st.floats(0.0, 1.0)) for _ in range(3)]) + 1e-3
    return w / w.sum()


def mostly(good, bad):
    """good most of the time, bad now and then: so that deep paths run too."""
    return st.integers(0, 7).flatmap(lambda i: good if i < 6 else bad)


def valid_mesh_or_none(V, F):
    mesh = call(dn.TriangleMesh, V, F)
    return None if mesh is RAISED else mesh


# ---- geometry

@covers("validate_mesh", "degenerate_faces", "cotan_laplacian", "bilaplacian", "mixed_voronoi_areas",
        "vertex_normals", "face_normals")
@fuzz(700)
@given(mesh_arrays())
def test_geometry_functions(mesh):
    V, F = mesh
    valid = call(dn.validate_mesh, V, F) is not RAISED
    degenerate = call(dn.degenerate_faces, V, F)
    if valid:
        assert degenerate.dtype == bool and degenerate.shape == (np.reshape(F, (-1, 3)).shape[0],)
        assert not degenerate.any(), "degenerate_faces names a face of a mesh validate_mesh accepts"
    for fn in (dn.cotan_laplacian, dn.bilaplacian):
        r = call(fn, V, F)
        if r is not RAISED:
            assert_coo(r, np.reshape(V, (-1, 3)).shape[0])
        elif valid:
            pytest.fail(f"{fn.__name__} refused a mesh validate_mesh accepts")
    for fn, rows in ((dn.mixed_voronoi_areas, None), (dn.vertex_normals, 3), (dn.face_normals, 3)):
        r = call(fn, V, F)
        if r is RAISED:
            assert not valid, f"{fn.__name__} refused a mesh validate_mesh accepts"
            continue
        # pybind11's Eigen caster reads a (3,) array as one row: count rows that way.
        n, m = np.reshape(V, (-1, 3)).shape[0], np.reshape(F, (-1, 3)).shape[0]
        assert r.shape == ((m, 3) if fn is dn.face_normals else (n,) if rows is None else (n, 3))
        assert_finite(r, fn.__name__)


@covers("grid_mesh", "icosphere", "uv_sphere")
@fuzz(150)
@given(st.integers(-2, 12), st.integers(-2, 12), finite_or_special, finite_or_special,
       st.sampled_from([0, 1, 2, 11, 2 ** 31 - 1, -(2 ** 31), 60000]))
def test_primitives(nx, ny, width, height, big):
    for args in ((nx, ny, abs(width), abs(height)), (nx, ny, width, height), (big, ny), (nx, big)):
        r = call(dn.grid_mesh, *args)
        if r is not RAISED:
            V, F = r
            assert V.shape == ((args[0] + 1) * (args[1] + 1), 3) and F.shape == (2 * args[0] * args[1], 3)
            assert_finite(V)
    r = call(dn.icosphere, min(abs(nx), 3) if big > 10 else big)
    if r is not RAISED:
        assert_finite(r)
    for args in ((nx, ny), (big, 3), (3, big)):
        r = call(dn.uv_sphere, *args)
        if r is not RAISED:
            assert_finite(r)


@covers("triangulate_polygons")
@fuzz(200)
@given(mesh_arrays(), st.lists(st.integers(-1, 9), min_size=0, max_size=5), st.integers(0, 2 ** 32 - 1))
def test_triangulate_polygons(mesh, sizes, seed):
    V, _ = mesh
    rng = np.random.default_rng(seed)
    n = len(V) if V is not None else 0
    corners = rng.integers(-1, n + 1, sum(max(s, 0) for s in sizes)).astype(np.int32)
    r = call(dn.triangulate_polygons, V, corners, np.array(sizes, dtype=np.int32))
    if r is not RAISED:
        assert r.shape == (sum(s - 2 for s in sizes), 3) and r.dtype == np.int32
        if r.size:
            assert r.min() >= 0 and r.max() < len(corners)


@covers("CancelToken")
@fuzz(50)
@given(st.lists(finite_or_special, max_size=4))
def test_fuzz_cancel_token(values):
    token = dn.CancelToken()
    for value in values:
        call(setattr, token, "progress", value)
        assert 0.0 <= token.progress <= 1.0
    token.cancel()
    assert token.cancelled


@covers("TriangleMesh")
@fuzz(300)
@given(mesh_arrays(), st.lists(index_like, max_size=4))
def test_triangle_mesh(mesh, vertices):
    V, F = mesh
    m = valid_mesh_or_none(V, F)
    if m is None:
        return
    assert m.num_vertices == len(V) and m.num_faces == np.reshape(F, (-1, 3)).shape[0]
    E = m.edges()
    assert E.shape == (m.num_edges, 2)
    assert all(0 <= v < len(V) for v in m.boundary_vertices())
    assert all(0 <= v < len(V) for loop in m.boundary_loops() for v in loop)
    A = m.face_adjacency()
    assert A.shape == (m.num_faces, 3) and A.min() >= -1 and A.max() < m.num_faces
    for v in vertices:
        for query in (m.vertex_one_ring, m.is_boundary_vertex, m.is_loose_vertex):
            r = call(query, v, allowed=INDEX_QUERY)
            assert r is RAISED or not (0 > v or v >= len(V)), f"{query.__name__}({v}) answered for n = {len(V)}"


@covers("TriangleBvh")
@fuzz(300)
@given(mesh_arrays(), st.data())
def test_triangle_bvh(mesh, data):
    V, F = mesh
    bvh = call(dn.TriangleBvh, V, F)
    if bvh is RAISED:
        return
    vec = st.lists(finite_or_special, min_size=3, max_size=3).map(np.array)
    for _ in range(3):
        o, d, p = data.draw(vec), data.draw(vec), data.draw(vec)
        t_min, t_max = data.draw(finite_or_special), data.draw(st.one_of(finite_or_special, st.just(np.inf)))
        hit = call(bvh.intersect, o, d, t_min, t_max)
        if hit is not RAISED and hit is not None:
            face, w, t = hit
            assert 0 <= face < len(F)
            assert_finite((w, t), "intersect")
        c = call(bvh.closest_point, p, data.draw(st.one_of(finite_or_special, st.just(np.inf))))
        if c is not RAISED and c is not None:
            assert 0 <= c[0] < len(F)
            assert_finite(c[1:], "closest_point")
    k = data.draw(st.integers(0, 4))
    origins = np.array([data.draw(vec) for _ in range(k)]).reshape(k, 3)
    directions = np.array([data.draw(vec) for _ in range(data.draw(st.sampled_from([k, k, k + 1])))]).reshape(-1, 3)
    r = call(bvh.intersect_many, origins, directions)
    if r is not RAISED:
        faces, w, t = r
        hit = faces >= 0
        assert faces.shape == (k,) and w.shape == (k, 3) and t.shape == (k,)
        assert np.isfinite(w).all() and np.isfinite(t[hit]).all() and np.isinf(t[~hit]).all()
    moved = np.ascontiguousarray(V + 0.1)
    if data.draw(st.booleans()) and len(moved):
        moved[0, 0] = data.draw(st.sampled_from(SPECIALS))
    if data.draw(st.booleans()):
        moved = moved[:-1]
    call(bvh.refit, moved)


@covers("blas_threads", "set_blas_threads", "openmp_max_threads")
@fuzz(30)
@given(st.one_of(st.integers(-3, 4), st.sampled_from([0, 2 ** 31 - 1, -(2 ** 31)])))
def test_thread_limits(threads):
    before = dn.blas_threads()
    try:
        r = call(dn.set_blas_threads, threads)
        assert r is RAISED or isinstance(r, bool)
        assert dn.blas_threads() >= 0 and dn.openmp_max_threads() >= 0
    finally:
        if before > 0:
            dn.set_blas_threads(before)


# ---- texture

def _placement_fixture():
    V, F = _curved(*dn.grid_mesh(6, 6))
    mesh = dn.TriangleMesh(V, F)
    placement = tx.place_texture(mesh, 30, np.full(3, 1 / 3), height=0.4)
    return V, F, mesh, placement


PLACED = _placement_fixture()


@covers("texture.patch_topology", "texture.PatchTopology")
@fuzz(300)
@given(mesh_arrays(), st.sampled_from(BAD_INDICES + [0, 5]), st.booleans())
def test_patch_topology(mesh, index, poke):
    _, F = mesh
    if poke and isinstance(F, np.ndarray) and F.ndim == 2 and len(F):
        F = F.copy()
        F[len(F) // 2, 2] = np.array(index).astype(F.dtype)  # wrapped as C does (NumPy 2 refuses -1 as uint32)
    t = call(tx.patch_topology, F)
    if t is RAISED:
        return
    m = np.reshape(F, (-1, 3)).shape[0]  # pybind11 reads a (3,) array as one row
    assert t.faces == m and 0 <= t.vertices <= 3 * m
    assert t.components <= t.vertices and t.boundary_loops <= t.edges
    assert isinstance(t.is_disk, bool) and t.euler_characteristic == t.vertices - t.edges + t.faces


@covers("texture.extract_patch", "texture.grow_disk_patch", "texture.place_texture", "texture.Patch",
        "texture.TexturePlacement")
@fuzz(200)
@given(mesh_arrays(bad_layout=False), st.lists(index_like, max_size=6), index_like, barycentric(),
       finite_or_special, finite_or_special, finite_or_special)
def test_patches_and_placement(mesh, faces, face, bary, radius, height, aspect):
    m = valid_mesh_or_none(*mesh)
    if m is None:
        m = PLACED[2]
    p = call(tx.extract_patch, m, faces)
    if p is not RAISED:
        assert p.V.shape == (p.num_vertices, 3) and p.F.shape == (p.num_faces, 3)
        assert p.F.min() >= 0 and p.F.max() < p.num_vertices
        assert_finite(p)
    p = call(tx.grow_disk_patch, m, face, bary, radius)
    if p is not RAISED:
        assert 0 <= p.boundary.min() and p.boundary.max() < p.num_vertices
        assert_finite(p)
    r = call(tx.place_texture, m, face, bary, height, aspect)
    if r is not RAISED:
        assert r.uv.shape == r.param.shape == (r.patch.num_vertices, 2)
        assert_finite(r)


@covers("texture.free_boundary_parameterization", "texture.lscm")
@fuzz(250)
@given(st.booleans(), mesh_arrays(), st.sampled_from(["same", "rotate", "reverse", "drop", "interior", "repeat",
                                                      "out_of_range", "empty", "all"]), st.integers(0, 50))
def test_free_boundary_parameterization(use_patch, mesh, edit, k):
    patch = PLACED[3].patch
    if use_patch:
        V, F, boundary = patch.V, patch.F, patch.boundary.tolist()
    else:
        V, F = mesh
        m = valid_mesh_or_none(V, F)
        loops = m.boundary_loops() if m is not None else []
        boundary = list(loops[0]) if loops else [0, 1, 2]
    n = len(boundary)
    if edit == "rotate" and n:
        boundary = boundary[k % n:] + boundary[:k % n]
    elif edit == "reverse":
        boundary = boundary[::-1]
    elif edit == "drop" and n:
        del boundary[k % n]
    elif edit == "interior" and n and use_patch:
        inner = sorted(set(range(patch.num_vertices)) - set(boundary))
        boundary[k % n] = inner[k % len(inner)]
    elif edit == "repeat" and n > 1:
        boundary[k % n] = boundary[(k + 1) % n]
    elif edit == "out_of_range" and n:
        boundary[k % n] = [-1, 2 ** 31 - 1, 10 ** 6][k % 3]
    elif edit == "empty":
        boundary = []
    elif edit == "all":
        boundary = list(range(len(V) if hasattr(V, "__len__") else 0))
    uv = call(tx.free_boundary_parameterization, V, F, boundary)
    if uv is not RAISED:
        assert uv.shape == (len(V), 2)
        assert_finite(uv, "uv")
    pins = (boundary[0], boundary[len(boundary) // 2]) if boundary else (0, k)
    uv = call(tx.lscm, V, F, boundary, *pins)
    if uv is not RAISED:
        assert uv.shape == (len(V), 2)
        assert_finite(uv, "lscm uv")


uv_arrays = st.tuples(st.integers(0, 2 ** 32 - 1), st.sampled_from(["good", "nan", "rows", "f32", "3col", "list"]))


def make_uv(spec, n):
    seed, kind = spec
    uv = np.random.default_rng(seed).uniform(-0.5, 1.5, (n, 2))
    if kind == "nan" and n:
        uv[seed % n, seed % 2] = SPECIALS[seed % 3]
    return {"rows": uv[: max(n - 1, 0)].copy(), "f32": uv.astype(np.float32), "3col": np.zeros((n, 3)),
            "list": uv.tolist()}.get(kind, uv)


@covers("texture.place_two_points", "texture.texture_inside_patch", "texture.count_flipped_triangles",
        "texture.flipped_triangles", "texture.faces_under_circle", "texture.airbrush_falloff")
@fuzz(300)
@given(uv_arrays, mesh_arrays(), st.one_of(st.sampled_from(PLACED[3].patch.faces.tolist()), index_like), barycentric(),
       st.one_of(st.sampled_from(PLACED[3].patch.faces.tolist()), index_like), barycentric(),
       st.lists(st.one_of(st.floats(0.0, 1.0), finite_or_special), min_size=6, max_size=6))
def test_texture_arrays(uv_spec, mesh, f1, b1, f2, b2, numbers):
    patch = PLACED[3].patch
    param = PLACED[3].param if uv_spec[1] == "good" else make_uv(uv_spec, patch.num_vertices)
    numbers = np.array(numbers)
    r = call(tx.place_two_points, patch, param, f1, b1, numbers[0:2], f2, b2, numbers[2:4], numbers[4])
    if r is not RAISED:
        assert r.shape == (patch.num_vertices, 2)
        assert_finite(r, "place_two_points")
    r = call(tx.texture_inside_patch, patch, param)
    assert r is RAISED or isinstance(r, bool)
    V, F = mesh
    n = len(V) if hasattr(V, "__len__") else 0
    uv = make_uv(uv_spec, n)
    r = call(tx.count_flipped_triangles, F, uv)
    assert r is RAISED or 0 <= r <= len(F)
    flipped = call(tx.flipped_triangles, F, uv)
    if flipped is not RAISED:
        assert r is RAISED or len(flipped) == r
        assert len(flipped) == 0 or (flipped.min() >= 0 and flipped.max() < len(F))
    r = call(tx.faces_under_circle, uv, F, numbers[0:2], abs(numbers[2]))
    if r is not RAISED:
        assert r.dtype == np.int32 and (len(r) == 0 or (r.min() >= 0 and r.max() < len(F)))
    r = call(tx.airbrush_falloff, numbers[5])
    assert r is RAISED or 0.0 <= r <= 1.0, f"airbrush_falloff({numbers[5]}) = {r}"


@covers("texture.airbrush_dab")
@fuzz(200)
@given(st.integers(0, 9), st.integers(0, 9), mostly(st.just("good"), st.sampled_from(["f64", "3ch", "readonly", "fortran"])),
       st.lists(mostly(st.floats(-1.0, 1.0), finite_or_special), min_size=16, max_size=16))
def test_airbrush_dab(h, w, layout, numbers):
    pixels = np.ones((h, w, 4), np.float32)
    pixels = {"f64": pixels.astype(np.float64), "3ch": pixels[:, :, :3].copy(),
              "fortran": np.asfortranarray(pixels)}.get(layout, pixels)
    if layout == "readonly":
        pixels.flags.writeable = False
    uv_tri = np.array(numbers[0:6]).reshape(3, 2) * 0.5 + 0.5
    screen_tri = np.array(numbers[6:12]).reshape(3, 2) * 100.0
    r = call(tx.airbrush_dab, pixels, uv_tri, screen_tri, np.array(numbers[12:14]) * 100.0, numbers[14] * 10,
             numbers[15])
    if r is not RAISED:
        x0, y0, x1, y1 = r
        assert 0 <= x0 <= x1 <= w and 0 <= y0 <= y1 <= h, r
        assert np.isfinite(pixels).all() and pixels.min() >= 0.0 and pixels.max() <= 1.0


SESSION_OPS = ["add", "add_pin", "move", "move_many", "set_texture_point", "release", "pin", "remove", "glue",
               "glue_at", "unglue", "plastic", "uv_at", "budget", "clear_cache"]


@covers("texture.DeformationSession")
@fuzz(150)
@given(uv_arrays, st.sampled_from(list(tx.DeformationEnergy.__members__.values())),
       st.sampled_from(list(tx.RestMetric.__members__.values())), st.data())
def test_deformation_session(rest_spec, energy, metric, data):
    placement = PLACED[3]
    patch = placement.patch
    faces = patch.faces.tolist()
    rest = placement.uv if rest_spec[1] == "good" else make_uv(rest_spec, patch.num_vertices)
    s = call(tx.DeformationSession, patch, rest, energy, metric)
    if s is RAISED:
        return
    ids = [0, -1, 2 ** 31 - 1]
    face = mostly(st.sampled_from(faces), index_like)
    for _ in range(data.draw(st.integers(1, 6))):
        op = data.draw(st.sampled_from(SESSION_OPS))
        point = st.lists(mostly(st.floats(-1.0, 2.0), finite_or_special), min_size=2, max_size=2).map(np.array)
        some_id = data.draw(st.sampled_from(ids[3:] or ids) if data.draw(st.integers(0, 3)) < 3 else
                            st.sampled_from(ids))
        if op in ("add", "add_pin"):
            kind = tx.ConstraintKind.LIVE if op == "add" else tx.ConstraintKind.PUSHPIN
            tp = data.draw(st.one_of(st.none(), point))
            r = call(s.add_constraint, data.draw(face), data.draw(barycentric()), tp, kind)
            if r is not RAISED:
                ids.append(r)
        elif op == "move":
            call(s.move_constraint, some_id, data.draw(face), data.draw(barycentric()))
        elif op == "move_many":
            k = data.draw(st.integers(0, 3))
            call(s.move_constraints, ids[-k:] if k else [], [data.draw(face) for _ in range(k)],
                 [data.draw(barycentric()) for _ in range(data.draw(st.sampled_from([k, k + 1])))])
        elif op == "set_texture_point":
            call(s.set_texture_point, some_id, data.draw(point))
        elif op in ("release", "pin", "remove"):
            call({"release": s.release, "pin": s.pin, "remove": s.remove_constraint}[op], some_id)
        elif op == "glue":
            r = call(s.glue, data.draw(st.lists(face, max_size=8)))
            if r is not RAISED:
                ids.append(r[0])
        elif op == "glue_at":
            at = make_uv(data.draw(uv_arrays), patch.num_vertices)
            frozen = data.draw(st.one_of(st.none(), st.just(make_uv(data.draw(uv_arrays), patch.num_vertices))))
            call(s.glue, data.draw(st.lists(face, max_size=8)), at, frozen)
        elif op == "unglue":
            call(s.unglue, some_id)
        elif op == "plastic":
            call(s.make_plastic)
        elif op == "uv_at":
            r = call(s.uv_at, data.draw(face), data.draw(barycentric()))
            assert_finite(r, "uv_at")
        elif op == "budget":
            call(setattr, s, "column_cache_budget", data.draw(st.sampled_from([0, 1, 2 ** 40, -1])),
                 allowed=ALLOWED + (OverflowError,))
        elif op == "clear_cache":
            s.clear_column_cache()
        uv = s.uv()
        assert uv.shape == (patch.num_vertices, 2)
        assert_finite(uv, f"uv after {op}")
        assert_finite(s.frozen_bending(), f"frozen_bending after {op}")
        assert_finite(s.constraints(), f"constraints after {op}")
        assert s.glued_mask().shape == (patch.num_vertices,)
        assert math.isfinite(s.residual())


# ---- shading

def frontal_light():
    s = sh.ShadingModel()
    s.light = np.array([0.3, 0.2, 1.0]) / np.linalg.norm([0.3, 0.2, 1.0])
    s.glossiness = 0.2
    return s


@covers("shading.target_intensity", "shading.smooth_base_curve", "shading.vertex_intensities", "shading.Camera",
        "shading.ShadingModel", "shading.StrokeAttributes", "shading.StrokeOptions", "shading.RegionOptions",
        "shading.RefinementOptions", "shading.HighlightOptions", "shading.TargetOptions")
@fuzz(300)
@given(mesh_arrays(), st.lists(drawing_or_special, min_size=12, max_size=12), st.integers(0, 2 ** 32 - 1),
       st.sampled_from(list(sh.BlendMode.__members__.values())))
def test_shading_functions(mesh, x, seed, mode):
    r = call(sh.target_intensity, mode, x[0], x[1], x[2])
    assert r is RAISED or math.isfinite(r), f"target_intensity({mode}, {x[:3]}) = {r}"
    rng = np.random.default_rng(seed)
    points = rng.uniform(-50, 50, (seed % 12, 2))
    if seed % 5 == 0 and len(points):
        points[seed % len(points), 0] = x[3]
    r = call(sh.smooth_base_curve, points, x[4] * 10, x[5] * 5)
    if r is not RAISED:
        assert r.ndim == 2 and r.shape[1] == 2 and len(r) >= 1
        assert_finite(r, "smooth_base_curve")
    cam, shading = top_camera(40.0), frontal_light()
    for obj, field, value in ((cam, "scale", x[6]), (shading, "glossiness", x[7]), (shading, "exponent", x[8]),
                              (cam, "eye", x[9:12]), (shading, "light", x[6:9])):
        if seed % 3 == 0:
            call(setattr, obj, field, value)
    if call(cam.validate) is RAISED or call(shading.validate) is RAISED:
        cam, shading = top_camera(40.0), frontal_light()
    V, F = mesh
    r = call(sh.vertex_intensities, V, F, cam, shading)
    if r is not RAISED:
        assert r.shape == (len(V),)
        assert_finite(r, "vertex_intensities")
    for q in (x[0:3], x[3:6]):
        for fn in (cam.project, cam.depth, cam.view_direction):
            assert_finite(call(fn, np.array(q)), fn.__name__)
        assert_finite(call(shading.intensity, np.array(q), np.array(x[6:9])), "intensity")
    r = call(sh.Camera.from_view_and_window, rng.normal(size=(4, 4)), rng.normal(size=(4, 4)), x[0] * 100, x[1] * 100)
    if r is not RAISED and call(r.validate) is not RAISED:
        assert_finite(r, "from_view_and_window")
    a = sh.StrokeAttributes()
    for field, value in zip(("width", "softness", "opacity", "value"), x[4:8]):
        call(setattr, a, field, value)
    call(a.validate)
    o = sh.StrokeOptions()
    call(setattr, o, "face_labels", rng.integers(-3, 3, seed % 4))
    call(setattr, o, "locked_edges", rng.integers(-3, 3, (seed % 3, 2)))
    o.region, o.refinement, o.targets = sh.RegionOptions(), sh.RefinementOptions(), sh.TargetOptions()
    o.targets.highlights = sh.HighlightOptions()


@covers("shading.ShadingEditor")
@fuzz(150)
@given(mesh_arrays(), st.data())
def test_shading_editor(mesh, data):
    V, F = mesh
    editor = call(sh.ShadingEditor, V, F)
    if editor is RAISED:
        return
    n = len(V)
    cam, shading = top_camera(40.0), frontal_light()
    rng = np.random.default_rng(data.draw(st.integers(0, 2 ** 32 - 1)))
    for _ in range(data.draw(st.integers(1, 4))):
        op = data.draw(st.sampled_from(["apply", "preview", "resolve", "apply", "undo", "frozen", "set_mesh"]))
        a = sh.StrokeAttributes()
        a.kind = data.draw(st.sampled_from(list(sh.StrokeKind.__members__.values())))
        a.mode = data.draw(st.sampled_from(list(sh.BlendMode.__members__.values())))
        a.width = data.draw(st.sampled_from([40.0, 12.0, 4.0]))
        a.value = data.draw(st.floats(0.0, 1.0))
        o = sh.StrokeOptions()
        o.refine = data.draw(mostly(st.just(True), st.just(False)))
        o.refinement.max_new_vertices = 200
        if op in ("apply", "preview"):
            k = data.draw(st.one_of(st.integers(8, 30), st.sampled_from([0, 1, 2])))
            start = np.array(data.draw(st.lists(st.floats(-5.0, 30.0), min_size=2, max_size=2)))
            end = start + np.array(data.draw(st.tuples(st.floats(12.0, 40.0), st.floats(-15.0, 15.0))))
            points = np.ascontiguousarray(start + np.linspace(0, 1, k)[:, None] * (end - start))
            if k and data.draw(st.integers(0, 4)) == 4:
                points[rng.integers(k), rng.integers(2)] = data.draw(st.sampled_from(SPECIALS))
            method = editor.apply_stroke if op == "apply" else editor.preview_stroke
            r = call(method, points, a, cam, shading, o)
            if r is not RAISED:
                assert r["V"].ndim == 2 and r["V"].shape[1] == 3 and r["F"].shape[1] == 3
                assert_finite({k: v for k, v in r.items() if k != "seconds"}, op)
        elif op == "resolve":
            # Before any stroke there is nothing to re-solve: a RuntimeError
            # about the session's state, not about the input.
            call(editor.resolve_last, a, allowed=ALLOWED + (RuntimeError,))
        elif op == "undo":
            assert isinstance(editor.undo(), bool)
        elif op == "frozen":
            mask = data.draw(st.sampled_from(["none", "good", "short", "int"]))
            call(setattr, editor, "frozen", {"none": None, "good": rng.random(len(editor.V)) < 0.3,
                                             "short": np.zeros(max(len(editor.V) - 1, 0), bool),
                                             "int": np.zeros(len(editor.V), np.int32)}[mask])
        elif op == "set_mesh":
            V2, F2 = data.draw(mesh_arrays())
            call(editor.set_mesh, V2, F2)
        assert_finite(editor.V, f"V after {op}")
        assert editor.F.min() >= 0 and editor.F.max() < len(editor.V)
        assert editor.frozen.shape == (len(editor.V),)
    assert n > 0


# ---- annotate

VIEW = an.View(width=1000.0, height=1000.0, pixel_size=0.002)


def _stroke(a, b, n=40):
    t = np.linspace(0.0, 1.0, n)[:, None]
    return np.ascontiguousarray((1 - t) * np.asarray(a, float) + t * np.asarray(b, float))


def _annotate_fixture():
    spec = an.cylinder_from_stroke(_stroke((200, 500), (800, 560)), VIEW)
    gc = an.solve_cylinder(spec)
    t = np.linspace(0, 2 * np.pi, 40, endpoint=False)
    espec = an.ellipsoid_from_stroke(np.ascontiguousarray(np.c_[500 + 200 * np.cos(t), 500 + 90 * np.sin(t)]), VIEW)
    ellipsoid = an.solve_ellipsoid(espec)
    options = an.SurfaceOptions(segments=8, cap_rings=2, ellipsoid_rings=4)
    mesh = an.cylinder_surface(gc, options)
    emesh = an.ellipsoid_surface(ellipsoid, options)
    model = an.Model(primitives=[an.Primitive(id=1, kind=an.PrimitiveKind.GENERALIZED_CYLINDER, cylinder=spec),
                                 an.Primitive(id=2, kind=an.PrimitiveKind.ELLIPSOID, ellipsoid=espec)],
                     annotations=an.Annotations(connections=[
                         an.Connection(first=1, second=2, curve=np.array([[0.0, -0.02]]))]))
    return dict(spec=spec, cylinder=gc, ellipsoid_spec=espec, ellipsoid=ellipsoid, options=options, mesh=mesh,
                emesh=emesh, model=model)


ANN = _annotate_fixture()


@st.composite
def points2(draw, cols=2):
    rng = np.random.default_rng(draw(st.integers(0, 2 ** 32 - 1)))
    k = draw(st.sampled_from([40, 12, 5, 3, 2, 1, 0]))
    shape = draw(st.sampled_from(["line", "blob", "same", "zigzag"]))
    if shape == "line":
        P = _stroke(rng.uniform(100, 900, 2), rng.uniform(100, 900, 2), max(k, 1))[:k]
        if cols == 3:
            P = np.c_[P, np.zeros(k)]
    elif shape == "same":
        P = np.tile(rng.uniform(0, 1000, cols), (k, 1))
    elif shape == "zigzag":
        P = rng.uniform(0, 1000, (k, cols))
    else:
        t = np.linspace(0, 2 * np.pi, k, endpoint=False)
        P = np.c_[500 + 150 * np.cos(t), 500 + 80 * np.sin(2 * t)] if cols == 2 else np.c_[np.cos(t), np.sin(t), t]
    P = np.ascontiguousarray(P, np.float64).reshape(k, cols)
    if k and draw(st.integers(0, 4)) == 4:
        P[rng.integers(k), rng.integers(cols)] = draw(st.sampled_from(SPECIALS + [1e300, -1e300]))
    layout = draw(st.integers(0, 12))
    if layout == 12:
        return P.astype(np.float32)
    if layout == 11:
        return np.asfortranarray(P) if k > 1 else P.tolist()
    if layout == 10:
        return np.zeros((k, cols + 1))
    return P


def _scalar(kind):
    return {"t": st.one_of(st.floats(-0.5, 1.5), st.sampled_from(SPECIALS)),
            "float": drawing_or_special,
            "count": st.sampled_from([7, 64, 4, 3, 2, 1, 0, -1, 2 ** 31 - 1, -(2 ** 31)]),
            "index": index_like,
            "side": st.sampled_from([-1, 0, 1, 2]),
            "vec2": st.lists(drawing_or_special, min_size=2, max_size=2).map(np.array),
            "vec3": st.lists(drawing_or_special, min_size=3, max_size=3).map(np.array),
            "bool": st.booleans(),
            "points": points2(),
            "points3": points2(cols=3),
            "shape": st.sampled_from(list(an.CrossSectionShape.__members__.values())),
            "face_side": st.sampled_from(list(an.FaceSide.__members__.values()))}[kind]


# Each annotate function and the kinds of its arguments; "spec", "cylinder",
# ... are the fixtures above, with fields changed at random.
ANNOTATE_CALLS = {
    "view_width": ("view",), "image_to_world": ("view", "points"), "world_to_image": ("view", "points"),
    "polyline_length": ("points",), "resample_polyline": ("points", "count"),
    "smooth_polyline": ("points", "count"), "polyline_self_intersects": ("points",),
    "closest_point_on_polyline": ("points", "vec2"), "normalize_cross_section": ("points",),
    "palette_cross_section": ("shape", "count"), "cross_section_radii": ("section", "count"),
    "cylinder_from_stroke": ("points", "view"), "validate_cylinder": ("spec",), "solve_cylinder": ("spec",),
    "cylinder_scale_at": ("spec", "t"), "cylinder_director_angle_at": ("spec", "t"),
    "cylinder_tilt_at": ("cylinder", "t"), "cylinder_spine_point": ("cylinder", "t"),
    "cylinder_spine_length": ("cylinder",), "cylinder_section_radii": ("cylinder", "index", "count"),
    "cross_section_curve": ("cylinder", "t", "count"), "cross_section_projection": ("cylinder", "t", "count"),
    "closest_point_on_sheet": ("cylinder", "vec3"), "reflect_across": ("points3", "plane"),
    "drag_scale_handle": ("spec", "index", "side", "vec2", "bool"), "tilt_from_drag": ("cylinder", "t", "vec2"),
    "cap_protrusion_from_drag": ("cylinder", "side", "vec2"), "peel_spine": ("spec", "t", "vec2"),
    "oversketch_spine": ("spec", "points", "float"), "add_scale_handle": ("spec", "t"),
    "add_tilt_handle": ("spec", "t"), "add_director_handle": ("spec", "t"),
    "remove_scale_handle": ("spec", "index"), "remove_tilt_handle": ("spec", "index"),
    "remove_director_handle": ("spec", "index"), "cylinder_surface": ("cylinder", "options"),
    "cylinder_outline": ("cylinder", "options"), "symmetry_sheet_curves": ("cylinder", "mesh", "options"),
    "fit_ellipse": ("points",), "ellipse_points": ("ellipse", "count"),
    "ellipsoid_from_stroke": ("points", "view"), "validate_ellipsoid": ("ellipsoid_spec",),
    "solve_ellipsoid": ("ellipsoid_spec",), "ellipsoid_symmetry_plane": ("ellipsoid",),
    "ellipsoid_length": ("ellipsoid",), "major_for_long_radius": ("ellipsoid_spec", "float"),
    "ellipsoid_surface": ("ellipsoid", "options"), "ellipsoid_cross_section": ("ellipsoid", "count"),
    "validate_model": ("model",), "build_model": ("model", "options"),
    "connection_depth_offset": ("depth", "depth", "points", "face_side", "face_side", "count"),
}
# The plain-data classes the calls above build and return.
ANNOTATE_CLASSES = ["View", "CrossSection", "ScaleHandle", "TiltHandle", "DirectorHandle", "SectionKey",
                    "CylinderSpec", "CylinderOptions", "GeneralizedCylinder", "Plane", "SheetPoint",
                    "SurfaceOptions", "PrimitiveMesh", "Ellipse2", "EllipsoidSpec", "Ellipsoid", "Primitive",
                    "CrossSectionRef", "Connection", "SameScale", "SameTilt", "SameLength", "Alignment", "Mirror",
                    "Annotations", "Model", "Part", "Joint", "ModelResult", "ModelBuilder", "SurfaceDepth"]


def _fixture(kind, data):
    """A fixture of this kind, sometimes with a field made bad."""
    bad = data.draw(st.integers(0, 3)) == 3
    x = data.draw(drawing_or_special)
    if kind == "view":
        return an.View(width=abs(x) * 300 if bad else 1000.0, height=1000.0, pixel_size=x if bad else 0.002)
    if kind == "section":
        return call(an.normalize_cross_section, data.draw(points2())) if bad else an.palette_cross_section(
            data.draw(_scalar("shape")), 16)
    if kind == "plane":
        normal = data.draw(_scalar("vec3"))
        if not bad and np.isfinite(normal).all() and np.linalg.norm(normal) > 0:
            normal = normal / np.linalg.norm(normal)
        return an.Plane(point=data.draw(_scalar("vec3")), normal=normal)
    if kind == "ellipse":
        return an.Ellipse2(center=data.draw(_scalar("vec2")), major=x, minor=data.draw(drawing_or_special),
                           angle=data.draw(drawing_or_special))
    if kind == "depth":
        mesh = ANN["mesh"] if data.draw(st.booleans()) else ANN["emesh"]
        V, F = data.draw(mesh_arrays()) if bad else (mesh.V, mesh.F)
        return call(an.SurfaceDepth, V, F)
    if kind == "options":
        o = an.SurfaceOptions(segments=8, cap_rings=2, ellipsoid_rings=4)
        if bad:
            field = data.draw(st.sampled_from(["segments", "cap_rings", "ellipsoid_rings", "field_exponent",
                                               "field_radius_factor", "turn_tolerance", "max_steps",
                                               "stop_coherence", "slow_coherence", "threads"]))
            value = data.draw(st.one_of(_scalar("count"), drawing_or_special))
            call(setattr, o, field, value)
        return o
    value = ANN[kind]
    if not bad:
        return value
    if kind == "spec":
        field = data.draw(st.sampled_from(["depth", "cap_start", "cap_end", "scale_handles", "tilt_handles",
                                           "sections", "spine"]))
        values = {"scale_handles": [an.ScaleHandle(t=data.draw(_scalar("t")), scale=x)],
                  "tilt_handles": [an.TiltHandle(t=data.draw(_scalar("t")), angle=x)],
                  "sections": [an.SectionKey(t=data.draw(_scalar("t")),
                                             shape=an.palette_cross_section(an.CrossSectionShape.SQUARE, 8))],
                  "spine": data.draw(points2())}
        value = an.CylinderSpec(spine=value.spine, scale_handles=value.scale_handles, tilt_handles=value.tilt_handles,
                                director_handles=value.director_handles, sections=value.sections,
                                cap_start=value.cap_start, cap_end=value.cap_end, depth=value.depth)
        call(setattr, value, field, values.get(field, x))
    elif kind == "cylinder":
        value = an.solve_cylinder(ANN["spec"])
        field = data.draw(st.sampled_from(["spine", "scale", "tilt", "t", "cap_start"]))
        arr = getattr(value, field)
        if isinstance(arr, np.ndarray) and arr.size:
            arr = arr.copy()
            arr.flat[data.draw(st.integers(0, arr.size - 1))] = x
            call(setattr, value, field, arr)
        else:
            call(setattr, value, field, x)
    elif kind == "ellipsoid_spec":
        value = an.EllipsoidSpec(ellipse=an.Ellipse2(center=value.ellipse.center, major=value.ellipse.major,
                                                     minor=x, angle=value.ellipse.angle), tilt=value.tilt,
                                 depth=data.draw(drawing_or_special))
    elif kind == "ellipsoid":
        value = an.Ellipsoid(center=value.center, axes=value.axes, radii=np.array([x, 1.0, 0.5]))
    elif kind == "mesh":
        V, F = data.draw(mesh_arrays(bad_layout=False))
        value = an.PrimitiveMesh(V=V, F=F)
    elif kind == "model":
        m = ANN["model"]
        prims = list(m.primitives)
        prims[0] = an.Primitive(id=data.draw(mostly(st.just(1), st.sampled_from([2, 3]))), kind=prims[0].kind,
                                cylinder=_fixture("spec", data), ellipsoid=prims[0].ellipsoid)
        curve = np.array([[0.0, -0.02]])
        if data.draw(st.booleans()):
            curve = np.asarray(data.draw(points2()), np.float64)
            curve = np.ascontiguousarray(curve[:, :2] * 1e-3) if curve.ndim == 2 else np.zeros((0, 2))
        ann = an.Annotations(connections=[an.Connection(first=data.draw(st.sampled_from([1, 2, 3, -1])), second=2,
                                                        curve=curve)],
                             same_scale=[an.SameScale(sections=[an.CrossSectionRef(primitive=data.draw(index_like),
                                                                                   t=data.draw(_scalar("t")))])],
                             mirrors=[an.Mirror(sheet_owner=data.draw(index_like), primitive=2)] if x > 0 else [])
        value = an.Model(primitives=prims, annotations=ann)
    return value


@covers(*("annotate." + name for name in list(ANNOTATE_CALLS) + ANNOTATE_CLASSES))
@fuzz(900)
@given(st.sampled_from(sorted(ANNOTATE_CALLS)), st.data())
def test_annotate(name, data):
    args = []
    for kind in ANNOTATE_CALLS[name]:
        if kind in ("view", "section", "plane", "ellipse", "depth", "options") or kind in ANN:
            args.append(_fixture(kind, data))
        else:
            args.append(data.draw(_scalar(kind)))
    if any(a is RAISED for a in args):
        return
    fn = getattr(an, name)
    r = call(fn, *args)
    assert_finite(r, name)
    if name == "build_model" and r is not RAISED:
        dn.validate_mesh(r.V, r.F)
        builder = an.ModelBuilder(args[1])
        assert_finite(call(builder.build, args[0]), "ModelBuilder.build")


@covers("annotate.junction_weights", "annotate.blend_junctions", "annotate.radius_from_alpha")
@fuzz(200)
@given(mesh_arrays(), mesh_arrays(), points2(), drawing_or_special, st.sampled_from([0, 1, 3, -1, 20000]), st.data())
def test_annotate_blend(part, other, stroke, radius, iterations, data):
    V, F = part
    parts = [part, other][:data.draw(st.integers(0, 2))]
    w = call(an.junction_weights, V, parts, radius)
    assert w is RAISED or bool(np.all((w >= 0.0) & (w <= 1.0)))
    assert_finite(call(an.blend_junctions, V, F, parts, radius, iterations), "blend_junctions")
    alpha = data.draw(st.sampled_from([np.zeros((0, 0), np.float32), np.ones((8, 8), np.float32),
                                       np.full((4, 9), np.nan, np.float32), np.ones((3, 3))]))
    assert_finite(call(an.radius_from_alpha, stroke, alpha, data.draw(drawing_or_special),
                       data.draw(_scalar("count"))), "radius_from_alpha")


# ---- touch

DEVICE = {"slots": 4, "x": (0, 1000), "y": (0, 800), "pressure": (0, 255)}


@covers("touch.encode_events", "touch.SlotStateMachine", "touch.LiveConstraintTracker", "touch.TwoFingerPlacement",
        "touch.TouchFrame", "touch.TouchContact", "touch.ConstraintEvent", "touch.Similarity2D",
        "touch.similarity_from_two_fingers", "touch.TouchReader", "touch.list_devices", "touch.scan_devices")
@fuzz(250)
@given(st.lists(st.tuples(st.sampled_from([tc.EV_SYN, tc.EV_ABS, tc.EV_KEY, tc.EV_MSC, -1, 70000]),
                          st.sampled_from([tc.SYN_REPORT, tc.SYN_DROPPED, tc.ABS_MT_SLOT, tc.ABS_MT_TRACKING_ID,
                                           tc.ABS_MT_POSITION_X, tc.ABS_MT_POSITION_Y, tc.ABS_MT_PRESSURE,
                                           tc.BTN_TOUCH, 70000]),
                          st.one_of(st.integers(-2, 1200), st.sampled_from([2 ** 31 - 1, -(2 ** 31)])),
                          st.one_of(st.floats(0, 10), st.sampled_from([-1.0, 1e300]))), max_size=40),
       st.dictionaries(st.sampled_from(["slots", "x", "y", "pressure", "touch_major"]),
                       st.one_of(st.integers(-2, 64), st.tuples(st.integers(-5, 5), st.integers(-5, 2000)))),
       st.lists(drawing_or_special, min_size=8, max_size=8), st.booleans())
def test_touch(events, device, x, sync):
    r = call(tc.encode_events, events)
    assert r is RAISED or len(r) == tc.INPUT_EVENT_SIZE * len(events)
    machine = call(tc.SlotStateMachine, DEVICE if sync else dict(DEVICE, **device))
    if machine is RAISED:
        return
    tracker = tc.LiveConstraintTracker(max_live=3)
    placement = call(tc.TwoFingerPlacement, x[6] * 800.0, 600.0) if x[7] > 1.0 else tc.TwoFingerPlacement(800.0, 600.0)
    if placement is RAISED:
        placement = tc.TwoFingerPlacement(800.0, 600.0)
    frames = call(machine.feed_events, events, sync)
    if frames is RAISED:
        return
    one_by_one = tc.SlotStateMachine(DEVICE)
    for event in events[:8]:
        frame = call(one_by_one.feed_sync if sync else one_by_one.feed, *event)
        if frame is not RAISED and frame is not None:
            frames.append(frame)
    frames.append(machine.lift_all(1.0))
    for frame in frames:
        assert_finite(frame.to_dict(), "frame")
        for event in call(tracker.apply, frame) or []:
            assert_finite(event.to_dict(), "constraint event")
        assert_finite(call(placement.update, frame), "two-finger placement")
    s = call(tc.Similarity2D, *x[:4])
    if s is not RAISED:
        assert_finite((s.a_re, s.a_im, s.tx, s.ty, s.scale, s.rotation), "Similarity2D")
        assert_finite(call(s.apply, (x[4], x[5])), "Similarity2D.apply")
        assert_finite(call(s.inverse), "Similarity2D.inverse")
    r = call(tc.similarity_from_two_fingers, (x[0], x[1]), (x[2], x[3]), (x[4], x[5]), (x[6], x[7]))
    assert_finite(r, "similarity_from_two_fingers")


def test_touch_devices_that_are_not_there(tmp_path):
    assert tc.list_devices(str(tmp_path)) == []
    assert tc.scan_devices(str(tmp_path / "missing"))["devices"] == []
    reader = tc.TouchReader(str(tmp_path / "event0"))
    assert reader.start()["state"] == "not_found"
    reader.stop()


def test_every_binding_has_a_fuzz_case():
    missing = sorted(public_bindings() - set(COVERED))
    assert not missing, f"bindings without a fuzz case in {__file__}: {missing}"
    stale = sorted(set(COVERED) - public_bindings())
    assert not stale, f"fuzz cases for bindings that no longer exist: {stale}"


def test_huge_counts_are_refused_by_name():
    """A count past the core's bound is a ValueError naming the argument, before any allocation."""
    P = np.array([[0.0, 0.0], [1.0, 0.2], [2.0, 0.0]])
    square = an.palette_cross_section(an.CrossSectionShape.SQUARE, 8)
    gc = an.solve_cylinder(ANN["spec"])
    ellipse = an.Ellipse2(center=np.zeros(2), major=1.0, minor=0.5, angle=0.0)
    calls = {"n": [lambda n: an.resample_polyline(P, n), lambda n: an.cross_section_curve(gc, 0.5, n),
                   lambda n: an.cross_section_projection(gc, 0.5, n), lambda n: an.ellipse_points(ellipse, n),
                   lambda n: an.ellipsoid_cross_section(an.solve_ellipsoid(ANN["ellipsoid_spec"]), n)],
             "iterations": [lambda n: an.smooth_polyline(P, n)],
             "points": [lambda n: an.palette_cross_section(an.CrossSectionShape.SQUARE, n)],
             "segments": [lambda n: an.cross_section_radii(square, n), lambda n: an.cylinder_section_radii(gc, 0, n)],
             "samples": [lambda n: an.radius_from_alpha(P, np.ones((8, 8), np.float32), 0.5, n)]}
    for name, fns in calls.items():
        for fn in fns:
            with pytest.raises(ValueError, match=rf"{name} must be between 0 and \d+; got 2147483647"):
                fn(2 ** 31 - 1)
    for fn, match in ((lambda: dn.grid_mesh(20000, 20000), "more than 33554432 vertices"),
                      (lambda: dn.uv_sphere(10000, 10000), "more than 33554432 vertices")):
        with pytest.raises(ValueError, match=match):
            fn()
    options = an.SurfaceOptions()
    options.segments = 2 ** 31 - 1
    with pytest.raises(ValueError, match=r"segments must be in \[3, 4096\]"):
        an.cylinder_surface(gc, options)


def test_huge_magnitudes_are_refused_by_name():
    """A coordinate, length or factor past 1e12 is a ValueError naming it, never an inf or NaN result."""
    P = np.array([[0.0, 0.0], [1.0, 0.2], [2.0, 0.0]])
    gc = an.solve_cylinder(ANN["spec"])
    bound = r"within \+-1e12"
    calls = {
        "width": lambda: an.view_width(an.View(width=1e300, height=1000.0, pixel_size=1e300)),
        "query": lambda: an.closest_point_on_polyline(P, np.array([1e300, 0.0])),
        "radius": lambda: an.major_for_long_radius(ANN["ellipsoid_spec"], 1e300),
        "mouse position": lambda: an.tilt_from_drag(gc, 0.5, np.array([0.0, 1e300])),
        "the point": lambda: an.closest_point_on_sheet(gc, np.array([1e300, 0.0, 0.0])),
        "stroke_px": lambda: an.cylinder_from_stroke(np.array([[0.0, 0.0], [1e300, 0.0], [2e300, 1.0]]), VIEW),
        "a_re": lambda: tc.Similarity2D(1e300, 0.0, 0.0, 0.0),
        "p1": lambda: tc.similarity_from_two_fingers((0.0, 0.0), (1e300, 0.0), (0.0, 0.0), (1.0, 0.0)),
        "points": lambda: sh.smooth_base_curve(np.array([[0.0, 0.0], [1e300, 0.0]])),
        "eye": lambda: setattr(sh.Camera(), "eye", np.array([0.0, 0.0, 1e300])),
    }
    for name, fn in calls.items():
        with pytest.raises(ValueError, match=rf"{name}.*{bound}"):
            fn()
    radius = r"radius must be finite, > 0 and at most 1e12"
    for r in (np.inf, 1e300):
        with pytest.raises(ValueError, match=radius):
            an.junction_weights(ANN["mesh"].V, [(ANN["mesh"].V, ANN["mesh"].F)] * 2, r)
    # The shading model's directions are unit vectors and a target intensity's inputs are in range.
    with pytest.raises(ValueError, match=rf"n must be finite and within \+-1e12; got 1e\+300 at \[0\]"):
        frontal_light().intensity(np.array([1e300, 0.0, 0.0]), np.array([0.0, 0.0, 1.0]))
    with pytest.raises(ValueError, match="to_eye must be a unit vector; got one of length 2$"):
        frontal_light().intensity(np.array([0.0, 0.0, 1.0]), np.array([0.0, 0.0, 2.0]))
    with pytest.raises(ValueError, match="value"):
        sh.target_intensity(sh.BlendMode.REPLACE, 0.5, 1e300, 1.0)
    with pytest.raises(ValueError, match=r"original must be an intensity in \[0, 1\]"):
        sh.target_intensity(sh.BlendMode.MULTIPLY, 1e300, 0.5, 1.0)
    with pytest.raises(ValueError, match="step .* is too small"):
        sh.smooth_base_curve(np.array([[0.0, 0.0], [1e6, 0.0]]), 6.0, 1e-300)
    # Fingers so close that the similarity would overflow: none, as for fingers closer than min_separation.
    assert tc.similarity_from_two_fingers((0.0, 0.0), (1e-310, 0.0), (0.0, 0.0), (1e12, 0.0), 0.0) is None
