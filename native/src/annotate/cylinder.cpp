#include "depict/annotate/cylinder.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <Eigen/SparseLU>

#include "common.h"
#include "depict/annotate/curve_editing.h"
#include "depict/annotate/polyline.h"

namespace depict::annotate {

using detail::fail;
using detail::invalid;
using Eigen::Vector2d;
using Eigen::Vector3d;
using Kind = AnnotateError::Kind;

namespace {

constexpr double kHandleTolerance = 1e-9;

template <typename Handle>
void check_handle_ts(const std::vector<Handle>& handles, const char* what) {
  std::vector<double> ts;
  for (const Handle& h : handles) {
    if (!std::isfinite(h.t) || h.t < 0.0 || h.t > 1.0) {
      invalid(std::string("cylinder: ") + what + " handle t must be in [0, 1], got " + std::to_string(h.t));
    }
    ts.push_back(h.t);
  }
  std::sort(ts.begin(), ts.end());
  for (std::size_t i = 1; i < ts.size(); ++i) {
    if (ts[i] - ts[i - 1] < kHandleTolerance) {
      invalid(std::string("cylinder: two ") + what + " handles at the same t = " + std::to_string(ts[i]));
    }
  }
}

// Sorted (t, value) pairs of a handle list.
template <typename Handle, typename Value>
void sorted_values(const std::vector<Handle>& handles, Value value, std::vector<double>& t,
                   std::vector<double>& v) {
  std::vector<std::size_t> order(handles.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return handles[a].t < handles[b].t; });
  t.clear();
  v.clear();
  for (std::size_t k : order) {
    t.push_back(handles[k].t);
    v.push_back(value(handles[k]));
  }
}

Eigen::VectorXd cumulative_length(const Points2& P) {
  Eigen::VectorXd s(P.rows());
  s(0) = 0.0;
  for (Eigen::Index i = 1; i < P.rows(); ++i) s(i) = s(i - 1) + (P.row(i) - P.row(i - 1)).norm();
  return s;
}

// Index of the sample whose t is nearest.
int nearest_sample(const Eigen::VectorXd& ts, double t) {
  Eigen::Index best = 0;
  (ts.array() - t).abs().minCoeff(&best);
  return detail::to_int(best);
}

// Row i of the sample-derivative operator D (dz/ds at sample i), as
// (index, weight) pairs.
std::vector<std::pair<Eigen::Index, double>> derivative_row(const Eigen::VectorXd& s, Eigen::Index i) {
  const Eigen::Index n = s.size();
  if (i == 0) return {{0, -1.0 / (s(1) - s(0))}, {1, 1.0 / (s(1) - s(0))}};
  if (i == n - 1) return {{n - 2, -1.0 / (s(n - 1) - s(n - 2))}, {n - 1, 1.0 / (s(n - 1) - s(n - 2))}};
  const double h = s(i + 1) - s(i - 1);
  return {{i - 1, -1.0 / h}, {i + 1, 1.0 / h}};
}

// 2D unit tangents at the samples: central chords, one-sided at the ends.
Points2 sample_tangents2(const Points2& P) {
  const Eigen::Index n = P.rows();
  Points2 T(n, 2);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Index a = std::max<Eigen::Index>(i - 1, 0), b = std::min<Eigen::Index>(i + 1, n - 1);
    T.row(i) = (P.row(b) - P.row(a)).normalized();
  }
  return T;
}

// The cross-section's extents along +n and -n, in units of the scale:
// a point at angle theta and radius r lies at r cos(theta + phi) along n
// (d . n = cos phi, d_perp . n = -sin phi).
std::pair<double, double> extents_along_normal(const Eigen::VectorXd& radii, double phi) {
  double plus = 0.0, minus = 0.0;
  const Eigen::Index m = radii.size();
  for (Eigen::Index j = 0; j < m; ++j) {
    const double e = radii(j) * std::cos(2.0 * M_PI * static_cast<double>(j) / static_cast<double>(m) + phi);
    plus = std::max(plus, e);
    minus = std::max(minus, -e);
  }
  return {plus, minus};
}

void require_simple_spine(const Points2& spine, const char* what) {
  if (polyline_self_intersects(spine)) {
    fail(Kind::kSelfIntersectingSpine,
         std::string(what) + ": the spine crosses itself; draw it without loops or crossings");
  }
}

// Resampled to n points; throws if it crosses itself.
Points2 finish_spine(const Points2& P, int n, const char* what) {
  Points2 cleaned = remove_close_points(P, 1e-12 * std::max(polyline_length(P), 1e-300));
  if (cleaned.rows() < 2 || polyline_length(cleaned) <= 0.0) {
    fail(Kind::kStrokeTooShort, std::string(what) + ": the resulting spine has zero length");
  }
  Points2 out = resample_polyline(cleaned, n);
  require_simple_spine(out, what);
  return out;
}

}  // namespace

// ---- section blending (declared in common.h)

std::vector<Eigen::VectorXd> detail::key_radii(const std::vector<SectionKey>& keys, int segments) {
  std::vector<Eigen::VectorXd> out;
  out.reserve(keys.size());
  for (const SectionKey& k : keys) out.push_back(cross_section_radii(k.shape, segments));
  return out;
}

