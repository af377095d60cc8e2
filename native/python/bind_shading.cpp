// Python bindings of depict/shading (thesis ch.2, shading-based surface
// editing), as the submodule depict_native.shading.
//
// Plain-data structs (Camera, ShadingModel, StrokeAttributes, the option
// structs) are Python classes with the same fields, constructible with
// keyword arguments. Arrays cross the boundary with one dtype and layout
// per kind, checked with ValueErrors naming what was received:
//   V       float64 (n, 3) C-contiguous    F      int32 (m, 3)
//   points  float64 (k, 2) pixels, x right, y up (Blender region coordinates)
//   frozen  bool (n,)
// Results are copies (StrokeResult holds NumPy arrays).
//
// Errors: StrokeError (a ValueError) with the C++ message, meant for the
// user, and a `kind` attribute: "zero_length", "misses_mesh",
// "starts_on_highlight", "not_on_highlight",
// "mesh_too_coarse", "empty_region", "solver_failure". A non-manifold mesh
// raises depict_native.MeshError when the ShadingEditor is created.
// Out-of-range attributes raise ValueError.
#include <algorithm>
#include <cmath>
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
#include "errors.h"
#include "depict/shading/camera.h"
#include "depict/shading/refinement.h"
#include "depict/shading/shading_editor.h"
#include "depict/shading/shading_model.h"
#include "depict/shading/stroke.h"
#include "depict/shading/stroke_error.h"

namespace py = pybind11;

