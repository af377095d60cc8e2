// Python bindings of the native solvers' query side: TriangleBvh picking
// and closest-point queries (depict/geometry/bvh.h), and the thread limits
// of the libraries under CHOLMOD (depict/solver/thread_limits.h).
//
// Arrays follow bind_geometry.cpp: V float64 (n, 3) and F int32 (m, 3), both
// C-contiguous, taken without copies (Eigen::Ref + noconvert); ray batches
// are float64 (k, 3) C-contiguous the same way. Single points and
// directions are anything NumPy reads as 3 floats. A wrong dtype, shape or
// layout raises ValueError naming what was received (array_checks.h).
#include <limits>
#include <string>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "array_checks.h"
#include "bindings.h"
#include "depict/geometry/bvh.h"
#include "depict/solver/thread_limits.h"

namespace py = pybind11;

namespace depict::python {
namespace {

using geometry::Faces;
using geometry::Rays;
using geometry::TriangleBvh;
using geometry::Vertices;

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

void bind_thread_limits(py::module_& m) {
  m.def("blas_threads", &solver::blas_threads,
        "The BLAS thread count under CHOLMOD, or 0 when the loaded BLAS does not say (netlib).");
  m.def("set_blas_threads", &solver::set_blas_threads, py::arg("threads"),
        "Sets the BLAS thread count (>= 1); False when the loaded BLAS has no thread control.");
  m.def("openmp_max_threads", &solver::openmp_max_threads,
        "The calling thread's OpenMP team limit in the loaded libgomp, or 0 without it.");
}

}  // namespace

void bind_solver(py::module_& m) {
  bind_picking(m);
  bind_thread_limits(m);
}

}  // namespace depict::python