Eigen::VectorXd detail::blend_radii(const std::vector<SectionKey>& keys, const std::vector<Eigen::VectorXd>& radii,
                                    double t, int segments) {
  if (keys.empty()) return Eigen::VectorXd::Ones(segments);
  if (t <= keys.front().t) return radii.front();
  if (t >= keys.back().t) return radii.back();
  std::size_t k = 0;
  while (k + 2 < keys.size() && t >= keys[k + 1].t) ++k;
  const double w = detail::smoothstep((t - keys[k].t) / (keys[k + 1].t - keys[k].t));
  return (1.0 - w) * radii[k] + w * radii[k + 1];
}

// ---- creation and validation

CylinderSpec cylinder_from_stroke(const Points2& stroke_px, const View& view, const CylinderOptions& options) {
  validate_view(view);
  if (options.spine_samples < 3) invalid("cylinder_from_stroke: spine_samples must be >= 3");
  if (!(options.default_scale_fraction > 0.0) || !std::isfinite(options.default_scale_fraction)) {
    invalid("cylinder_from_stroke: default_scale_fraction must be finite and > 0");
  }
  if (!(options.min_stroke_length_px >= 0.0) || options.smoothing_iterations < 0 ||
      options.smoothing_iterations > 10000) {
    invalid("cylinder_from_stroke: min_stroke_length_px must be >= 0 and smoothing_iterations in [0, 10000]");
  }
  if (!stroke_px.allFinite()) invalid("cylinder_from_stroke: non-finite stroke point");
  detail::require_moderate(options.default_scale_fraction, "cylinder_from_stroke: default_scale_fraction");
  detail::require_moderate(options.min_stroke_length_px, "cylinder_from_stroke: min_stroke_length_px");
  const Points2 cleaned = remove_close_points(stroke_px, 0.5);
  const double length_px = polyline_length(cleaned);
  if (cleaned.rows() < 2 || length_px < options.min_stroke_length_px || length_px <= 0.0) {
    fail(Kind::kStrokeTooShort, "cylinder_from_stroke: the stroke is too short (" + std::to_string(length_px) +
                                    " px, at least " + std::to_string(options.min_stroke_length_px) +
                                    " px needed); draw a longer spine");
  }
  const Points2 world = smooth_polyline(image_to_world(view, cleaned), options.smoothing_iterations);
  CylinderSpec spec;
  spec.spine = finish_spine(world, options.spine_samples, "cylinder_from_stroke");
  const double scale = options.default_scale_fraction * view_width(view);
  spec.scale_handles = {{0.0, scale}, {1.0, scale}};
  spec.tilt_handles = {{0.0, 0.0}, {1.0, 0.0}};
  spec.director_handles = {{0.5, 0.0}};
  return spec;
}

void validate_cylinder(const CylinderSpec& spec) {
  const Points2& P = spec.spine;
  if (P.rows() < 3) invalid("cylinder: the spine needs >= 3 samples, got " + std::to_string(P.rows()));
  if (!P.allFinite()) invalid("cylinder: non-finite spine point");
  detail::require_moderate(P, "cylinder: the spine's coordinates");
  const double length = polyline_length(P);
  if (!(length > 0.0)) fail(Kind::kStrokeTooShort, "cylinder: the spine has zero length");
  for (Eigen::Index i = 1; i < P.rows(); ++i) {
    if ((P.row(i) - P.row(i - 1)).norm() <= 1e-12 * length) {
      invalid("cylinder: spine samples " + std::to_string(i - 1) + " and " + std::to_string(i) +
              " coincide; resample the spine");
    }
  }
  if (spec.scale_handles.empty()) invalid("cylinder: at least one scale handle is needed");
  if (spec.tilt_handles.empty()) invalid("cylinder: at least one tilt handle is needed");
  check_handle_ts(spec.scale_handles, "scale");
  check_handle_ts(spec.tilt_handles, "tilt");
  check_handle_ts(spec.director_handles, "director");
  check_handle_ts(spec.sections, "cross-section");
  for (const ScaleHandle& h : spec.scale_handles) {
    if (!std::isfinite(h.scale) || h.scale <= 0.0) {
      invalid("cylinder: scale must be finite and > 0, got " + std::to_string(h.scale));
    }
  }
  for (const TiltHandle& h : spec.tilt_handles) {
    if (!std::isfinite(h.angle) || std::abs(h.angle) >= M_PI / 2) {
      invalid("cylinder: tilt must be in (-pi/2, pi/2), got " + std::to_string(h.angle));
    }
  }
  for (const DirectorHandle& h : spec.director_handles) {
    if (!std::isfinite(h.angle)) invalid("cylinder: non-finite director angle");
  }
  for (const SectionKey& k : spec.sections) validate_cross_section(k.shape);
  if (!std::isfinite(spec.cap_start) || spec.cap_start < 0.0 || !std::isfinite(spec.cap_end) || spec.cap_end < 0.0) {
    invalid("cylinder: end-cap protrusions must be finite and >= 0");
  }
  if (!std::isfinite(spec.depth)) invalid("cylinder: non-finite depth");
  detail::require_moderate(spec.depth, "cylinder: depth");
  detail::require_moderate(spec.cap_start, "cylinder: cap_start");
  detail::require_moderate(spec.cap_end, "cylinder: cap_end");
  for (const ScaleHandle& h : spec.scale_handles) detail::require_moderate(h.scale, "cylinder: scale");
  require_simple_spine(P, "cylinder");
}