namespace depict::python {
namespace {

using namespace depict::shading;
using VRef = Eigen::Ref<const geometry::Vertices>;
using FRef = Eigen::Ref<const geometry::Faces>;

Curve2 to_points(py::handle obj, const char* name) {
  require_matrix<double>(obj, name, 2, "float64");
  return require_moderate(Curve2(py::cast<Eigen::Ref<const Curve2>>(obj)), name);
}

// An integer array (any NumPy integer dtype, or a list of ints) as int32,
// for the StrokeOptions index fields. A float or bool array is a TypeError
// (no silent truncation), a value outside int32 a ValueError; an empty
// sequence of any dtype is accepted.
py::array_t<std::int32_t> to_int32_array(const py::object& obj, const std::string& what) {
  py::array a = py::array::ensure(obj);
  if (!a) throw py::type_error(what + "; got " + describe(obj));
  if (a.size() == 0) return py::array_t<std::int32_t>(std::vector<py::ssize_t>(a.shape(), a.shape() + a.ndim()));
  const char kind = a.dtype().kind();
  if (kind != 'i' && kind != 'u') {
    const bool converted = !py::isinstance<py::array>(obj);
    throw py::type_error(what + "; got " + describe(obj) + (converted ? ", as an array " + describe(a) : ""));
  }
  const auto wide = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(a);
  const std::int64_t* data = wide.data();
  const auto [lo, hi] = std::minmax_element(data, data + wide.size());
  if (*lo < std::numeric_limits<std::int32_t>::min() || *hi > std::numeric_limits<std::int32_t>::max() ||
      (kind == 'u' && a.itemsize() == 8 && *lo < 0)) {
    throw py::value_error(what + "; it holds values outside the int32 range");
  }
  return py::array_t<std::int32_t, py::array::c_style | py::array::forcecast>::ensure(a);
}

Eigen::Vector3d to_vec3(py::handle obj, const char* name) {
  const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
  if (!a || a.ndim() != 1 || a.shape(0) != 3) {
    throw py::value_error(std::string(name) + " must be 3 numbers; got " + describe(obj));
  }
  return require_moderate(Eigen::Vector3d(a.at(0), a.at(1), a.at(2)), name);
}

// The base curve's spacing and step (pixels) for a stroke: moderate, and a
// step that keeps smooth_base_curve's spline (about 4 samples per step of
// arc length) within kMaxCount samples.
void check_base_curve(const Curve2& points, double spacing, double step, const char* spacing_name,
                      const char* step_name) {
  require_moderate(spacing, spacing_name);
  require_moderate(step, step_name);
  double length = 0.0;
  for (Eigen::Index i = 1; i < points.rows(); ++i) length += (points.row(i) - points.row(i - 1)).norm();
  if (step > 0.0 && 4.0 * length / step > kMaxCount) {
    throw py::value_error(std::string(step_name) + " " + short_number(step) + " is too small for a stroke " +
                          short_number(length) + " pixels long (at most " + std::to_string(kMaxCount) +
                          " base curve samples)");
  }
}

// A unit vector argument (a normal, a direction to the eye).
Eigen::Vector3d to_unit_vec3(py::handle obj, const char* name) {
  const Eigen::Vector3d v = to_vec3(obj, name);
  if (!(std::abs(v.norm() - 1.0) <= 1e-6)) {
    throw py::value_error(std::string(name) + " must be a unit vector; got one of length " + short_number(v.norm()));
  }
  return v;
}

// A vector-valued field exposed as a NumPy float64 (3,) array.
template <typename T>
void def_vec3(py::class_<T>& cls, const char* name, Eigen::Vector3d T::*field) {
  cls.def_property(
      name, [field](const T& t) { return Eigen::Vector3d(t.*field); },
      [field, name](T& t, const py::object& v) { t.*field = to_vec3(v, name); });
}

Eigen::VectorXi to_indices(const std::vector<int>& v) {
  return Eigen::Map<const Eigen::VectorXi>(v.data(), static_cast<Eigen::Index>(v.size()));
}

// What Python sees of a StrokeResult: arrays and plain values.
py::dict result_to_dict(const StrokeResult& r) {
  py::dict d;
  d["V"] = r.V;
  d["F"] = r.F;
  d["roi"] = to_indices(r.roi);
  d["base_curve"] = r.base_curve;
  const std::size_t m = r.targets.crossings.size();
  Eigen::Matrix<int, Eigen::Dynamic, 2, Eigen::RowMajor> edges(static_cast<Eigen::Index>(m), 2);
  Eigen::VectorXd a(static_cast<Eigen::Index>(m)), original(static_cast<Eigen::Index>(m)),
      target(static_cast<Eigen::Index>(m)), angle(static_cast<Eigen::Index>(m));
  geometry::Vertices points(static_cast<Eigen::Index>(m), 3), normals(static_cast<Eigen::Index>(m), 3);
  for (std::size_t k = 0; k < m; ++k) {
    const auto i = static_cast<Eigen::Index>(k);
    const EdgeCrossing& c = r.targets.crossings[k];
    edges(i, 0) = c.v0;
    edges(i, 1) = c.v1;
    a[i] = c.a;
    points.row(i) = c.point.transpose();
    if (k < r.targets.edges.size()) {
      original[i] = r.targets.edges[k].original_intensity;
      target[i] = r.targets.edges[k].target_intensity;
      angle[i] = r.targets.edges[k].angle;
      normals.row(i) = r.targets.edges[k].target_normal.transpose();
    }
  }
  d["constrained_edges"] = edges;
  d["crossing_weights"] = a;
  d["crossing_points"] = points;
  d["original_intensity"] = original;
  d["target_intensity"] = target;
  d["rotation_angle"] = angle;
  d["target_normals"] = normals;
  d["rotation_sign"] = r.targets.rotation_sign;
  // What of the stroke was left out, by arc length along the base curve
  // as drawn (pixels): see StrokeTargets.
  d["started_past_highlight"] = r.targets.started_past_highlight;
  d["started_at"] = r.targets.started_at;
  d["terminated_at_highlight"] = r.targets.terminated_at_highlight;
  d["terminated_at"] = r.targets.terminated_at;
  d["clipped_at_silhouette"] = r.targets.clipped_at_silhouette;
  d["clipped_at"] = r.targets.clipped_at;
  d["refined"] = r.refinement.changed();
  d["max_edge_pixels_before"] = r.refinement.max_edge_pixels_before;
  d["max_edge_pixels_after"] = r.refinement.max_edge_pixels_after;
  d["median_edge_pixels_after"] = r.refinement.median_edge_pixels_after;
  if (r.refinement.changed()) {
    // Attribute transfer for the add-on: prolongation as COO triplets.
    d["prolongation"] = to_coo(r.refinement.prolongation);
    d["face_parent"] = r.refinement.face_parent;
    d["corner_barycentric"] = r.refinement.corner_barycentric;
  } else {
    d["prolongation"] = py::none();
    d["face_parent"] = py::none();
    d["corner_barycentric"] = py::none();
  }
  py::dict t;
  t["refine"] = r.refine_seconds;
  t["trace"] = r.trace_seconds;
  t["build"] = r.timings.build;
  t["analyze"] = r.timings.analyze;
  t["factor"] = r.timings.factor;
  t["solve"] = r.timings.solve;
  t["total"] = r.total_seconds;
  d["seconds"] = t;
  return d;
}

// ShadingEditor::apply_stroke or preview_stroke as a Python method: points
// checked, the GIL released while it solves, the result as a dict.
using StrokeMethod = StrokeResult (ShadingEditor::*)(const Eigen::Ref<const Curve2>&, const StrokeAttributes&,
                                                      const Camera&, const ShadingModel&, const StrokeOptions&);
auto stroke_method(StrokeMethod method) {
  return [method](ShadingEditor& e, const py::object& points, const StrokeAttributes& a, const Camera& c,
                  const ShadingModel& s, const StrokeOptions& o) {
    const Curve2 p = to_points(points, "points");
    check_base_curve(p, o.curve_spacing, o.curve_step, "options.curve_spacing", "options.curve_step");
    StrokeResult r;
    {
      py::gil_scoped_release release;
      r = (e.*method)(p, a, c, s, o);
    }
    return result_to_dict(r);
  };
}

// Projections, stroke kinds and blend modes (camera.h, stroke.h).
void bind_enums(py::module_& m) {
  py::enum_<Projection>(m, "Projection")
      .value("ORTHOGRAPHIC", Projection::kOrthographic)
      .value("PERSPECTIVE", Projection::kPerspective);
  py::enum_<StrokeKind>(m, "StrokeKind")
      .value("SHADING", StrokeKind::kShading)
      .value("SILHOUETTE", StrokeKind::kSilhouette)
      .value("HIGHLIGHT_MOTION", StrokeKind::kHighlightMotion);
  py::enum_<BlendMode>(m, "BlendMode").value("REPLACE", BlendMode::kReplace).value("MULTIPLY", BlendMode::kMultiply);
}

// The camera (camera.h).
void bind_camera(py::module_& m) {
  py::class_<Camera> camera_class(m, "Camera",
                            "Orthographic or perspective view; image in pixels, x right, y up. "
                            "right x up = -forward (the camera looks down its -z axis).");
  camera_class.def(py::init<>())
      .def_readwrite("projection", &Camera::projection)
      .def_readwrite("scale", &Camera::scale, "pixels per unit (orthographic) or focal length in pixels")
      .def_property(
          "principal_point", [](const Camera& c) { return Eigen::Vector2d(c.principal_point); },
          [](Camera& c, const Eigen::Vector2d& p) { c.principal_point = p; })
      .def("validate", &Camera::validate)
      .def("project", [](const Camera& c, const py::object& p) { return Eigen::Vector2d(c.project(to_vec3(p, "p"))); })
      .def("depth", [](const Camera& c, const py::object& p) { return c.depth(to_vec3(p, "p")); })
      .def("view_direction",
           [](const Camera& c, const py::object& p) { return Eigen::Vector3d(c.view_direction(to_vec3(p, "p"))); })
      .def_static(
          "from_view_and_window",
          [](const Eigen::Matrix4d& view, const Eigen::Matrix4d& window, double width, double height) {
            return camera_from_view_and_window(view, window, require_moderate(width, "width"),
                                               require_moderate(height, "height"));
          },
          py::arg("view_matrix"), py::arg("window_matrix"), py::arg("width"), py::arg("height"),
          "Camera from Blender's RegionView3D.view_matrix and .window_matrix (4x4) and the region size.");
  def_vec3(camera_class, "eye", &Camera::eye);
  def_vec3(camera_class, "right", &Camera::right);
  def_vec3(camera_class, "up", &Camera::up);
  def_vec3(camera_class, "forward", &Camera::forward);
}

// The shading model rho(n) (shading_model.h).
void bind_shading_model(py::module_& m) {
  py::class_<ShadingModel> shading_class(m, "ShadingModel",
                                   "rho(n) = (1 - glossiness) <n, l>+ + glossiness <n, h>+^exponent.");
  shading_class.def(py::init<>())
      .def_readwrite("glossiness", &ShadingModel::glossiness)
      .def_readwrite("exponent", &ShadingModel::exponent)
      .def("validate", &ShadingModel::validate)
      .def("intensity", [](const ShadingModel& s, const py::object& n, const py::object& to_eye) {
        return s.intensity(to_unit_vec3(n, "n"), to_unit_vec3(to_eye, "to_eye"));
      });
  def_vec3(shading_class, "light", &ShadingModel::light);
}

// A stroke's attributes (stroke.h).
void bind_stroke_attributes(py::module_& m) {
  py::class_<StrokeAttributes>(m, "StrokeAttributes")
      .def(py::init<>())
      .def_readwrite("kind", &StrokeAttributes::kind)
      .def_readwrite("mode", &StrokeAttributes::mode)
      .def_readwrite("width", &StrokeAttributes::width, "pixels")
      .def_readwrite("softness", &StrokeAttributes::softness, "0 sharp .. 1 smooth")
      .def_readwrite("opacity", &StrokeAttributes::opacity)
      .def_readwrite("value", &StrokeAttributes::value, "[0, 1] replace, [0, 1.5] multiply")
      .def_readwrite("flip_slope", &StrokeAttributes::flip_slope)
      .def("validate", &StrokeAttributes::validate);
}

// The options of a stroke: region, refinement, targets (stroke_solver.h, refinement.h,
// stroke_constraints.h, shading_editor.h).
void bind_stroke_options(py::module_& m) {
  py::class_<RegionOptions>(m, "RegionOptions")
      .def(py::init<>())
      .def_readwrite("radius", &RegionOptions::radius, "pixels from the base curve (1e300: no limit)")
      .def_readwrite("back_facing_area_fraction", &RegionOptions::back_facing_area_fraction);
  py::class_<RefinementOptions>(m, "RefinementOptions")
      .def(py::init<>())
      .def_readwrite("max_edge_pixels", &RefinementOptions::max_edge_pixels)
      .def_readwrite("base_curve_edge_pixels", &RefinementOptions::base_curve_edge_pixels)
      .def_readwrite("max_rounds", &RefinementOptions::max_rounds)
      .def_readwrite("max_new_vertices", &RefinementOptions::max_new_vertices)
      .def_readwrite("phong_lift", &RefinementOptions::phong_lift);
  py::class_<HighlightOptions>(m, "HighlightOptions")
      .def(py::init<>())
      .def_readwrite("min_fraction", &HighlightOptions::min_fraction)
      .def_readwrite("tolerance", &HighlightOptions::tolerance)
      .def_readwrite("point_extent_ratio", &HighlightOptions::point_extent_ratio);
  py::class_<TargetOptions>(m, "TargetOptions")
      .def(py::init<>())
      .def_readwrite("highlights", &TargetOptions::highlights)
      .def_readwrite("direction_jump", &TargetOptions::direction_jump);
  py::class_<StrokeOptions>(m, "StrokeOptions")
      .def(py::init<>())
      .def_readwrite("region", &StrokeOptions::region)
      .def_readwrite("refine", &StrokeOptions::refine)
      .def_readwrite("refinement", &StrokeOptions::refinement)
      .def_readwrite("targets", &StrokeOptions::targets)
      .def_readwrite("curve_spacing", &StrokeOptions::curve_spacing)
      .def_readwrite("curve_step", &StrokeOptions::curve_step)
      .def_readwrite("dip_width", &StrokeOptions::dip_width)
      .def_readwrite("min_weight", &StrokeOptions::min_weight)
      .def_property(
          "face_labels",
          [](const StrokeOptions& o) {
            py::array_t<std::int32_t> out(static_cast<py::ssize_t>(o.face_labels.size()));
            auto w = out.mutable_unchecked<1>();
            for (py::ssize_t i = 0; i < out.shape(0); ++i) w(i) = o.face_labels[static_cast<std::size_t>(i)];
            return out;
          },
          [](StrokeOptions& o, const py::object& labels) {
            if (labels.is_none()) {
              o.face_labels.clear();
              return;
            }
            const std::string what = "face_labels must be an integer array of shape (m,) or None";
            const auto a = to_int32_array(labels, what);
            if (a.ndim() != 1) throw py::value_error(what + "; got " + describe(labels));
            o.face_labels.assign(a.data(), a.data() + a.size());
          },
          "int32 (m,): one label per face (e.g. material index); refinement never flips an edge between "
          "faces of different labels. Empty/None: no labels.")
      .def_property(
          "locked_edges",
          [](const StrokeOptions& o) { return o.locked_edges; },
          [](StrokeOptions& o, const py::object& edges) {
            if (edges.is_none()) {
              o.locked_edges.resize(0, 2);
              return;
            }
            const std::string what = "locked_edges must be an integer array of shape (k, 2) or None";
            const auto a = to_int32_array(edges, what);
            if (!((a.ndim() == 2 && a.shape(1) == 2) || (a.ndim() == 1 && a.shape(0) == 0))) {
              throw py::value_error(what + "; got " + describe(edges));
            }
            const py::ssize_t k = a.ndim() == 2 ? a.shape(0) : 0;
            o.locked_edges.resize(static_cast<Eigen::Index>(k), 2);
            const std::int32_t* data = a.data();
            for (py::ssize_t i = 0; i < 2 * k; ++i) o.locked_edges.data()[i] = data[i];
          },
          "int32 (k, 2): vertex pairs refinement never flips (UV seams, sharp edges). Empty/None: none.");
}

// Target intensity, base curve and vertex intensities (stroke.h, shading_model.h).
void bind_stroke_functions(py::module_& m) {
  m.def(
      "target_intensity",
      [](BlendMode mode, double original, double value, double opacity) {
        StrokeAttributes ranges;  // value and opacity as a stroke's
        ranges.mode = mode;
        ranges.value = value;
        ranges.opacity = opacity;
        ranges.validate();
        if (!(original >= 0.0 && original <= 1.0)) {
          throw py::value_error("original must be an intensity in [0, 1]; got " + short_number(original));
        }
        return target_intensity(mode, original, value, opacity);
      },
      py::arg("mode"), py::arg("original"), py::arg("value"), py::arg("opacity"),
      "I_trg: replace alpha I_v + (1 - alpha) I_0; multiply alpha min(1, I_v I_0) + (1 - alpha) I_0.");
  m.def(
      "smooth_base_curve",
      [](const py::object& points, double spacing, double step) {
        const Curve2 p = to_points(points, "points");
        check_base_curve(p, spacing, step, "spacing", "step");
        return smooth_base_curve(p, spacing, step);
      },
      py::arg("points"), py::arg("spacing") = 6.0, py::arg("step") = 1.0,
      "Subsample the drawn points, then interpolate a centripetal Catmull-Rom spline: float64 (k, 2).");
  m.def(
      "vertex_intensities",
      [](const VRef& V, const FRef& F, const Camera& c, const ShadingModel& s) {
        return vertex_intensities(V, F, c, s);
      },
      py::arg("V").noconvert(), py::arg("F").noconvert(), py::arg("camera"), py::arg("shading"),
      "rho at every vertex with area-weighted vertex normals: float64 (n,).");
  m.def(
      "vertex_intensities",
      [](const py::object& V, const py::object& F, const py::object&, const py::object&) {
        require_vertices(V);
        require_faces(F);
        throw_unmatched("vertex_intensities");
      },
      py::arg("V"), py::arg("F"), py::arg("camera"), py::arg("shading"));
}

// The shading-editing session (shading_editor.h).
void bind_shading_editor(py::module_& m) {
  py::class_<ShadingEditor>(m, "ShadingEditor",
                            "A shading-editing session: owns the mesh, its frozen region and the solver "
                            "state. Strokes that fail raise StrokeError and leave the mesh untouched.")
      .def(py::init([](const py::object& V, const py::object& F) {
             require_vertices(V);
             require_faces(F);
             return std::make_unique<ShadingEditor>(py::cast<VRef>(V), py::cast<FRef>(F));
           }),
           py::arg("V"), py::arg("F"), "Copy and validate (MeshError) the mesh.")
      .def_property_readonly("V", [](const ShadingEditor& e) { return geometry::Vertices(e.vertices()); })
      .def_property_readonly("F", [](const ShadingEditor& e) { return geometry::Faces(e.faces()); })
      .def_property(
          "frozen",
          [](const ShadingEditor& e) {
            return to_bool_array(e.frozen(), static_cast<std::size_t>(e.vertices().rows()));
          },
          [](ShadingEditor& e, const py::object& mask) {
            e.set_frozen(mask.is_none() ? std::vector<bool>{}
                                        : to_bool_mask(mask, "frozen", e.vertices().rows(),
                                                       "one entry per vertex, or None"));
          },
          "bool (n,): vertices that never move (assign None to clear).")
      .def_property_readonly("stroke_count", &ShadingEditor::stroke_count)
      .def("apply_stroke", stroke_method(&ShadingEditor::apply_stroke), py::arg("points"), py::arg("attributes"),
           py::arg("camera"), py::arg("shading"), py::arg("options") = StrokeOptions{},
           "Apply a stroke (points: float64 (k, 2) pixels) and make the result the session's mesh. Returns a "
           "dict: V, F, roi, base_curve, constrained_edges, crossing_points, target_intensity, ..., refined, "
           "prolongation (COO rows, cols, values, shape) / face_parent / corner_barycentric when refined, "
           "seconds.")
      .def("preview_stroke", stroke_method(&ShadingEditor::preview_stroke), py::arg("points"),
           py::arg("attributes"), py::arg("camera"), py::arg("shading"), py::arg("options") = StrokeOptions{},
           "apply_stroke without changing the mesh, and without refinement.")
      .def(
          "set_mesh",
          [](ShadingEditor& e, const py::object& V, const py::object& F) {
            require_vertices(V);
            require_faces(F);
            const VRef v = py::cast<VRef>(V);
            const FRef f = py::cast<FRef>(F);
            py::gil_scoped_release release;
            e.set_mesh(v, f);
          },
          py::arg("V"), py::arg("F"),
          "Make (V, F) the session's mesh (validated: MeshError) with no frozen region and no stroke history, "
          "as a new session on it would have it; cheaper than a new session when most faces are the "
          "session's faces in any order.")
      .def(
          "set_vertices",
          [](ShadingEditor& e, const py::object& V) {
            require_vertices(V);
            const VRef v = py::cast<VRef>(V);
            py::gil_scoped_release release;
            e.set_vertices(v);
          },
          py::arg("V"),
          "set_mesh(V, F) with the session's own faces F: new positions of its vertices (validated: "
          "MeshError; ValueError for a wrong row count), without rebuilding the topology.")
      .def(
          "resolve_last",
          [](ShadingEditor& e, const StrokeAttributes& a) {
            StrokeResult r;
            {
              py::gil_scoped_release release;
              r = e.resolve_last(a);
            }
            return result_to_dict(r);
          },
          py::arg("attributes"),
          "Re-solve the last stroke with new attributes (cheap when only value, opacity, mode or slope change).")
      .def("undo", &ShadingEditor::undo, "Restore the mesh from before the last stroke; False if there is none.");
}

}  // namespace

void bind_shading(py::module_& parent) {
  py::module_ m = parent.def_submodule(
      "shading", "Shading-based surface editing (thesis ch.2): strokes on the shaded image -> new surface.");

  register_error<StrokeError>(m, "StrokeError", PyExc_ValueError);

  bind_enums(m);
  bind_camera(m);
  bind_shading_model(m);
  bind_stroke_attributes(m);
  bind_stroke_options(m);
  bind_stroke_functions(m);
  bind_shading_editor(m);
}

}  // namespace depict::python
