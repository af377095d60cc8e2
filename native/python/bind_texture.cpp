// Python bindings of depict/texture (thesis ch.1, direct texture placement),
// as the submodule depict_native.texture.
//
// Arrays, one dtype and layout per kind, C-contiguous; array arguments are
// Eigen::Ref with noconvert(), so a wrong dtype or layout raises ValueError
// (naming the shape and dtype received) instead of silently copying:
//   V       float64 (n, 3)    F        int32 (m, 3)
//   uv      float64 (n, 2)    screen   float64 (n, 2), NaN = not visible
//   pixels  float32 (h, w, 4) RGBA, row 0 = v = 0 (Blender Image.pixels), edited in place
// Surface points are (face, barycentric): a MESH face id and 3 weights.
// Results are NumPy copies.
//
// Errors: TextureError (a ValueError) with the C++ message and a `kind`
// attribute naming TextureError::Kind ("pick_outside_patch", "not_a_disk",
// "constraint_inside_glue", "duplicate_constraint", "too_many_constraints", ...).
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "array_checks.h"
#include "bindings.h"
#include "errors.h"
#include "depict/geometry/triangle_mesh.h"
#include "depict/texture/airbrush.h"
#include "depict/texture/bending_energy.h"
#include "depict/texture/deformation_session.h"
#include "depict/texture/errors.h"
#include "depict/texture/fold_repair.h"
#include "depict/texture/lscm.h"
#include "depict/texture/patch.h"
#include "depict/texture/placement.h"
#include "depict/texture/radius_widget.h"

namespace py = pybind11;

