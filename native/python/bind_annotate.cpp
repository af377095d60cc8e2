// Python bindings of depict/annotate (thesis ch.3, structured annotations),
// as the submodule depict_native.annotate.
//
// Every C++ plain-data struct is a Python class with the same fields;
// construct it with keyword arguments (View(width=800, height=600,
// pixel_size=0.01)) or set fields one by one. Array fields and arguments
// are NumPy arrays with one dtype and layout per kind, checked at the
// boundary (ValueError naming what was received):
//   points   float64 (n, 2)  strokes, 2D spines, cross-sections, outlines
//   vertices float64 (n, 3)  3D spines, mesh vertices, frames
//   faces    int32 (m, 3)
//   vectors  float64 (n,)    per-sample scale, tilt, t
// Getters return copies; list fields (handles, annotations) are copies
// too, so assign the whole list (spec.tilt_handles = [...]) rather than
// mutating the returned one.
//
// Errors: AnnotateError (a ValueError) with the C++ message and a `kind`
// attribute naming AnnotateError::Kind ("stroke_too_short",
// "self_intersecting_spine", "degenerate_ellipse", "cyclic_connections",
// "missing_primitive", ...).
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
#include "depict/annotate/blend.h"
#include "depict/annotate/cross_section.h"
#include "depict/annotate/curve_editing.h"
#include "depict/annotate/cylinder.h"
#include "depict/annotate/ellipsoid.h"
#include "depict/annotate/model.h"
#include "depict/annotate/polyline.h"
#include "depict/annotate/stroke_width.h"
#include "depict/annotate/surface.h"
#include "depict/annotate/view.h"

namespace py = pybind11;

