// Python bindings of depict/geometry: validation, Laplacian, areas, normals,
// primitives, TriangleMesh connectivity, and TriangleBvh picking and
// closest-point queries (bvh.h).
//
// Array conventions (types.h): V float64 (n, 3), F int32 (m, 3), both
// C-contiguous. They are taken without copies (Eigen::Ref + noconvert); any
// other dtype, shape or layout raises ValueError (array_checks.h). Sparse
// matrices come back scipy-free as COO triplets
//   (rows int32 (nnz,), cols int32 (nnz,), values float64 (nnz,), shape (n, n)),
// usable as scipy.sparse.coo_array((values, (rows, cols)), shape=shape);
// entries are unique per (row, col) and may include explicit zeros. Ray
// batches are float64 (k, 3) C-contiguous like V; single points and
// directions are anything NumPy reads as 3 floats. MeshError is a
// ValueError with a `kind` ("non_manifold_edge", ...; triangle_mesh.h).
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "array_checks.h"
#include "bindings.h"
#include "depict/geometry/bvh.h"
#include "depict/geometry/laplacian.h"
#include "depict/geometry/normals.h"
#include "depict/geometry/primitives.h"
#include "depict/geometry/triangle_mesh.h"
#include "errors.h"

namespace py = pybind11;

namespace depict::python {
namespace {

using geometry::Faces;
using geometry::Rays;
using geometry::TriangleBvh;
using geometry::Vertices;
using VRef = Eigen::Ref<const Vertices>;
using FRef = Eigen::Ref<const Faces>;

py::tuple to_tuple(geometry::MeshData m) {
  return py::make_tuple(py::cast(std::move(m.V)), py::cast(std::move(m.F)));
}

// Registers fn(V, F) without copies, plus a fallback overload that explains
// a wrong array in a ValueError (see array_checks.h).
template <typename Fn>
void def_mesh_function(py::module_& m, const char* name, Fn&& fn, const char* doc) {
  m.def(name, std::forward<Fn>(fn), py::arg("V").noconvert(), py::arg("F").noconvert(), doc);
  m.def(
      name,
      [name](const py::object& V, const py::object& F) -> py::object {
        require_vertices(V);
        require_faces(F);
        throw_unmatched(name);
      },
      py::arg("V"), py::arg("F"));
}

// A 1-d index array: int32, C-contiguous, as a noconvert Eigen::Ref<const VectorXi> takes it.
void require_index_vector(const py::object& obj, const char* name) {
  const bool ok = py::isinstance<py::array_t<std::int32_t>>(obj) &&
                  py::reinterpret_borrow<py::array>(obj).ndim() == 1 &&
                  (py::reinterpret_borrow<py::array>(obj).flags() & py::array::c_style);
  if (!ok) {
    throw py::value_error(std::string(name) + " must be a C-contiguous int32 array of shape (n,); got " +
                          describe(obj));
  }
}

constexpr double kInf = std::numeric_limits<double>::infinity();

// obj as 3 doubles (anything NumPy converts to float64 of shape (3,)), or
// ValueError naming what was received.
Eigen::Vector3d to_vector3(const py::object& obj, const char* name) {
  const auto a = py::array_t<double, py::array::forcecast>::ensure(obj);
  if (!a || a.ndim() != 1 || a.shape(0) != 3)
    throw py::value_error(std::string(name) + " must be 3 floats (shape (3,)); got " + describe(obj));
  return Eigen::Vector3d(a.at(0), a.at(1), a.at(2));
}

void bind_picking(py::module_& m) {
  py::class_<TriangleBvh> bvh(m, "TriangleBvh", R"doc(
Bounding volume hierarchy over a triangle mesh for picking and closest-point
queries (binned SAH, built once; refit() after vertices move).

Barycentric coordinates w = (w0, w1, w2) sum to 1 and the surface point of
face f is  w0 * V[F[f, 0]] + w1 * V[F[f, 1]] + w2 * V[F[f, 2]].
A ray hit's t is the ray parameter: point = origin + t * direction (the
distance when direction has unit length). Both sides of faces are hit;
rays through shared edges and vertices do not fall through.)doc");