namespace {

template <typename Handle, typename Value>
void require_finite_handles(const std::vector<Handle>& handles, double t, Value value, const char* what) {
  if (!std::isfinite(t)) invalid(std::string(what) + ": non-finite t");
  for (const Handle& h : handles) {
    if (!std::isfinite(h.t) || !std::isfinite(value(h))) invalid(std::string(what) + ": non-finite handle");
  }
}

}  // namespace

double cylinder_scale_at(const CylinderSpec& spec, double t) {
  if (spec.scale_handles.empty()) invalid("cylinder: at least one scale handle is needed");
  require_finite_handles(spec.scale_handles, t, [](const ScaleHandle& h) { return h.scale; }, "cylinder_scale_at");
  std::vector<double> ts, vs;
  sorted_values(spec.scale_handles, [](const ScaleHandle& h) { return h.scale; }, ts, vs);
  return detail::monotone_cubic(ts, vs, t);
}

double cylinder_director_angle_at(const CylinderSpec& spec, double t) {
  require_finite_handles(spec.director_handles, t, [](const DirectorHandle& h) { return h.angle; },
                         "cylinder_director_angle_at");
  if (spec.director_handles.empty()) return 0.0;
  std::vector<double> ts, vs;
  sorted_values(spec.director_handles, [](const DirectorHandle& h) { return h.angle; }, ts, vs);
  return detail::monotone_cubic(ts, vs, t);
}

// ---- solve (§3.5.1)

namespace {

// The tilt handles as slope constraints dz/ds at their nearest samples;
// handles sharing a sample are averaged (in slope).
std::vector<std::pair<int, double>> tilt_slopes(const CylinderSpec& spec, const Eigen::VectorXd& ts) {
  const Eigen::Index n = ts.size();
  std::vector<double> sum(static_cast<std::size_t>(n), 0.0);
  std::vector<int> count(static_cast<std::size_t>(n), 0);
  for (const TiltHandle& h : spec.tilt_handles) {
    const int i = nearest_sample(ts, h.t);
    sum[static_cast<std::size_t>(i)] += std::tan(h.angle);
    ++count[static_cast<std::size_t>(i)];
  }
  std::vector<std::pair<int, double>> slopes;  // (sample, slope)
  for (Eigen::Index i = 0; i < n; ++i) {
    if (count[static_cast<std::size_t>(i)] > 0) {
      slopes.emplace_back(detail::to_int(i), sum[static_cast<std::size_t>(i)] / count[static_cast<std::size_t>(i)]);
    }
  }
  return slopes;
}

// The spine's z at the samples (arc lengths s): minimise sum_i (z''_i)^2 w_i
// under D z = slope at the constrained samples and mean z = 0.
Eigen::VectorXd spine_depth(const Eigen::VectorXd& s, const std::vector<std::pair<int, double>>& slopes) {
  const Eigen::Index n = s.size();
  const double L = s(n - 1);
  // A sparse KKT system (banded energy, a few constraint rows): near-linear in the sample count. The
  // energy and the slopes do not see a constant, so z_0 = 0 fixes it and the mean is removed after.
  const Eigen::Index m = static_cast<Eigen::Index>(slopes.size()) + 1;
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(static_cast<std::size_t>(9 * n + 6 * m));
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(n + m);
  // Rows scaled to O(1) entries (the energy by h^3, a slope row by h, h the mean spacing): the same
  // minimiser, and a residual test that means the same at every sample count.
  const double spacing = L / static_cast<double>(n - 1);
  for (Eigen::Index i = 1; i + 1 < n; ++i) {
    const double h0 = s(i) - s(i - 1), h1 = s(i + 1) - s(i);
    const double c = 2.0 / (h0 + h1);
    Eigen::Vector3d row(c / h0, -c / h0 - c / h1, c / h1);  // second difference at i
    const double w = 0.5 * (h0 + h1) * spacing * spacing * spacing;
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) entries.emplace_back(i - 1 + a, i - 1 + b, w * row(a) * row(b));
    }
  }
  for (std::size_t k = 0; k < slopes.size(); ++k) {
    const Eigen::Index r = n + static_cast<Eigen::Index>(k);
    for (const auto& [j, w] : derivative_row(s, slopes[k].first)) {
      entries.emplace_back(r, j, w * spacing);
      entries.emplace_back(j, r, w * spacing);
    }
    rhs(r) = slopes[k].second * spacing;
  }
  entries.emplace_back(n + m - 1, 0, 1.0);
  entries.emplace_back(0, n + m - 1, 1.0);
  Eigen::SparseMatrix<double> kkt(n + m, n + m);
  kkt.setFromTriplets(entries.begin(), entries.end());
  Eigen::SparseLU<Eigen::SparseMatrix<double>, Eigen::COLAMDOrdering<int>> lu;
  lu.compute(kkt);
  Eigen::VectorXd sol = lu.info() == Eigen::Success ? Eigen::VectorXd(lu.solve(rhs)) : Eigen::VectorXd();
  if (lu.info() != Eigen::Success || !sol.allFinite() || (kkt * sol - rhs).norm() > 1e-6 * (1.0 + rhs.norm())) {
    invalid("cylinder: the tilt handles are inconsistent (too many for the spine's samples)");
  }
  Eigen::VectorXd z = sol.head(n);
  z.array() -= z.mean();
  return z;
}