namespace depict::python {
namespace {

using namespace depict::texture;
using UvRef = Eigen::Ref<const TextureCoords>;
using FacesRef = Eigen::Ref<const Faces>;
using VerticesRef = Eigen::Ref<const Vertices>;
using IndexArray = Eigen::Matrix<int, Eigen::Dynamic, 1>;

void require_uv(py::handle obj, const char* name) { require_matrix<double>(obj, name, 2, "float64"); }

SurfacePoint point(int face, const Eigen::Vector3d& barycentric) { return {face, barycentric}; }

py::dict constraint_dict(const ConstraintInfo& c) {
  py::dict d;
  d["id"] = c.id;
  d["kind"] = c.kind;
  d["face"] = c.point.face;
  d["barycentric"] = Eigen::Vector3d(c.point.barycentric);
  d["texture_point"] = Eigen::Vector2d(c.texture_point);
  d["held_point"] = Eigen::Vector2d(c.held_point);
  d["clamped"] = c.clamped;
  return d;
}

RgbaImage rgba_view(const py::object& obj) {
  bool ok = py::isinstance<py::array_t<float>>(obj);
  py::array a;
  if (ok) {
    a = py::reinterpret_borrow<py::array>(obj);
    ok = a.ndim() == 3 && a.shape(2) == 4 && (a.flags() & py::array::c_style) && a.writeable();
  }
  if (!ok)
    throw py::value_error("pixels must be a writeable C-contiguous float32 array of shape (height, width, 4); got " +
                          describe(obj));
  return {static_cast<float*>(a.mutable_data()), static_cast<int>(a.shape(1)), static_cast<int>(a.shape(0))};
}


// Patches: their counts, extraction, growth and LSCM / free-boundary flattening (patch.h).
void bind_patches(py::module_& m) {
  py::class_<PatchTopology>(m, "PatchTopology", "Counts of a face set (patch.h).")
      .def_readonly("vertices", &PatchTopology::vertices)
      .def_readonly("edges", &PatchTopology::edges)
      .def_readonly("faces", &PatchTopology::faces)
      .def_readonly("components", &PatchTopology::components)
      .def_readonly("boundary_loops", &PatchTopology::boundary_loops)
      .def_property_readonly("euler_characteristic", &PatchTopology::euler_characteristic)
      .def_property_readonly("is_disk", &PatchTopology::is_disk);
  m.def("patch_topology", [](const FacesRef& F) { return patch_topology(F); }, py::arg("F").noconvert());
  m.def("patch_topology", [](const py::object& F) -> PatchTopology {
        require_faces(F);
        throw_unmatched("patch_topology");
      }, py::arg("F"));

  py::class_<Patch>(m, "Patch", "A disk-like set of mesh faces with local indices (patch.h).")
      .def_property_readonly("faces", [](const Patch& p) { return IndexArray(p.faces); },
                             "int32 (#PF,): mesh face ids, ascending")
      .def_property_readonly("vertices", [](const Patch& p) { return IndexArray(p.vertices); },
                             "int32 (#PV,): mesh vertex id of each local vertex")
      .def_property_readonly("V", [](const Patch& p) { return p.V; }, "float64 (#PV, 3)")
      .def_property_readonly("F", [](const Patch& p) { return p.F; }, "int32 (#PF, 3) local indices")
      .def_property_readonly("boundary", [](const Patch& p) {
        return IndexArray(Eigen::Map<const IndexArray>(p.boundary.data(), static_cast<Eigen::Index>(p.boundary.size())));
      }, "int32: local ids of the boundary loop in order")
      .def_property_readonly("num_vertices", &Patch::num_vertices)
      .def_property_readonly("num_faces", &Patch::num_faces)
      .def("local_face", &Patch::local_face, py::arg("mesh_face"), "Row of F for a mesh face, or -1.");

  m.def("extract_patch", &extract_patch, py::arg("mesh"), py::arg("faces"),
        "Patch of the given mesh faces; TextureError(kind='not_a_disk') unless they form a disk.");
  m.def("grow_disk_patch",
        [](const geometry::TriangleMesh& mesh, int face, const Eigen::Vector3d& bary, double radius) {
          return grow_disk_patch(mesh, point(face, bary), radius);
        },
        py::arg("mesh"), py::arg("face"), py::arg("barycentric"), py::arg("radius"),
        "Disk-like patch reaching about `radius` (edge distance) around a surface point.");

  // ---- parameterization and placement
  m.def("lscm",
        [](const VerticesRef& V, const FacesRef& F, const std::vector<int>& boundary, int pin_a, int pin_b) {
          return lscm(V, F, boundary, pin_a, pin_b);
        },
        py::arg("V").noconvert(), py::arg("F").noconvert(), py::arg("boundary"), py::arg("pin_a"), py::arg("pin_b"),
        "Plain least-squares conformal map with two boundary pins (no fold repair), float64 (n, 2).");
  m.def("free_boundary_parameterization",
        [](const VerticesRef& V, const FacesRef& F, const std::vector<int>& boundary) {
          return free_boundary_parameterization(V, F, boundary);
        },
        py::arg("V").noconvert(), py::arg("F").noconvert(), py::arg("boundary"),
        "LSCM / natural-boundary conformal map, float64 (n, 2) in mesh units.");
  m.def("free_boundary_parameterization",
        [](const py::object& V, const py::object& F, const py::object&) -> TextureCoords {
          require_vertices(V);
          require_faces(F);
          throw_unmatched("free_boundary_parameterization");
        },
        py::arg("V"), py::arg("F"), py::arg("boundary"));
}

// Placement (placement.h) and the fold checks of a texture map.
void bind_placement(py::module_& m) {
  py::class_<TexturePlacement>(m, "TexturePlacement", "Result of place_texture (placement.h).")
      .def_readonly("patch", &TexturePlacement::patch)
      .def_property_readonly("param", [](const TexturePlacement& t) { return t.param; })
      .def_property_readonly("uv", [](const TexturePlacement& t) { return t.uv; })
      .def_readonly("texture_inside", &TexturePlacement::texture_inside)
      .def_readonly("radius", &TexturePlacement::radius)
      .def_readonly("attempts", &TexturePlacement::attempts)
      .def_readonly("shrunk", &TexturePlacement::shrunk,
                    "the image needed a patch with a hole or a handle: the patch is the largest disk grown, "
                    "the image clipped")
      .def_readonly("limit", &TexturePlacement::limit, "why and where the patch stopped (when shrunk)")
      .def_readonly("trimmed", &TexturePlacement::trimmed,
                    "faces mapped over PATCH_REACH image sizes past the image were cut from the patch");
  m.attr("PATCH_REACH") = kPatchReach;
  m.def("place_texture",
        [](const geometry::TriangleMesh& mesh, int face, const Eigen::Vector3d& bary, double height, double aspect,
           const Eigen::Vector3d& up, double margin) {
          TexturePlacementRequest r;
          r.center = point(face, bary);
          r.height = height;
          r.aspect = aspect;
          r.up = up;
          r.margin = margin;
          return place_texture(mesh, r);
        },
        py::arg("mesh"), py::arg("face"), py::arg("barycentric"), py::arg("height"), py::arg("aspect") = 1.0,
        py::arg("up") = Eigen::Vector3d::UnitZ(), py::arg("margin") = 0.05,
        "Grow a disk patch until an image `height` mesh units tall (width = aspect * height) fits, "
        "parameterize it, centre the image on the surface point with +v along `up`.");
  m.def("place_two_points",
        [](const Patch& patch, const UvRef& param, int face1, const Eigen::Vector3d& bary1, const Eigen::Vector2d& uv1,
           int face2, const Eigen::Vector3d& bary2, const Eigen::Vector2d& uv2, double aspect) {
          return place_two_points(patch, param, point(face1, bary1), uv1, point(face2, bary2), uv2, aspect);
        },
        py::arg("patch"), py::arg("param").noconvert(), py::arg("face1"), py::arg("barycentric1"), py::arg("uv1"),
        py::arg("face2"), py::arg("barycentric2"), py::arg("uv2"), py::arg("aspect") = 1.0,
        "Two-point similarity placement: texture point uv1 on surface point 1, uv2 on point 2.");
  m.def("place_two_points",
        [](const py::object&, const py::object& param, const py::args&, const py::kwargs&) -> TextureCoords {
          require_uv(param, "param");
          throw_unmatched("place_two_points");
        },
        py::arg("patch"), py::arg("param"));
  m.def("texture_inside_patch", [](const Patch& p, const UvRef& uv) { return texture_inside_patch(p, uv); },
        py::arg("patch"), py::arg("uv").noconvert(), "True if the image [0, 1]^2 lies inside the patch.");
  m.def("texture_inside_patch", [](const py::object&, const py::object& uv) -> bool {
        require_uv(uv, "uv");
        throw_unmatched("texture_inside_patch");
      }, py::arg("patch"), py::arg("uv"));
  m.def("flipped_triangles",
        [](const FacesRef& F, const UvRef& uv) {
          const std::vector<int> f = flipped_triangles(F, uv);
          return IndexArray(Eigen::Map<const IndexArray>(f.data(), static_cast<Eigen::Index>(f.size())));
        },
        py::arg("F").noconvert(), py::arg("uv").noconvert(), "int32 rows of F whose texture triangle has signed area <= 0 (or NaN).");
  m.def("count_flipped_triangles", [](const FacesRef& F, const UvRef& uv) { return count_flipped_triangles(F, uv); },
        py::arg("F").noconvert(), py::arg("uv").noconvert(), "Texture triangles with signed area <= 0 (or NaN).");
  m.def("count_flipped_triangles", [](const py::object& F, const py::object& uv) -> int {
        require_faces(F);
        require_uv(uv, "uv");
        throw_unmatched("count_flipped_triangles");
      }, py::arg("F"), py::arg("uv"));
}

// The radius widget's faces and the transparency airbrush (airbrush.h).
void bind_airbrush(py::module_& m) {
  m.def("faces_under_circle",
        [](const UvRef& screen, const FacesRef& F, const Eigen::Vector2d& center, double radius) {
          const std::vector<int> f = faces_under_circle(screen, F, center, radius);
          return IndexArray(Eigen::Map<const IndexArray>(f.data(), static_cast<Eigen::Index>(f.size())));
        },
        py::arg("screen").noconvert(), py::arg("F").noconvert(), py::arg("center"), py::arg("radius"),
        "int32 ids of the faces crossed by the screen circle (the radius widget's glue ring).");
  m.def("faces_under_circle", [](const py::object& screen, const py::object& F, const py::object&,
                                 const py::object&) -> IndexArray {
        require_uv(screen, "screen");
        require_faces(F);
        throw_unmatched("faces_under_circle");
      }, py::arg("screen"), py::arg("F"), py::arg("center"), py::arg("radius"));
  m.def("airbrush_falloff", &airbrush_falloff, py::arg("s"), "1 - 1/(2 - s)^2 for s < 1, else 0.");
  m.def("airbrush_dab",
        [](const py::object& pixels, const Eigen::Matrix<double, 3, 2>& uv_triangle,
           const Eigen::Matrix<double, 3, 2>& screen_triangle, const Eigen::Vector2d& center, double radius,
           double flow) {
          const RgbaImage image = rgba_view(pixels);
          const TextureToScreen map = TextureToScreen::from_triangle(uv_triangle, screen_triangle);
          const TexelRect r = airbrush_dab(image, map, center, radius, flow);
          return py::make_tuple(r.x0, r.y0, r.x1, r.y1);
        },
        py::arg("pixels"), py::arg("uv_triangle"), py::arg("screen_triangle"), py::arg("center"), py::arg("radius"),
        py::arg("flow"),
        "Transparency airbrush, in place on pixels' alpha; the picked triangle's uv and screen corners "
        "(3, 2) give the texture-to-screen map. Returns the visited texel rect (x0, y0, x1, y1).");
}

// One texture's deformation state (deformation_session.h).
void bind_deformation_session(py::module_& m) {
  py::class_<DeformationSession>(m, "DeformationSession",
                                 "One texture's deformation state with one factorization (deformation_session.h).")
      .def(py::init([](const Patch& patch, const UvRef& rest_uv, DeformationEnergy energy, RestMetric metric,
                       int repair_iterations, int release_repair_iterations, int repair_descent_steps) {
             SessionOptions o;
             o.energy = energy;
             o.metric = metric;
             o.repair_iterations = repair_iterations;
             o.release_repair_iterations = release_repair_iterations;
             o.repair_descent_steps = repair_descent_steps;
             return DeformationSession(patch, rest_uv, o);
           }),
           py::arg("patch"), py::arg("rest_uv").noconvert(), py::arg("energy") = DeformationEnergy::kBending,
           py::arg("metric") = SessionOptions{}.metric, py::arg("repair_iterations") = SessionOptions{}.repair_iterations,
           py::arg("release_repair_iterations") = SessionOptions{}.release_repair_iterations,
           py::arg("repair_descent_steps") = SessionOptions{}.repair_descent_steps,
           "metric: TEXTURE (default: the rest texture's own cotangents and areas) or SURFACE (the 3D patch's); "
           "repair_iterations: fold-repair Newton steps per update while the linear solve folds (0: off); "
           "repair_descent_steps: of those, the steps toward the energy's minimum once the constraints are "
           "reached; release_repair_iterations: on release().")
      .def(py::init([](const py::object&, const py::object& rest_uv, const py::object&,
                       const py::object&) -> DeformationSession {
             require_uv(rest_uv, "rest_uv");
             throw_unmatched("DeformationSession");
           }),
           py::arg("patch"), py::arg("rest_uv"), py::arg("energy") = py::none(), py::arg("metric") = py::none())
      .def("add_constraint",
           [](DeformationSession& s, int face, const Eigen::Vector3d& bary, const py::object& texture_point,
              ConstraintKind kind) {
             if (texture_point.is_none()) return s.add_constraint(point(face, bary), kind);
             return s.add_constraint(point(face, bary), texture_point.cast<Eigen::Vector2d>(), kind);
           },
           py::arg("face"), py::arg("barycentric"), py::arg("texture_point") = py::none(),
           py::arg("kind") = ConstraintKind::kLive,
           "Pin texture_point (default: the uv under the point, a grab) to the surface point; returns its id.")
      .def("move_constraint",
           [](DeformationSession& s, ConstraintId id, int face, const Eigen::Vector3d& bary) {
             s.move_constraint(id, point(face, bary));
           },
           py::arg("id"), py::arg("face"), py::arg("barycentric"))
      .def("move_constraints",
           [](DeformationSession& s, const std::vector<ConstraintId>& ids, const std::vector<int>& faces,
              const std::vector<Eigen::Vector3d>& barys) {
             if (faces.size() != ids.size() || barys.size() != ids.size())
               throw py::value_error("move_constraints: ids, faces and barycentrics need the same length; got " +
                                     std::to_string(ids.size()) + ", " + std::to_string(faces.size()) + ", " +
                                     std::to_string(barys.size()));
             std::vector<SurfacePoint> pts;
             for (std::size_t i = 0; i < ids.size(); ++i) pts.push_back(point(faces[i], barys[i]));
             s.move_constraints(ids, pts);
           },
           py::arg("ids"), py::arg("faces"), py::arg("barycentrics"))
      .def("set_texture_point", &DeformationSession::set_texture_point, py::arg("id"), py::arg("texture_point"))
      .def("release", &DeformationSession::release, py::arg("id"), "Live constraint -> pushpin.")
      .def("pin", &DeformationSession::release, py::arg("id"), "Same as release().")
      .def("remove_constraint", &DeformationSession::remove_constraint, py::arg("id"))
      .def("constraints",
           [](const DeformationSession& s) {
             py::list out;
             for (const auto& c : s.constraints()) out.append(constraint_dict(c));
             return out;
           })
      .def_property_readonly("num_constraints", &DeformationSession::num_constraints)
      .def("glue",
           [](DeformationSession& s, const std::vector<int>& faces, const py::object& at_uv,
              const py::object& frozen_bending) {
             std::vector<ConstraintId> absorbed;
             TextureCoords uv, frozen;
             if (!at_uv.is_none()) {
               require_uv(at_uv, "at_uv");
               uv = at_uv.cast<Eigen::Ref<const TextureCoords>>();
             }
             if (!frozen_bending.is_none()) {
               require_uv(frozen_bending, "frozen_bending");
               frozen = frozen_bending.cast<Eigen::Ref<const TextureCoords>>();
             }
             const GlueId id = s.glue(faces, &absorbed, at_uv.is_none() ? nullptr : &uv,
                                      frozen_bending.is_none() ? nullptr : &frozen);
             return py::make_tuple(id, absorbed);
           },
           py::arg("faces"), py::arg("at_uv") = py::none(), py::arg("frozen_bending") = py::none(),
           "Glue the vertices of these mesh faces at their current texture coordinates (or at at_uv, "
           "(#PV, 2), when restoring), freezing the new glued vertices' bending values at that state "
           "(or at frozen_bending, (#PV, 2), as frozen_bending() returned them); returns (glue id, "
           "absorbed pushpin ids).")
      .def("unglue", &DeformationSession::unglue, py::arg("id"))
      .def("glued_mask", [](const DeformationSession& s) { return to_bool_array(s.glued_mask()); })
      .def("glue_ids", &DeformationSession::glue_ids)
      .def("make_plastic", &DeformationSession::make_plastic)
      .def("uv", [](const DeformationSession& s) { return s.uv(); }, "float64 (#PV, 2) current texture coordinates")
      .def("rest_uv", [](const DeformationSession& s) { return s.rest_uv(); })
      .def("frozen_bending", [](const DeformationSession& s) { return s.frozen_bending(); },
           "float64 (#PV, 2): bending values frozen on glued vertices")
      .def("uv_at",
           [](const DeformationSession& s, int face, const Eigen::Vector3d& bary) {
             return Eigen::Vector2d(s.uv_at(point(face, bary)));
           },
           py::arg("face"), py::arg("barycentric"))
      .def_property_readonly("metric", &DeformationSession::metric)
      .def_property_readonly("patch", &DeformationSession::patch)
      .def_property_readonly("plastic_conversions", &DeformationSession::plastic_conversions)
      .def("residual", &DeformationSession::residual, "relative residual at the held points")
      .def("flipped_faces",
           [](const DeformationSession& s) {
             IndexArray out(static_cast<Eigen::Index>(0));
             const std::vector<int> local = s.flipped_faces();
             out.resize(static_cast<Eigen::Index>(local.size()));
             for (std::size_t i = 0; i < local.size(); ++i) out(static_cast<Eigen::Index>(i)) = s.patch().faces(local[i]);
             return out;
           },
           "int32: MESH face ids of the flipped texture triangles of uv() (for the overlay; empty unless the "
           "texture had no fold-free start)")
      .def_property_readonly("clamped", &DeformationSession::clamped,
                             "True if fold repair holds a constraint short of its texture point (the last "
                             "fold-free position); constraints() gives held_point and clamped per constraint")
      .def("fold_report",
           [](const DeformationSession& s) {
             const FoldReport& r = s.fold_report();
             py::dict d;
             d["linear_flips"] = r.linear_flips;
             d["repaired"] = r.repaired;
             d["converged"] = r.converged;
             d["iterations"] = r.iterations;
             d["region_vertices"] = r.region_vertices;
             d["clamped"] = s.clamped();
             d["flipped"] = static_cast<int>(s.flipped_faces().size());
             return d;
           },
           "the last update's fold repair: linear_flips (of the linear solve), repaired, converged, "
           "iterations, region_vertices, clamped, flipped (of uv())")
      .def_property_readonly("factorizations", [](const DeformationSession& s) { return s.solver().factorizations(); })
      .def_property_readonly("column_solves", [](const DeformationSession& s) { return s.solver().column_solves(); },
                             "constraint columns (re)computed, by a solve or from cached unit columns")
      .def_property_readonly("factor_solves", [](const DeformationSession& s) { return s.solver().factor_solves(); },
                             "right-hand sides solved with the factorization (unit columns and direct rows)")
      .def_property(
          "column_cache_budget", [](const DeformationSession& s) { return s.solver().column_cache().budget(); },
          [](DeformationSession& s, std::size_t bytes) { s.set_column_cache_budget(bytes); },
          "bytes kept for cached unit columns (8 per patch vertex each); never changes a result")
      .def("clear_column_cache", &DeformationSession::clear_column_cache,
           "drop the cached unit columns (frees their memory; later moves solve them again)");
}

}  // namespace

void bind_texture(py::module_& parent) {
  py::module_ m = parent.def_submodule(
      "texture", "Direct texture placement (thesis ch.1): patches, LSCM placement, SMW deformation, airbrush.");

  register_error<TextureError>(m, "TextureError", PyExc_ValueError);

  py::enum_<DeformationEnergy>(m, "DeformationEnergy")
      .value("BENDING", DeformationEnergy::kBending)
      .value("HARMONIC", DeformationEnergy::kHarmonic);
  py::enum_<ConstraintKind>(m, "ConstraintKind")
      .value("LIVE", ConstraintKind::kLive)
      .value("PUSHPIN", ConstraintKind::kPushpin);
  py::enum_<RestMetric>(m, "RestMetric").value("SURFACE", RestMetric::kSurface).value("TEXTURE", RestMetric::kTexture);

  bind_patches(m);
  bind_placement(m);
  bind_airbrush(m);
  bind_deformation_session(m);
}

}  // namespace depict::python