  bvh.def(py::init<const Eigen::Ref<const Vertices>&, const Eigen::Ref<const Faces>&>(), py::arg("V").noconvert(),
          py::arg("F").noconvert(), py::call_guard<py::gil_scoped_release>(),
          "Builds the tree over V float64 (n, 3) and F int32 (m, 3), both C-contiguous.\n"
          "Raises ValueError for an index outside [0, n) or a non-finite position.");
  bvh.def(py::init([](const py::object& V, const py::object& F) -> TriangleBvh {
            require_vertices(V);
            require_faces(F);
            throw_unmatched("TriangleBvh");
          }),
          py::arg("V"), py::arg("F"));

  // One overload taking objects, so lists and other dtypes convert (an
  // Eigen::Vector3d overload plus a fallback would see the fallback match
  // first, in pybind11's no-conversion pass).
  bvh.def(
      "intersect",
      [](const TriangleBvh& self, const py::object& origin, const py::object& direction, double t_min,
         double t_max) -> py::object {
        const auto hit = self.intersect(to_vector3(origin, "origin"), to_vector3(direction, "direction"), t_min, t_max);
        if (!hit) return py::none();
        return py::make_tuple(hit->face, Eigen::Vector3d(hit->barycentric), hit->t);
      },
      py::arg("origin"), py::arg("direction"), py::arg("t_min") = 0.0, py::arg("t_max") = kInf,
      "Closest hit of origin + t * direction, t in [t_min, t_max]: None or\n"
      "(face: int, barycentric: float64 (3,), t: float). Ties go to the lowest face.");

  bvh.def(
      "intersect_many",
      [](const TriangleBvh& self, const Eigen::Ref<const Rays>& origins, const Eigen::Ref<const Rays>& directions,
         double t_min, double t_max) {
        geometry::RayHits hits;
        {
          py::gil_scoped_release release;
          hits = self.intersect_many(origins, directions, t_min, t_max);
        }
        return py::make_tuple(std::move(hits.face), std::move(hits.barycentric), std::move(hits.t));
      },
      py::arg("origins").noconvert(), py::arg("directions").noconvert(), py::arg("t_min") = 0.0,
      py::arg("t_max") = kInf,
      "intersect() for each row of origins and directions, float64 (k, 3) C-contiguous.\n"
      "Returns (face int32 (k,), -1 on a miss; barycentric float64 (k, 3), 0 on a miss;\n"
      "t float64 (k,), inf on a miss). Raises ValueError if the row counts differ.");
  bvh.def(
      "intersect_many",
      [](const TriangleBvh&, const py::object& origins, const py::object& directions, const py::object&,
         const py::object&) -> py::object {
        require_matrix<double>(origins, "origins", 3, "float64");
        require_matrix<double>(directions, "directions", 3, "float64");
        throw_unmatched("TriangleBvh.intersect_many");
      },
      py::arg("origins"), py::arg("directions"), py::arg("t_min") = 0.0, py::arg("t_max") = kInf);

  bvh.def(
      "closest_point",
      [](const TriangleBvh& self, const py::object& p, double max_distance) -> py::object {
        const auto c = self.closest_point(to_vector3(p, "p"), max_distance);
        if (!c) return py::none();
        return py::make_tuple(c->face, Eigen::Vector3d(c->barycentric), Eigen::Vector3d(c->point), c->distance);
      },
      py::arg("p"), py::arg("max_distance") = kInf,
      "Nearest surface point to p closer than max_distance: None or\n"
      "(face: int, barycentric: float64 (3,), point: float64 (3,), distance: float).");

  bvh.def("refit", &TriangleBvh::refit, py::arg("V").noconvert(), py::call_guard<py::gil_scoped_release>(),
          "Takes new positions V float64 (n, 3) for the same n vertices and faces and\n"
          "updates the boxes without rebuilding. Raises ValueError if n differs.");
  bvh.def(
      "refit",
      [](TriangleBvh&, const py::object& V) {
        require_vertices(V);
        throw_unmatched("TriangleBvh.refit");
      },
      py::arg("V"));