// Per-sample tilt and frame (tangent, director d, binormal d_perp) of the
// solved spine: 2D spine P, arc lengths s, depths z, director angles set.
void sample_frames(const Points2& P, const Eigen::VectorXd& s, const Eigen::VectorXd& z, GeneralizedCylinder& gc) {
  const Eigen::Index n = P.rows();
  const Points2 T2 = sample_tangents2(P);
  gc.tilt.resize(n);
  gc.tangent.resize(n, 3);
  gc.director.resize(n, 3);
  gc.binormal.resize(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) {
    double dz = 0.0;
    for (const auto& [j, w] : derivative_row(s, i)) dz += w * z(j);
    gc.tilt(i) = std::atan(dz);
    const Vector3d T = Vector3d(T2(i, 0), T2(i, 1), dz).normalized();
    const Vector3d nrm(-T2(i, 1), T2(i, 0), 0.0);  // normalize(z x T)
    const double phi = gc.director_angle(i);
    const Vector3d d = (std::cos(phi) * nrm + std::sin(phi) * T.cross(nrm)).normalized();
    gc.tangent.row(i) = T.transpose();
    gc.director.row(i) = d.transpose();
    gc.binormal.row(i) = T.cross(d).transpose();
  }
}

}  // namespace

GeneralizedCylinder solve_cylinder(const CylinderSpec& spec) {
  validate_cylinder(spec);
  const Points2& P = spec.spine;
  const Eigen::Index n = P.rows();
  const Eigen::VectorXd s = cumulative_length(P);

  GeneralizedCylinder gc;
  gc.t = s / s(n - 1);
  const Eigen::VectorXd z = spine_depth(s, tilt_slopes(spec, gc.t));
  gc.spine.resize(n, 3);
  gc.spine.leftCols<2>() = P;
  gc.spine.col(2) = z.array() + spec.depth;

  std::vector<double> ts, vs;
  sorted_values(spec.scale_handles, [](const ScaleHandle& h) { return h.scale; }, ts, vs);
  gc.scale.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) gc.scale(i) = detail::monotone_cubic(ts, vs, gc.t(i));
  gc.director_angle.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) gc.director_angle(i) = cylinder_director_angle_at(spec, gc.t(i));
  sample_frames(P, s, z, gc);

  gc.sections = spec.sections;
  std::sort(gc.sections.begin(), gc.sections.end(),
            [](const SectionKey& a, const SectionKey& b) { return a.t < b.t; });
  gc.cap_start = spec.cap_start * gc.scale(0);
  gc.cap_end = spec.cap_end * gc.scale(n - 1);
  return gc;
}

// ---- queries

void validate_solved_cylinder(const GeneralizedCylinder& gc) {
  const Eigen::Index n = gc.spine.rows();
  if (n < 2 || gc.t.size() != n || gc.scale.size() != n || gc.tilt.size() != n || gc.director_angle.size() != n ||
      gc.tangent.rows() != n || gc.director.rows() != n || gc.binormal.rows() != n) {
    invalid("cylinder: not solved (use solve_cylinder): " + std::to_string(n) +
            " spine samples and per-sample arrays of other lengths");
  }
  if (!gc.spine.allFinite() || !gc.t.allFinite() || !gc.scale.allFinite() || !gc.tilt.allFinite() ||
      !gc.director_angle.allFinite() || !gc.tangent.allFinite() || !gc.director.allFinite() ||
      !gc.binormal.allFinite() || !std::isfinite(gc.cap_start) || !std::isfinite(gc.cap_end)) {
    invalid("cylinder: non-finite sample values");
  }
  detail::require_moderate(gc.spine, "cylinder: the spine's coordinates");
  detail::require_moderate(gc.scale, "cylinder: scale");
  detail::require_moderate(gc.cap_start, "cylinder: cap_start");
  detail::require_moderate(gc.cap_end, "cylinder: cap_end");
  if (!(gc.scale.minCoeff() > 0.0)) invalid("cylinder: scale must be > 0 at every sample");
  if (!(gc.t(0) >= 0.0) || !(gc.t(n - 1) <= 1.0) || !(gc.t(n - 1) > gc.t(0))) {
    invalid("cylinder: sample t must rise from 0 to 1");
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    if (i > 0 && gc.t(i) < gc.t(i - 1)) invalid("cylinder: sample t must be non-decreasing");
    if (std::abs(gc.tangent.row(i).norm() - 1.0) > 1e-6 || std::abs(gc.director.row(i).norm() - 1.0) > 1e-6) {
      invalid("cylinder: tangents and directors must have unit length (sample " + std::to_string(i) + ")");
    }
  }
  if (gc.cap_start < 0.0 || gc.cap_end < 0.0) invalid("cylinder: end-cap protrusions must be >= 0");
  for (const SectionKey& k : gc.sections) {
    if (!(k.t >= 0.0 && k.t <= 1.0)) invalid("cylinder: cross-section t must be in [0, 1]");
    validate_cross_section(k.shape);
  }
}

