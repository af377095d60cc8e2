// Python bindings of depict/geometry: validation, Laplacian, areas, normals,
// primitives and TriangleMesh connectivity.
//
// Array conventions (types.h): V float64 (n, 3), F int32 (m, 3), both
// C-contiguous. They are taken without copies (Eigen::Ref + noconvert); any
// other dtype, shape or layout raises ValueError (array_checks.h). Sparse
// matrices come back scipy-free as COO triplets
//   (rows int32 (nnz,), cols int32 (nnz,), values float64 (nnz,), shape (n, n)),
// usable as scipy.sparse.coo_array((values, (rows, cols)), shape=shape);
// entries are unique per (row, col) and may include explicit zeros.
#include <cstdint>
#include <vector>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "array_checks.h"
#include "bindings.h"
#include "depict/geometry/laplacian.h"
#include "depict/geometry/normals.h"
#include "depict/geometry/primitives.h"
#include "depict/geometry/triangle_mesh.h"

namespace py = pybind11;

namespace depict::python {
namespace {

using geometry::Faces;
using geometry::Vertices;
using VRef = Eigen::Ref<const Vertices>;
using FRef = Eigen::Ref<const Faces>;

py::tuple to_coo(const geometry::SparseMatrix& A) {
  const auto nnz = static_cast<py::ssize_t>(A.nonZeros());
  py::array_t<std::int32_t> rows(nnz), cols(nnz);
  py::array_t<double> values(nnz);
  auto r = rows.mutable_unchecked<1>();
  auto c = cols.mutable_unchecked<1>();
  auto v = values.mutable_unchecked<1>();
  py::ssize_t k = 0;
  for (Eigen::Index j = 0; j < A.outerSize(); ++j) {
    for (geometry::SparseMatrix::InnerIterator it(A, j); it; ++it, ++k) {
      r(k) = static_cast<std::int32_t>(it.row());
      c(k) = static_cast<std::int32_t>(it.col());
      v(k) = it.value();
    }
  }
  return py::make_tuple(rows, cols, values, py::make_tuple(A.rows(), A.cols()));
}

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

}  // namespace

void bind_geometry(py::module_& m) {
  // MeshError subclasses ValueError and keeps the C++ message.
  py::register_exception<geometry::MeshError>(m, "MeshError", PyExc_ValueError);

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
      "validate_mesh",
      [](const py::object& V, const py::object& F, const py::object&) {
        require_vertices(V);
        require_faces(F);
        throw_unmatched("validate_mesh");
      },
      py::arg("V"), py::arg("F"), py::arg("degenerate_tolerance") = py::none());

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

}  // namespace depict::python