namespace depict::python {
namespace {

using namespace depict::annotate;

// ---- boundary conversions

void require_vector(py::handle obj, const char* name) {
  bool ok = py::isinstance<py::array_t<double>>(obj);
  if (ok) {
    const auto a = py::reinterpret_borrow<py::array>(obj);
    ok = a.ndim() == 1 && (a.flags() & py::array::c_style);
  }
  if (!ok) {
    throw py::value_error(std::string(name) + " must be a C-contiguous float64 array of shape (n,); got " +
                          describe(obj));
  }
}

// Coordinates are bounded like every length of the core (kMaxMagnitude):
// NaN and inf are refused where they are used, with the function's name.
Points2 to_points(py::handle obj, const char* name) {
  require_matrix<double>(obj, name, 2, "float64");
  Points2 P = obj.cast<Points2>();
  if (P.allFinite()) require_moderate(P, name);
  return P;
}
Vertices to_vertices(py::handle obj, const char* name) {
  require_vertices(obj, name);
  Vertices V = obj.cast<Vertices>();
  if (V.allFinite()) require_moderate(V, name);
  return V;
}
Faces to_faces(py::handle obj, const char* name) {
  require_faces(obj, name);
  return obj.cast<Faces>();
}
Eigen::VectorXd to_vector(py::handle obj, const char* name) {
  require_vector(obj, name);
  Eigen::VectorXd v = obj.cast<Eigen::VectorXd>();
  if (v.allFinite()) require_moderate(v, name);
  return v;
}

// Array-valued fields: getter returns a copy, setter checks dtype and shape.
template <typename T, typename C>
void points_field(C& cls, const char* name, Points2 T::*member) {
  cls.def_property(
      name, [member](const T& self) { return self.*member; },
      [member, name](T& self, const py::object& v) { self.*member = to_points(v, name); });
}
template <typename T, typename C>
void vertices_field(C& cls, const char* name, Vertices T::*member) {
  cls.def_property(
      name, [member](const T& self) { return self.*member; },
      [member, name](T& self, const py::object& v) { self.*member = to_vertices(v, name); });
}
template <typename T, typename C>
void faces_field(C& cls, const char* name, Faces T::*member) {
  cls.def_property(
      name, [member](const T& self) { return self.*member; },
      [member, name](T& self, const py::object& v) { self.*member = to_faces(v, name); });
}
template <typename T, typename C>
void vector_field(C& cls, const char* name, Eigen::VectorXd T::*member) {
  cls.def_property(
      name, [member](const T& self) { return self.*member; },
      [member, name](T& self, const py::object& v) { self.*member = to_vector(v, name); });
}

// A class constructible with keyword arguments naming its fields.
template <typename T>
py::class_<T> plain_class(py::module_& m, const char* name, const char* doc) {
  py::class_<T> cls(m, name, doc);
  cls.def(py::init([](const py::kwargs& kwargs) {
    T value{};
    py::object self = py::cast(value);
    for (const auto& item : kwargs) {
      const std::string key = py::str(item.first);
      if (!py::hasattr(self, key.c_str())) {
        throw py::type_error(std::string(py::str(py::type::handle_of(self).attr("__name__"))) +
                             " has no field '" + key + "'");
      }
      self.attr(key.c_str()) = item.second;
    }
    return self.cast<T>();
  }));
  return cls;
}

// Free function taking a points array first: checked, then converted.
template <typename R, typename... Args>
auto with_points(R (*fn)(const Points2&, Args...), const char* name) {
  return [fn, name](const py::object& P, Args... args) { return fn(to_points(P, name), args...); };
}

// Views (view.h) and polylines (polyline.h).
void bind_view_and_polylines(py::module_& m) {
  plain_class<View>(m, "View", "Orthographic image: pixels <-> world xy (view.h).")
      .def_readwrite("width", &View::width)
      .def_readwrite("height", &View::height)
      .def_readwrite("pixel_size", &View::pixel_size);
  m.def("view_width", &view_width, py::arg("view"));
  m.def("image_to_world", [](const View& v, const py::object& P) { return image_to_world(v, to_points(P, "pixels")); },
        py::arg("view"), py::arg("pixels"), "(n, 2) pixel positions -> world xy.");
  m.def("world_to_image", [](const View& v, const py::object& P) { return world_to_image(v, to_points(P, "world")); },
        py::arg("view"), py::arg("world"));
  m.def("polyline_length", with_points(&polyline_length, "P"), py::arg("P"));
  m.def(
      "resample_polyline",
      [](const py::object& P, long long n) { return resample_polyline(to_points(P, "P"), require_count(n, "n")); },
      py::arg("P"), py::arg("n"));
  m.def(
      "smooth_polyline",
      [](const py::object& P, long long iterations) {
        return smooth_polyline(to_points(P, "P"), require_count(iterations, "iterations"));
      },
      py::arg("P"), py::arg("iterations"));
  m.def("polyline_self_intersects", with_points(&polyline_self_intersects, "P"), py::arg("P"));
  m.def(
      "closest_point_on_polyline",
      [](const py::object& P, const Eigen::Vector2d& q) {
        const PolylinePoint c = closest_point_on_polyline(to_points(P, "P"), q);
        py::dict d;
        d["t"] = c.t;
        d["point"] = c.point;
        d["distance"] = c.distance;
        d["segment"] = c.segment;
        return d;
      },
      py::arg("P"), py::arg("q"), "{'t', 'point', 'distance', 'segment'} of the point of P nearest q.");
}

// Cross-sections (cross_section.h).
void bind_cross_sections(py::module_& m) {
  auto cs = plain_class<CrossSection>(m, "CrossSection", "Normalised closed cross-section (cross_section.h).");
  points_field(cs, "points", &CrossSection::points);
  m.def("normalize_cross_section", with_points(&normalize_cross_section, "drawn"), py::arg("drawn"));
  m.def(
      "palette_cross_section",
      [](CrossSectionShape shape, long long points) {
        return palette_cross_section(shape, require_count(points, "points"));
      },
      py::arg("shape"), py::arg("points") = 64);
  m.def(
      "cross_section_radii",
      [](const CrossSection& section, long long segments) {
        return cross_section_radii(section, require_count(segments, "segments"));
      },
      py::arg("section"), py::arg("segments"));
}

// Generalized cylinders (cylinder.h): what the user edits, and the solved cylinder.
void bind_cylinders(py::module_& m) {
  plain_class<ScaleHandle>(m, "ScaleHandle", "")
      .def_readwrite("t", &ScaleHandle::t)
      .def_readwrite("scale", &ScaleHandle::scale);
  plain_class<TiltHandle>(m, "TiltHandle", "")
      .def_readwrite("t", &TiltHandle::t)
      .def_readwrite("angle", &TiltHandle::angle);
  plain_class<DirectorHandle>(m, "DirectorHandle", "")
      .def_readwrite("t", &DirectorHandle::t)
      .def_readwrite("angle", &DirectorHandle::angle);
  plain_class<SectionKey>(m, "SectionKey", "")
      .def_readwrite("t", &SectionKey::t)
      .def_readwrite("shape", &SectionKey::shape);
  auto spec = plain_class<CylinderSpec>(m, "CylinderSpec", "What the user edits on a generalized cylinder (cylinder.h).");
  points_field(spec, "spine", &CylinderSpec::spine);
  spec.def_readwrite("scale_handles", &CylinderSpec::scale_handles)
      .def_readwrite("tilt_handles", &CylinderSpec::tilt_handles)
      .def_readwrite("director_handles", &CylinderSpec::director_handles)
      .def_readwrite("sections", &CylinderSpec::sections)
      .def_readwrite("cap_start", &CylinderSpec::cap_start)
      .def_readwrite("cap_end", &CylinderSpec::cap_end)
      .def_readwrite("depth", &CylinderSpec::depth);
  plain_class<CylinderOptions>(m, "CylinderOptions", "")
      .def_readwrite("spine_samples", &CylinderOptions::spine_samples)
      .def_readwrite("default_scale_fraction", &CylinderOptions::default_scale_fraction)
      .def_readwrite("min_stroke_length_px", &CylinderOptions::min_stroke_length_px)
      .def_readwrite("smoothing_iterations", &CylinderOptions::smoothing_iterations);
  auto gc = plain_class<GeneralizedCylinder>(m, "GeneralizedCylinder", "Solved per-sample cylinder (cylinder.h).");
  vertices_field(gc, "spine", &GeneralizedCylinder::spine);
  vector_field(gc, "t", &GeneralizedCylinder::t);
  vector_field(gc, "scale", &GeneralizedCylinder::scale);
  vector_field(gc, "tilt", &GeneralizedCylinder::tilt);
  vector_field(gc, "director_angle", &GeneralizedCylinder::director_angle);
  vertices_field(gc, "tangent", &GeneralizedCylinder::tangent);
  vertices_field(gc, "director", &GeneralizedCylinder::director);
  vertices_field(gc, "binormal", &GeneralizedCylinder::binormal);
  gc.def_readwrite("sections", &GeneralizedCylinder::sections)
      .def_readwrite("cap_start", &GeneralizedCylinder::cap_start)
      .def_readwrite("cap_end", &GeneralizedCylinder::cap_end);

  m.def(
      "cylinder_from_stroke",
      [](const py::object& stroke, const View& view, const CylinderOptions& o) {
        return cylinder_from_stroke(to_points(stroke, "stroke_px"), view, o);
      },
      py::arg("stroke_px"), py::arg("view"), py::arg("options") = CylinderOptions{},
      "New cylinder from a spine stroke in pixels with the thesis defaults.");
  m.def("validate_cylinder", &validate_cylinder, py::arg("spec"));
  m.def("solve_cylinder", &solve_cylinder, py::arg("spec"));
  m.def("cylinder_scale_at", &cylinder_scale_at, py::arg("spec"), py::arg("t"));
  m.def("cylinder_director_angle_at", &cylinder_director_angle_at, py::arg("spec"), py::arg("t"));
  m.def("cylinder_tilt_at", &cylinder_tilt_at, py::arg("cylinder"), py::arg("t"));
  m.def("cylinder_spine_point", &cylinder_spine_point, py::arg("cylinder"), py::arg("t"));
  m.def("cylinder_spine_length", &cylinder_spine_length, py::arg("cylinder"));
  m.def(
      "cylinder_section_radii",
      [](const GeneralizedCylinder& cylinder, int sample, long long segments) {
        return cylinder_section_radii(cylinder, sample, require_count(segments, "segments"));
      },
      py::arg("cylinder"), py::arg("sample"), py::arg("segments"));
  m.def(
      "cross_section_curve",
      [](const GeneralizedCylinder& cylinder, double t, long long n) {
        return cross_section_curve(cylinder, t, require_count(n, "n"));
      },
      py::arg("cylinder"), py::arg("t"), py::arg("n"));
  m.def(
      "cross_section_projection",
      [](const GeneralizedCylinder& cylinder, double t, long long n) {
        return cross_section_projection(cylinder, t, require_count(n, "n"));
      },
      py::arg("cylinder"), py::arg("t"), py::arg("n"), "2D projection of the cross-section at t: what the tilt handle shows.");
}

// Symmetry sheets and the handle, peel and oversketch edits of a cylinder (cylinder.h).
void bind_cylinder_editing(py::module_& m) {
  plain_class<Plane>(m, "Plane", "")
      .def_readwrite("point", &Plane::point)
      .def_readwrite("normal", &Plane::normal);
  plain_class<SheetPoint>(m, "SheetPoint", "")
      .def_readwrite("tangent_plane", &SheetPoint::tangent_plane)
      .def_readwrite("t", &SheetPoint::t)
      .def_readwrite("lambda_", &SheetPoint::lambda);
  m.def("closest_point_on_sheet", &closest_point_on_sheet, py::arg("cylinder"), py::arg("p"));
  m.def(
      "reflect_across",
      [](const py::object& X, const Plane& plane) { return reflect_across(to_vertices(X, "X"), plane); },
      py::arg("X"), py::arg("plane"));
  m.def("drag_scale_handle", &drag_scale_handle, py::arg("spec"), py::arg("handle"), py::arg("side"),
        py::arg("mouse"), py::arg("symmetric") = false);
  m.def("tilt_from_drag", &tilt_from_drag, py::arg("cylinder"), py::arg("t"), py::arg("mouse"),
        py::arg("max_angle") = 1.4);
  m.def("cap_protrusion_from_drag", &cap_protrusion_from_drag, py::arg("cylinder"), py::arg("end"),
        py::arg("mouse"));
  m.def("peel_spine", &peel_spine, py::arg("spec"), py::arg("grab_t"), py::arg("target"),
        py::arg("peel_rate") = 1.0);
  m.def(
      "oversketch_spine",
      [](const CylinderSpec& s, const py::object& stroke, double snap) {
        return oversketch_spine(s, to_points(stroke, "stroke"), snap);
      },
      py::arg("spec"), py::arg("stroke"), py::arg("snap_distance"));
  m.def("add_scale_handle", &add_scale_handle, py::arg("spec"), py::arg("t"));
  m.def("add_tilt_handle", &add_tilt_handle, py::arg("spec"), py::arg("t"));
  m.def("add_director_handle", &add_director_handle, py::arg("spec"), py::arg("t"));
  m.def("remove_scale_handle", &remove_scale_handle, py::arg("spec"), py::arg("index"));
  m.def("remove_tilt_handle", &remove_tilt_handle, py::arg("spec"), py::arg("index"));
  m.def("remove_director_handle", &remove_director_handle, py::arg("spec"), py::arg("index"));
}

// Primitive surfaces (surface.h).
void bind_surfaces(py::module_& m) {
  plain_class<SurfaceOptions>(m, "SurfaceOptions", "Mesh resolution and field parameters (surface.h).")
      .def_readwrite("segments", &SurfaceOptions::segments)
      .def_readwrite("cap_rings", &SurfaceOptions::cap_rings)
      .def_readwrite("ellipsoid_rings", &SurfaceOptions::ellipsoid_rings)
      .def_readwrite("field_exponent", &SurfaceOptions::field_exponent)
      .def_readwrite("field_radius_factor", &SurfaceOptions::field_radius_factor)
      .def_readwrite("turn_tolerance", &SurfaceOptions::turn_tolerance)
      .def_readwrite("max_steps", &SurfaceOptions::max_steps)
      .def_readwrite("stop_coherence", &SurfaceOptions::stop_coherence)
      .def_readwrite("slow_coherence", &SurfaceOptions::slow_coherence)
      .def_readwrite("threads", &SurfaceOptions::threads);
  auto mesh = plain_class<PrimitiveMesh>(m, "PrimitiveMesh", "");
  vertices_field(mesh, "V", &PrimitiveMesh::V);
  faces_field(mesh, "F", &PrimitiveMesh::F);
  m.def("cylinder_surface", &cylinder_surface, py::arg("cylinder"), py::arg("options") = SurfaceOptions{},
        py::arg("cancel") = nullptr, py::call_guard<py::gil_scoped_release>());
  m.def("cylinder_outline", &cylinder_outline, py::arg("cylinder"), py::arg("options") = SurfaceOptions{});
  m.def("symmetry_sheet_curves", &symmetry_sheet_curves, py::arg("cylinder"), py::arg("mesh"),
        py::arg("options") = SurfaceOptions{});
}

// Ellipsoids (ellipsoid.h).
void bind_ellipsoids(py::module_& m) {
  plain_class<Ellipse2>(m, "Ellipse2", "")
      .def_readwrite("center", &Ellipse2::center)
      .def_readwrite("major", &Ellipse2::major)
      .def_readwrite("minor", &Ellipse2::minor)
      .def_readwrite("angle", &Ellipse2::angle);
  py::enum_<EllipsoidSheet>(m, "EllipsoidSheet")
      .value("PERPENDICULAR_TO_LONG_AXIS", EllipsoidSheet::kPerpendicularToLongAxis)
      .value("THROUGH_LONG_AXIS", EllipsoidSheet::kThroughLongAxis);
  plain_class<EllipsoidSpec>(m, "EllipsoidSpec", "")
      .def_readwrite("ellipse", &EllipsoidSpec::ellipse)
      .def_readwrite("tilt", &EllipsoidSpec::tilt)
      .def_readwrite("depth", &EllipsoidSpec::depth)
      .def_readwrite("sheet", &EllipsoidSpec::sheet);
  plain_class<Ellipsoid>(m, "Ellipsoid", "")
      .def_readwrite("center", &Ellipsoid::center)
      .def_readwrite("axes", &Ellipsoid::axes)
      .def_readwrite("radii", &Ellipsoid::radii)
      .def_readwrite("sheet", &Ellipsoid::sheet);
  m.def("fit_ellipse", with_points(&fit_ellipse, "points"), py::arg("points"));
  m.def(
      "ellipse_points", [](const Ellipse2& e, long long n) { return ellipse_points(e, require_count(n, "n")); },
      py::arg("ellipse"), py::arg("n"));
  m.def(
      "ellipsoid_from_stroke",
      [](const py::object& stroke, const View& view, double min_len) {
        return ellipsoid_from_stroke(to_points(stroke, "stroke_px"), view, min_len);
      },
      py::arg("stroke_px"), py::arg("view"), py::arg("min_stroke_length_px") = 10.0);
  m.def("validate_ellipsoid", &validate_ellipsoid, py::arg("spec"));
  m.def("solve_ellipsoid", &solve_ellipsoid, py::arg("spec"));
  m.def("ellipsoid_symmetry_plane", &ellipsoid_symmetry_plane, py::arg("ellipsoid"));
  m.def("ellipsoid_length", &ellipsoid_length, py::arg("ellipsoid"));
  m.def("major_for_long_radius", &major_for_long_radius, py::arg("spec"), py::arg("long_radius"));
  m.def("ellipsoid_surface", &ellipsoid_surface, py::arg("ellipsoid"), py::arg("options") = SurfaceOptions{});
  m.def(
      "ellipsoid_cross_section",
      [](const Ellipsoid& e, long long n) { return ellipsoid_cross_section(e, require_count(n, "n")); },
      py::arg("ellipsoid"), py::arg("n"));
}

// The model: primitives, annotations and the build (model.h).
void bind_model(py::module_& m) {
  plain_class<Primitive>(m, "Primitive", "A primitive placed over the drawing (model.h).")
      .def_readwrite("id", &Primitive::id)
      .def_readwrite("kind", &Primitive::kind)
      .def_readwrite("cylinder", &Primitive::cylinder)
      .def_readwrite("ellipsoid", &Primitive::ellipsoid);
  plain_class<CrossSectionRef>(m, "CrossSectionRef", "")
      .def_readwrite("primitive", &CrossSectionRef::primitive)
      .def_readwrite("t", &CrossSectionRef::t);
  auto conn = plain_class<Connection>(m, "Connection", "");
  conn.def_readwrite("first", &Connection::first).def_readwrite("second", &Connection::second);
  points_field(conn, "curve", &Connection::curve);
  conn.def_readwrite("first_side", &Connection::first_side).def_readwrite("second_side", &Connection::second_side);
  plain_class<SameScale>(m, "SameScale", "").def_readwrite("sections", &SameScale::sections);
  plain_class<SameTilt>(m, "SameTilt", "").def_readwrite("sections", &SameTilt::sections);
  plain_class<SameLength>(m, "SameLength", "").def_readwrite("primitives", &SameLength::primitives);
  plain_class<Alignment>(m, "Alignment", "")
      .def_readwrite("sheet_owner", &Alignment::sheet_owner)
      .def_readwrite("primitives", &Alignment::primitives);
  plain_class<Mirror>(m, "Mirror", "")
      .def_readwrite("sheet_owner", &Mirror::sheet_owner)
      .def_readwrite("primitive", &Mirror::primitive)
      .def_readwrite("with_attached", &Mirror::with_attached);
  plain_class<Annotations>(m, "Annotations", "")
      .def_readwrite("same_scale", &Annotations::same_scale)
      .def_readwrite("same_tilt", &Annotations::same_tilt)
      .def_readwrite("connections", &Annotations::connections)
      .def_readwrite("same_length", &Annotations::same_length)
      .def_readwrite("alignments", &Annotations::alignments)
      .def_readwrite("mirrors", &Annotations::mirrors);
  plain_class<Model>(m, "Model", "")
      .def_readwrite("primitives", &Model::primitives)
      .def_readwrite("annotations", &Model::annotations);
  auto part = plain_class<Part>(m, "Part", "One connected piece of the output (model.h).");
  part.def_readwrite("primitive", &Part::primitive)
      .def_readwrite("mirror", &Part::mirror)
      .def_readwrite("kind", &Part::kind);
  vertices_field(part, "V", &Part::V);
  faces_field(part, "F", &Part::F);
  vertices_field(part, "spine", &Part::spine);
  part.def_readwrite("length", &Part::length);
  vector_field(part, "scale", &Part::scale);
  vector_field(part, "tilt", &Part::tilt);
  part.def_readwrite("symmetry", &Part::symmetry)
      .def_readwrite("parent", &Part::parent)
      .def_readwrite("translation", &Part::translation);
  plain_class<Joint>(m, "Joint", "")
      .def_readwrite("parent", &Joint::parent)
      .def_readwrite("child", &Joint::child)
      .def_readwrite("position", &Joint::position);
  auto result = plain_class<ModelResult>(m, "ModelResult", "");
  result.def_readwrite("parts", &ModelResult::parts)
      .def_readwrite("joints", &ModelResult::joints)
      .def_readwrite("mirror_planes", &ModelResult::mirror_planes);
  vertices_field(result, "V", &ModelResult::V);
  faces_field(result, "F", &ModelResult::F);
  result.def_property(
      "vertex_part", [](const ModelResult& r) { return r.vertex_part; },
      [](ModelResult& r, const Eigen::VectorXi& v) { r.vertex_part = v; });
  m.def("validate_model", &validate_model, py::arg("model"));
  m.def("build_model", &build_model, py::arg("model"), py::arg("options") = SurfaceOptions{},
        py::arg("cancel") = nullptr, py::call_guard<py::gil_scoped_release>(),
        "Apply same-scale, same-tilt, connections, same-length, alignment and mirror "
        "(in that order) and return the meshes.");

  py::class_<ModelBuilder>(m, "ModelBuilder",
                           "build_model() with a per-primitive cache: keep one per editing session so a "
                           "handle drag only re-meshes the primitives it changes.")
      .def(py::init<const SurfaceOptions&>(), py::arg("options") = SurfaceOptions{})
      .def("build", &ModelBuilder::build, py::arg("model"), py::arg("cancel") = nullptr,
           py::call_guard<py::gil_scoped_release>(), "cancel: a CancelToken (progress: primitives meshed).")
      .def("clear", &ModelBuilder::clear)
      .def_property_readonly("options", &ModelBuilder::options)
      .def_property_readonly("surfaces_generated", &ModelBuilder::surfaces_generated)
      .def_property_readonly("cached_primitives", &ModelBuilder::cached_primitives);
}

// Connection depth (model.h): SurfaceDepth and the offset c.
void bind_connection_depth(py::module_& m) {
  py::class_<SurfaceDepth>(m, "SurfaceDepth", "Front/back depth of a mesh over image points.")
      .def(py::init([](const py::object& V, const py::object& F) {
             return SurfaceDepth(PrimitiveMesh{to_vertices(V, "V"), to_faces(F, "F")});
           }),
           py::arg("V"), py::arg("F"))
      .def("at", &SurfaceDepth::at, py::arg("xy"), py::arg("side") = FaceSide::kFront);
  m.def(
      "connection_depth_offset",
      [](const SurfaceDepth& moving, const SurfaceDepth& fixed, const py::object& curve, FaceSide ms, FaceSide fs,
         long long samples) {
        return connection_depth_offset(moving, fixed, to_points(curve, "curve"), ms, fs, require_count(samples, "samples"));
      },
      py::arg("moving"), py::arg("fixed"), py::arg("curve"), py::arg("moving_side") = FaceSide::kFront,
      py::arg("fixed_side") = FaceSide::kFront, py::arg("samples") = 32,
      "Depth offset c of a connection (None if the curve misses the overlap).");
}

// One surface (blend.h): the parts as a list of (V, F) pairs.
void bind_one_surface(py::module_& m) {
  auto to_parts = [](const py::list& parts) {
    std::vector<PartSurface> out;
    out.reserve(parts.size());
    for (std::size_t i = 0; i < parts.size(); ++i) {
      const auto pair = parts[i].cast<py::tuple>();
      if (pair.size() != 2) throw py::value_error("parts[" + std::to_string(i) + "] must be a (V, F) pair");
      out.push_back(PartSurface{to_vertices(pair[0], "parts[i][0]"), to_faces(pair[1], "parts[i][1]")});
    }
    return out;
  };
  m.def(
      "junction_weights",
      [to_parts](const py::object& V, const py::list& parts, double radius) {
        const Vertices X = to_vertices(V, "V");
        const std::vector<PartSurface> P = to_parts(parts);
        py::gil_scoped_release release;
        return junction_weights(X, P, radius);
      },
      py::arg("V"), py::arg("parts"), py::arg("radius"),
      "Per vertex of V: smoothstep(1 - d2 / radius), d2 its distance to the second-nearest part (V, F).");
  m.def(
      "blend_junctions",
      [to_parts](const py::object& V, const py::object& F, const py::list& parts, double radius, int iterations,
                 CancelToken* cancel) {
        const Vertices X = to_vertices(V, "V");
        const Faces T = to_faces(F, "F");
        const std::vector<PartSurface> P = to_parts(parts);
        py::gil_scoped_release release;
        return blend_junctions(X, T, P, radius, iterations, cancel);
      },
      py::arg("V"), py::arg("F"), py::arg("parts"), py::arg("radius"), py::arg("iterations"),
      py::arg("cancel") = nullptr,
      "V after `iterations` umbrella smoothing steps weighted by junction_weights: fillets where parts meet.");
}

// Stroke width from the drawing's alpha (stroke_width.h).
void bind_stroke_width(py::module_& m) {
  m.def(
      "radius_from_alpha",
      [](const py::object& stroke, const py::object& alpha, double threshold,
         long long samples) -> std::optional<double> {
        require_count(samples, "samples");
        const Points2 P = to_points(stroke, "stroke");
        const bool ok = py::isinstance<py::array_t<float>>(alpha) &&
                        py::reinterpret_borrow<py::array>(alpha).ndim() == 2 &&
                        (py::reinterpret_borrow<py::array>(alpha).flags() & py::array::c_style);
        if (!ok) {
          throw py::value_error("alpha must be a C-contiguous float32 array of shape (height, width); got " +
                                describe(alpha));
        }
        const auto a = py::reinterpret_borrow<py::array_t<float>>(alpha);
        const AlphaImage image = Eigen::Map<const AlphaImage>(a.data(), a.shape(0), a.shape(1));
        py::gil_scoped_release release;
        return radius_from_alpha(P, image, threshold, static_cast<int>(samples));
      },
      py::arg("stroke"), py::arg("alpha"), py::arg("threshold") = 0.5, py::arg("samples") = 16,
      "Half the drawing's local width across a pixel stroke (the median over samples of the opaque run, "
      "alpha >= threshold, row 0 the image's top); None if the stroke is mostly off opaque pixels.");
}

}  // namespace

void bind_annotate(py::module_& parent) {
  py::module_ m = parent.def_submodule(
      "annotate", "Structured annotations (thesis ch.3): primitives, annotations -> 3D model.");

  register_error<AnnotateError>(m, "AnnotateError", PyExc_ValueError);

  py::enum_<PrimitiveKind>(m, "PrimitiveKind")
      .value("GENERALIZED_CYLINDER", PrimitiveKind::kGeneralizedCylinder)
      .value("ELLIPSOID", PrimitiveKind::kEllipsoid);
  py::enum_<FaceSide>(m, "FaceSide").value("FRONT", FaceSide::kFront).value("BACK", FaceSide::kBack);
  py::enum_<CrossSectionShape>(m, "CrossSectionShape")
      .value("CIRCLE", CrossSectionShape::kCircle)
      .value("ELLIPSE", CrossSectionShape::kEllipse)
      .value("SQUARE", CrossSectionShape::kSquare)
      .value("TRIANGLE", CrossSectionShape::kTriangle)
      .value("HALF_DISK", CrossSectionShape::kHalfDisk);

  bind_view_and_polylines(m);
  bind_cross_sections(m);
  bind_cylinders(m);
  bind_cylinder_editing(m);
  bind_surfaces(m);
  bind_ellipsoids(m);
  bind_model(m);
  bind_connection_depth(m);
  bind_one_surface(m);
  bind_stroke_width(m);
}

}  // namespace depict::python