namespace {

// Fractional sample position of t: (segment, weight).
std::pair<Eigen::Index, double> locate(const GeneralizedCylinder& gc, double t) {
  validate_solved_cylinder(gc);
  const Eigen::Index n = gc.t.size();
  if (!std::isfinite(t)) invalid("cylinder: non-finite t");
  t = std::clamp(t, 0.0, 1.0);
  Eigen::Index k = 0;
  while (k + 2 < n && gc.t(k + 1) < t) ++k;
  const double w = (t - gc.t(k)) / (gc.t(k + 1) - gc.t(k));
  return {k, std::clamp(w, 0.0, 1.0)};
}

}  // namespace

double cylinder_tilt_at(const GeneralizedCylinder& gc, double t) {
  const auto [k, w] = locate(gc, t);
  return (1.0 - w) * gc.tilt(k) + w * gc.tilt(k + 1);
}

Vector3d cylinder_spine_point(const GeneralizedCylinder& gc, double t) {
  const auto [k, w] = locate(gc, t);
  return ((1.0 - w) * gc.spine.row(k) + w * gc.spine.row(k + 1)).transpose();
}

double cylinder_spine_length(const GeneralizedCylinder& gc) {
  validate_solved_cylinder(gc);
  double length = 0.0;
  for (Eigen::Index i = 1; i < gc.spine.rows(); ++i) length += (gc.spine.row(i) - gc.spine.row(i - 1)).norm();
  return length;
}

Eigen::VectorXd cylinder_section_radii(const GeneralizedCylinder& gc, int sample, int segments) {
  validate_solved_cylinder(gc);
  if (sample < 0 || sample >= gc.t.size()) invalid("cylinder_section_radii: sample out of range");
  if (segments < 3) invalid("cylinder_section_radii: segments must be >= 3");
  return detail::blend_radii(gc.sections, detail::key_radii(gc.sections, segments), gc.t(sample), segments);
}

Vertices cross_section_curve(const GeneralizedCylinder& gc, double t, int n) {
  if (n < 3) invalid("cross_section_curve: n must be >= 3");
  if (!std::isfinite(t)) invalid("cross_section_curve: non-finite t");
  validate_solved_cylinder(gc);
  const int i = nearest_sample(gc.t, std::clamp(t, 0.0, 1.0));
  const Eigen::VectorXd r = cylinder_section_radii(gc, i, n);
  Vertices out(n, 3);
  for (int j = 0; j < n; ++j) {
    const double a = 2.0 * M_PI * j / n;
    out.row(j) = gc.spine.row(i) +
                 gc.scale(i) * r(j) * (std::cos(a) * gc.director.row(i) + std::sin(a) * gc.binormal.row(i));
  }
  return out;
}

Points2 cross_section_projection(const GeneralizedCylinder& gc, double t, int n) {
  return cross_section_curve(gc, t, n).leftCols<2>();
}