  bvh.def_property_readonly("num_faces", &TriangleBvh::num_faces);
  bvh.def_property_readonly("num_vertices", &TriangleBvh::num_vertices);
  bvh.def_property_readonly("num_nodes", &TriangleBvh::num_nodes);
  bvh.def_property_readonly("depth", &TriangleBvh::depth);
  bvh.def("__repr__", [](const TriangleBvh& self) {
    return "<TriangleBvh faces=" + std::to_string(self.num_faces()) + " nodes=" + std::to_string(self.num_nodes()) +
           " depth=" + std::to_string(self.depth()) + ">";
  });
}

// Mesh validation: the contract every mesh-taking function states.
void bind_validation(py::module_& m) {
  m.def(
      "validate_mesh",
      [](const VRef& V, const FRef& F, double degenerate_tolerance) {
        geometry::validate_mesh(V, F, degenerate_tolerance);
      },
      py::arg("V").noconvert(), py::arg("F").noconvert(),
      py::arg("degenerate_tolerance") = geometry::kDegenerateFaceTolerance,
      "Raise MeshError (a ValueError) unless (V, F) is an oriented manifold "
      "triangle mesh: non-empty, indices in range, finite coordinates, no "
      "degenerate face, every edge in <= 2 consistently oriented faces, no "
      "bowtie vertex. Loose vertices are allowed.");
  m.def(
      "degenerate_faces",
      [](const VRef& V, const FRef& F) { return geometry::degenerate_faces(V, F); },
      py::arg("V").noconvert(), py::arg("F").noconvert(),
      "Bool mask (m,): the faces validate_mesh refuses as degenerate (a repeated "
      "index, or 2 area <= 1e-12 longest edge^2 with finite corners). MeshError "
      "for an index out of range.");
  m.def(
      "degenerate_faces",
      [](const py::object& V, const py::object& F) -> py::object {
        require_vertices(V);
        require_faces(F);
        throw_unmatched("degenerate_faces");
      },
      py::arg("V"), py::arg("F"));
  m.def(
      "validate_mesh",
      [](const py::object& V, const py::object& F, const py::object&) {
        require_vertices(V);
        require_faces(F);
        throw_unmatched("validate_mesh");
      },
      py::arg("V"), py::arg("F"), py::arg("degenerate_tolerance") = py::none());
}

// Per-mesh operators: Laplacians, areas and normals.
void bind_mesh_operators(py::module_& m) {
  def_mesh_function(
      m, "cotan_laplacian",
      [](const VRef& V, const FRef& F) { return to_coo(geometry::cotan_laplacian(V, F)); },
      "Cotangent Laplacian as COO (rows, cols, values, shape). L[i, j] = "
      "(cot a + cot b) / 2 on edges (one cotangent on boundary edges), "
      "L[i, i] = -row sum: L is symmetric NEGATIVE semi-definite.");
  def_mesh_function(
      m, "bilaplacian",
      [](const VRef& V, const FRef& F) { return to_coo(geometry::bilaplacian(V, F)); },
      "Bending-energy matrix B = L^T M^+ L as COO (rows, cols, values, shape); "
      "E(T) = 1/2 trace(T^T B T) is the thesis' bending energy.");
  def_mesh_function(
      m, "mixed_voronoi_areas",
      [](const VRef& V, const FRef& F) { return geometry::mixed_voronoi_areas(V, F); },
      "Meyer et al. 2003 mixed Voronoi area per vertex, float64 (n,); sums to the "
      "surface area, 0 for loose vertices.");
  def_mesh_function(
      m, "vertex_normals",
      [](const VRef& V, const FRef& F) { return geometry::vertex_normals(V, F); },
      "Area-weighted unit vertex normals, float64 (n, 3); zero for loose vertices.");
  def_mesh_function(
      m, "face_normals",
      [](const VRef& V, const FRef& F) { return geometry::face_normals(V, F); },
      "Unit face normals, float64 (m, 3); zero for zero-area faces.");
}

// Polygons to triangles without zero-area ears.
void bind_triangulation(py::module_& m) {
  using IRef = Eigen::Ref<const Eigen::VectorXi>;
  m.def(
      "triangulate_polygons",
      [](const VRef& V, const IRef& corners, const IRef& sizes) {
        return geometry::triangulate_polygons(V, corners, sizes);
      },
      py::arg("V").noconvert(), py::arg("corners").noconvert(), py::arg("sizes").noconvert(),
      "Triangles (sum(sizes - 2), 3) int32 of corner indices (rows of corners) "
      "for polygons of sizes[p] >= 3 consecutive corners (vertex indices into V), "
      "clipped without zero-area triangles at collinear corners. MeshError for "
      "a bad vertex index or a non-finite vertex, ValueError for bad sizes.");
  m.def(
      "triangulate_polygons",
      [](const py::object& V, const py::object& corners, const py::object& sizes) -> py::object {
        require_vertices(V);
        require_index_vector(corners, "corners");
        require_index_vector(sizes, "sizes");
        throw_unmatched("triangulate_polygons");
      },
      py::arg("V"), py::arg("corners"), py::arg("sizes"));
}

// Generated test and primitive meshes.
void bind_generated_meshes(py::module_& m) {
  m.def("grid_mesh", [](int nx, int ny, double width, double height) {
        return to_tuple(geometry::grid_mesh(nx, ny, width, height));
      },
      py::arg("nx"), py::arg("ny"), py::arg("width") = 1.0, py::arg("height") = 1.0,
      "Planar (V, F) grid of nx x ny cells over [0, width] x [0, height] at z = 0; "
      "vertex (i, j) is row i + j * (nx + 1).");
  m.def("icosphere", [](int subdivisions) { return to_tuple(geometry::icosphere(subdivisions)); },
        py::arg("subdivisions"), "Unit icosphere (V, F): 10 * 4**s + 2 vertices.");
  m.def("uv_sphere", [](int segments, int rings) {
        return to_tuple(geometry::uv_sphere(segments, rings));
      },
      py::arg("segments"), py::arg("rings"),
      "Unit UV sphere (V, F) with one vertex per pole.");
}

// TriangleMesh and its connectivity queries.
void bind_triangle_mesh(py::module_& m) {
  py::class_<geometry::TriangleMesh>(m, "TriangleMesh",
                                     "Validated triangle mesh with connectivity queries.")
      .def(py::init([](const VRef& V, const FRef& F) { return geometry::TriangleMesh(V, F); }),
           py::arg("V").noconvert(), py::arg("F").noconvert(),
           "Validate (MeshError on failure) and build the halfedge structure.")
      .def(py::init([](const py::object& V, const py::object& F) -> geometry::TriangleMesh {
             require_vertices(V);
             require_faces(F);
             throw_unmatched("TriangleMesh");
           }),
           py::arg("V"), py::arg("F"))
      .def_property_readonly("num_vertices", &geometry::TriangleMesh::num_vertices)
      .def_property_readonly("num_faces", &geometry::TriangleMesh::num_faces)
      .def_property_readonly("num_edges", &geometry::TriangleMesh::num_edges)
      .def("edges", &geometry::TriangleMesh::edges,
           "Undirected edges (E, 2) int32, each row (a, b) with a < b, sorted.")
      .def("boundary_vertices", &geometry::TriangleMesh::boundary_vertices)
      .def("boundary_loops", &geometry::TriangleMesh::boundary_loops,
           "List of loops, each following the faces' edge direction.")
      .def("vertex_one_ring", &geometry::TriangleMesh::vertex_one_ring, py::arg("v"),
           "Neighbours of v counter-clockwise (boundary: from one boundary neighbour "
           "to the other).")
      .def("face_adjacency", &geometry::TriangleMesh::face_adjacency,
           "(m, 3) int32: face across edge (F[f, k], F[f, (k + 1) % 3]), or -1.")
      .def("is_boundary_vertex", &geometry::TriangleMesh::is_boundary_vertex, py::arg("v"))
      .def("is_loose_vertex", &geometry::TriangleMesh::is_loose_vertex, py::arg("v"));
}

}  // namespace

void bind_geometry(py::module_& m) {
  register_error<geometry::MeshError>(m, "MeshError", PyExc_ValueError);
  bind_picking(m);
  bind_validation(m);
  bind_mesh_operators(m);
  bind_triangulation(m);
  bind_generated_meshes(m);
  bind_triangle_mesh(m);
}

}  // namespace depict::python