SheetPoint closest_point_on_sheet(const GeneralizedCylinder& gc, const Vector3d& p) {
  validate_solved_cylinder(gc);
  const Eigen::Index n = gc.spine.rows();
  detail::require_moderate(p, "closest_point_on_sheet: the point");
  // Sheet line through the interpolated spine point along the interpolated director.
  auto line_at = [&](Eigen::Index k, double w, Vector3d& o, Vector3d& d) {
    o = ((1.0 - w) * gc.spine.row(k) + w * gc.spine.row(k + 1)).transpose();
    d = ((1.0 - w) * gc.director.row(k) + w * gc.director.row(k + 1)).transpose().normalized();
  };
  auto distance_at = [&](Eigen::Index k, double w) {
    Vector3d o, d;
    line_at(k, w, o, d);
    const Vector3d q = p - o;
    return (q - q.dot(d) * d).norm();
  };
  // Best sample, then golden-section refinement on its two adjacent segments.
  Eigen::Index best_sample = 0;
  double best = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < n; ++i) {
    const double dist = distance_at(std::min(i, n - 2), i == n - 1 ? 1.0 : 0.0);
    if (dist < best) {
      best = dist;
      best_sample = i;
    }
  }
  Eigen::Index best_k = std::min(best_sample, n - 2);
  double best_w = best_sample == n - 1 ? 1.0 : 0.0;
  const double phi = 0.5 * (std::sqrt(5.0) - 1.0);
  for (Eigen::Index k : {best_sample - 1, best_sample}) {
    if (k < 0 || k > n - 2) continue;
    double lo = 0.0, hi = 1.0;
    double x1 = hi - phi * (hi - lo), x2 = lo + phi * (hi - lo);
    double f1 = distance_at(k, x1), f2 = distance_at(k, x2);
    for (int it = 0; it < 60; ++it) {
      if (f1 < f2) {
        hi = x2;
        x2 = x1;
        f2 = f1;
        x1 = hi - phi * (hi - lo);
        f1 = distance_at(k, x1);
      } else {
        lo = x1;
        x1 = x2;
        f1 = f2;
        x2 = lo + phi * (hi - lo);
        f2 = distance_at(k, x2);
      }
    }
    const double w = 0.5 * (lo + hi);
    for (double cand : {w, 0.0, 1.0}) {
      const double f = distance_at(k, cand);
      if (f < best) {
        best = f;
        best_k = k;
        best_w = cand;
      }
    }
  }
  Vector3d o, d;
  line_at(best_k, best_w, o, d);
  const double lambda = (p - o).dot(d);
  SheetPoint out;
  out.tangent_plane.point = o + lambda * d;
  // Tangent plane: spanned by d and d/dw (o + lambda d) on the segment.
  Vector3d o1, d1;
  const double dw = 1e-4;
  const double w2 = best_w + dw <= 1.0 ? best_w + dw : best_w - dw;
  line_at(best_k, w2, o1, d1);
  const Vector3d along = ((o1 + lambda * d1) - (o + lambda * d)) / (w2 - best_w);
  Vector3d normal = d.cross(along);
  if (normal.norm() < 1e-300) normal = d.cross(Vector3d(gc.tangent.row(best_k).transpose()));
  out.tangent_plane.normal = normal.normalized();
  out.t = (1.0 - best_w) * gc.t(best_k) + best_w * gc.t(best_k + 1);
  out.lambda = lambda;
  return out;
}

// ---- handle operations

CylinderSpec drag_scale_handle(const CylinderSpec& spec, int handle, int side, const Vector2d& mouse,
                               bool symmetric) {
  const GeneralizedCylinder gc = solve_cylinder(spec);
  if (handle < 0 || handle >= static_cast<int>(spec.scale_handles.size())) {
    invalid("drag_scale_handle: no scale handle " + std::to_string(handle));
  }
  if (side != 1 && side != -1) invalid("drag_scale_handle: side must be +1 or -1");
  detail::require_moderate(mouse, "drag_scale_handle: the mouse position");
  const int n = detail::to_int(spec.spine.rows());
  const ScaleHandle& h = spec.scale_handles[static_cast<std::size_t>(handle)];
  const int i = nearest_sample(gc.t, h.t);
  const Eigen::VectorXd radii = cylinder_section_radii(gc, i, 64);
  const auto [wplus, wminus] = extents_along_normal(radii, gc.director_angle(i));
  const Vector2d p = spec.spine.row(i).transpose();
  const Vector2d t2 = Vector2d(gc.tangent(i, 0), gc.tangent(i, 1)).normalized();
  const Vector2d n2(-t2.y(), t2.x());
  const double w_drag = side > 0 ? wplus : wminus, w_opp = side > 0 ? wminus : wplus;
  const double min_scale = 1e-3 * polyline_length(spec.spine);

  CylinderSpec out = spec;
  if (symmetric) {
    out.scale_handles[static_cast<std::size_t>(handle)].scale =
        std::max(side * (mouse - p).dot(n2) / w_drag, min_scale);
    validate_cylinder(out);
    return out;
  }
  const Vector2d opposite = p - side * h.scale * w_opp * n2;

  // The spine follows: the handle's sample goes to the new centre, the
  // other scale handles' samples stay (or the far end).
  std::vector<int> fixed;
  for (std::size_t k = 0; k < spec.scale_handles.size(); ++k) {
    if (static_cast<int>(k) == handle) continue;
    const int j = nearest_sample(gc.t, spec.scale_handles[k].t);
    if (j != i && std::find(fixed.begin(), fixed.end(), j) == fixed.end()) fixed.push_back(j);
  }
  if (fixed.empty()) fixed.push_back(i < n / 2 ? n - 1 : 0);
  const CurveEditData data = curve_edit_precompute(spec.spine, fixed, {i});
  // Moving the centre turns the spine, and with it the silhouette line n;
  // a few fixed-point rounds put the new centre on the turned line so the
  // opposite silhouette point really stays.
  Vector2d normal = n2;
  Points2 target(1, 2);
  for (int round = 0; round < 4; ++round) {
    const double width = side * (mouse - opposite).dot(normal);
    const double scale = std::max(width / (wplus + wminus), min_scale);
    const Vector2d centre = opposite + side * scale * w_opp * normal;
    out.scale_handles[static_cast<std::size_t>(handle)].scale = scale;
    target.row(0) = centre.transpose();
    out.spine = finish_spine(curve_edit_solve(data, target), n, "drag_scale_handle");
    const Points2 T = sample_tangents2(out.spine);
    normal = Vector2d(-T(i, 1), T(i, 0));
  }
  validate_cylinder(out);
  return out;
}

double tilt_from_drag(const GeneralizedCylinder& gc, double t, const Vector2d& mouse, double max_angle) {
  if (!mouse.allFinite() || !std::isfinite(t)) invalid("tilt_from_drag: non-finite input");
  detail::require_moderate(mouse, "tilt_from_drag: the mouse position");
  if (!(max_angle > 0.0 && max_angle < M_PI / 2)) invalid("tilt_from_drag: max_angle must be in (0, pi/2)");
  validate_solved_cylinder(gc);
  const int i = nearest_sample(gc.t, std::clamp(t, 0.0, 1.0));
  const Eigen::VectorXd radii = cylinder_section_radii(gc, i, 64);
  const auto [wplus, wminus] = extents_along_normal(radii, gc.director_angle(i));
  const double w = 0.5 * (wplus + wminus);
  const Vector2d c(gc.spine(i, 0), gc.spine(i, 1));
  const Vector2d t2 = Vector2d(gc.tangent(i, 0), gc.tangent(i, 1)).normalized();
  const double ratio = -(mouse - c).dot(t2) / (gc.scale(i) * w);
  const double limit = std::sin(max_angle);
  return std::asin(std::clamp(ratio, -limit, limit));
}

double cap_protrusion_from_drag(const GeneralizedCylinder& gc, int end, const Vector2d& mouse) {
  if (end != 0 && end != 1) invalid("cap_protrusion_from_drag: end must be 0 or 1");
  detail::require_moderate(mouse, "cap_protrusion_from_drag: the mouse position");
  validate_solved_cylinder(gc);
  const Eigen::Index n = gc.spine.rows();
  const Eigen::Index i = end == 0 ? 0 : n - 1;
  const Vector3d T = (end == 0 ? -1.0 : 1.0) * gc.tangent.row(i).transpose();
  const Vector2d out2(T.x(), T.y());
  const Vector2d p(gc.spine(i, 0), gc.spine(i, 1));
  const double e = (mouse - p).dot(out2) / out2.squaredNorm();
  return std::max(e, 0.0) / gc.scale(i);
}

CylinderSpec peel_spine(const CylinderSpec& spec, double grab_t, const Vector2d& target, double peel_rate) {
  validate_cylinder(spec);
  if (!std::isfinite(grab_t) || !target.allFinite()) invalid("peel_spine: non-finite input");
  if (!(peel_rate > 0.0) || !std::isfinite(peel_rate)) invalid("peel_spine: peel_rate must be finite and > 0");
  detail::require_moderate(target, "peel_spine: the target");
  detail::require_moderate(peel_rate, "peel_spine: peel_rate");
  const Points2& P = spec.spine;
  const int n = detail::to_int(P.rows());
  const Eigen::VectorXd s = cumulative_length(P);
  const int g = nearest_sample(s / s(n - 1), std::clamp(grab_t, 0.0, 1.0));
  const Vector2d grabbed = P.row(g).transpose();
  const double spacing = s(n - 1) / (n - 1);
  const double reach = std::max(2.0 * spacing, peel_rate * (target - grabbed).norm());
  std::vector<int> fixed;
  for (int i = 0; i < n; ++i) {
    if (std::abs(s(i) - s(g)) > reach) fixed.push_back(i);
  }
  CylinderSpec out = spec;
  if (fixed.empty()) {
    out.spine.rowwise() += (target - grabbed).transpose();
  } else {
    const CurveEditData data = curve_edit_precompute(P, fixed, {g});
    Points2 pos(1, 2);
    pos.row(0) = target.transpose();
    out.spine = finish_spine(curve_edit_solve(data, pos), n, "peel_spine");
  }
  validate_cylinder(out);
  return out;
}

CylinderSpec oversketch_spine(const CylinderSpec& spec, const Points2& stroke, double snap_distance) {
  validate_cylinder(spec);
  if (!stroke.allFinite()) invalid("oversketch_spine: non-finite stroke point");
  if (!(snap_distance >= 0.0) || !std::isfinite(snap_distance)) {
    invalid("oversketch_spine: snap_distance must be finite and >= 0");
  }
  const Points2& P = spec.spine;
  const double length = polyline_length(P);
  Points2 S = remove_close_points(stroke, 1e-9 * length);
  if (S.rows() < 2 || polyline_length(S) <= 1e-6 * length) {
    fail(Kind::kStrokeTooShort, "oversketch_spine: the over-sketch stroke is too short");
  }
  S = smooth_polyline(S, 3);
  const Vector2d first = S.row(0).transpose(), last = S.row(S.rows() - 1).transpose();
  const PolylinePoint cs = closest_point_on_polyline(P, first);
  const PolylinePoint ce = closest_point_on_polyline(P, last);
  const bool near_start = cs.distance <= snap_distance, near_end = ce.distance <= snap_distance;
  const Eigen::VectorXd ts = arc_length_parameters(P);

  std::vector<Vector2d> pts;
  auto spine_until = [&](double t, const Vector2d& at) {  // spine samples with t_i < t, then `at`
    for (Eigen::Index i = 0; i < P.rows() && ts(i) < t; ++i) pts.push_back(P.row(i).transpose());
    pts.push_back(at);
  };
  auto spine_from = [&](double t, const Vector2d& at) {  // `at`, then samples with t_i > t
    pts.push_back(at);
    for (Eigen::Index i = 0; i < P.rows(); ++i) {
      if (ts(i) > t) pts.push_back(P.row(i).transpose());
    }
  };
  auto stroke_points = [&](bool reversed) {
    for (Eigen::Index k = 0; k < S.rows(); ++k) pts.push_back(S.row(reversed ? S.rows() - 1 - k : k).transpose());
  };
  // Direction of the stroke over its first (last) few percent.
  const Vector2d dir_start = (polyline_point(S, 0.05) - first).normalized();
  const Vector2d dir_end = (last - polyline_point(S, 0.95)).normalized();

  if (near_start && near_end) {
    if (cs.t <= ce.t) {
      spine_until(cs.t, cs.point);
      stroke_points(false);
      spine_from(ce.t, ce.point);
    } else {
      spine_until(ce.t, ce.point);
      stroke_points(true);
      spine_from(cs.t, cs.point);
    }
  } else if (near_start) {
    if (dir_start.dot(polyline_tangent(P, cs.t)) >= 0.0) {
      spine_until(cs.t, cs.point);
      stroke_points(false);
    } else {
      stroke_points(true);
      spine_from(cs.t, cs.point);
    }
  } else if (near_end) {
    if (dir_end.dot(polyline_tangent(P, ce.t)) >= 0.0) {
      stroke_points(false);
      spine_from(ce.t, ce.point);
    } else {
      spine_until(ce.t, ce.point);
      stroke_points(true);
    }
  } else {
    stroke_points(false);
  }
  Points2 joined(static_cast<Eigen::Index>(pts.size()), 2);
  for (std::size_t k = 0; k < pts.size(); ++k) joined.row(static_cast<Eigen::Index>(k)) = pts[k].transpose();
  CylinderSpec out = spec;
  out.spine = finish_spine(joined, detail::to_int(P.rows()), "oversketch_spine");
  validate_cylinder(out);
  return out;
}

namespace {

template <typename Handle>
CylinderSpec remove_handle(const CylinderSpec& spec, std::vector<Handle> CylinderSpec::*member, int index,
                           const char* what) {
  validate_cylinder(spec);  // as the add_* operations: a bad spec never passes through
  const std::vector<Handle>& list = spec.*member;
  if (index < 0 || index >= static_cast<int>(list.size())) {
    invalid(std::string("remove ") + what + " handle: no handle " + std::to_string(index));
  }
  if (list.size() == 1) {
    fail(Kind::kLastHandle, std::string("a cylinder keeps at least one ") + what + " handle");
  }
  CylinderSpec out = spec;
  (out.*member).erase((out.*member).begin() + index);
  return out;
}

void check_new_t(double t) {
  if (!std::isfinite(t) || t < 0.0 || t > 1.0) invalid("add handle: t must be in [0, 1]");
}

}  // namespace

namespace {

// Handles are kept in t order: a new one goes before the first with a larger t.
template <typename Handle>
void insert_in_t_order(std::vector<Handle>& handles, const Handle& handle) {
  const auto at = std::upper_bound(handles.begin(), handles.end(), handle.t,
                                   [](double t, const Handle& h) { return t < h.t; });
  handles.insert(at, handle);
}

}  // namespace

CylinderSpec add_scale_handle(const CylinderSpec& spec, double t) {
  validate_cylinder(spec);
  check_new_t(t);
  CylinderSpec out = spec;
  insert_in_t_order(out.scale_handles, {t, cylinder_scale_at(spec, t)});
  validate_cylinder(out);
  return out;
}

CylinderSpec add_tilt_handle(const CylinderSpec& spec, double t) {
  const GeneralizedCylinder gc = solve_cylinder(spec);
  check_new_t(t);
  CylinderSpec out = spec;
  insert_in_t_order(out.tilt_handles, {t, cylinder_tilt_at(gc, t)});
  validate_cylinder(out);
  return out;
}

CylinderSpec add_director_handle(const CylinderSpec& spec, double t) {
  validate_cylinder(spec);
  check_new_t(t);
  CylinderSpec out = spec;
  insert_in_t_order(out.director_handles, {t, cylinder_director_angle_at(spec, t)});
  validate_cylinder(out);
  return out;
}

CylinderSpec remove_scale_handle(const CylinderSpec& spec, int index) {
  return remove_handle(spec, &CylinderSpec::scale_handles, index, "scale");
}

CylinderSpec remove_tilt_handle(const CylinderSpec& spec, int index) {
  return remove_handle(spec, &CylinderSpec::tilt_handles, index, "tilt");
}

CylinderSpec remove_director_handle(const CylinderSpec& spec, int index) {
  return remove_handle(spec, &CylinderSpec::director_handles, index, "director");
}

}  // namespace depict::annotate
