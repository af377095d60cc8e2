// Shading strokes as the user draws them (thesis ch.2 §2.5.1, §2.5.3): the
// base curve, its attributes, the target intensity of the two blend modes
// and the weighting profile h(r) that realises width and softness.
//
// All image quantities are in pixels of the Camera the stroke is drawn in.
#pragma once

#include <Eigen/Core>

namespace depict::shading {

// #points by 2 image positions in pixels, in drawing order.
using Curve2 = Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>;

enum class StrokeKind {
  kShading,          // constrains normals so that rho(n) = I_trg (§2.5.2)
  kSilhouette,       // constrains normals perpendicular to the view (§2.5.3)
  kHighlightMotion,  // moves a highlight from the first point to the last (Fig. 2.12)
};

enum class BlendMode {
  kReplace,   // I_trg = alpha I_v + (1 - alpha) I_0,            I_v in [0, 1]
  kMultiply,  // I_trg = alpha min(1, I_v I_0) + (1 - alpha) I_0, I_v in [0, 1.5]
};

struct StrokeAttributes {
  StrokeKind kind = StrokeKind::kShading;
  BlendMode mode = BlendMode::kMultiply;
  double width = 20.0;    // w, pixels, > 0
  double softness = 0.5;  // f in [0, 1]: 0 sharp crease, 1 smoothest
  double opacity = 1.0;   // alpha in [0, 1] (shading strokes only)
  double value = 0.5;     // I_v (shading strokes only), range by mode above
  // Reverse the rotation direction that the stroke would choose by default
  // (the slope ambiguity of §2.3, Fig. 2.4b).
  bool flip_slope = false;

  // Throws std::invalid_argument naming the attribute out of range.
  void validate() const;
};

// Target intensity I_trg of a point with current intensity I_0 (§2.5.1).
// Throws nothing; the inputs are the caller's responsibility (validate()).
double target_intensity(BlendMode mode, double original, double value, double opacity);

// Base curve smoothing (§2.6.1: "smoothed by subsampling and spline
// interpolation"): keeps the first point and then every point at least
// `spacing` pixels from the last kept one (the last input point is always
// kept, replacing the last kept point if closer than spacing/2), then
// samples a centripetal Catmull-Rom spline through the kept points so that
// consecutive output points are at most `step` pixels apart. The output
// starts at the first input point and ends at the last kept point.
// A curve whose points all lie within spacing/2 of the first (a tap)
// returns a single row. Throws std::invalid_argument for an empty curve,
// non-finite points, or spacing or step <= 0.
Curve2 smooth_base_curve(const Eigen::Ref<const Curve2>& points, double spacing = 6.0, double step = 1.0);

// Arc length of a polyline, pixels.
double curve_length(const Eigen::Ref<const Curve2>& curve);

// The quadratic spline B of §2.5.3 with B(0) = 1, B(+-1) = B'(+-1) = 0 and
// support [-1, 1]: the uniform quadratic B-spline rescaled to it,
//   B(t) = 1 - 2 t^2        for |t| <= 1/2,
//          2 (1 - |t|)^2    for 1/2 <= |t| <= 1,   0 beyond.
double quadratic_bump(double t);

// The weighting function h(r) of eq. 2.3 across a stroke of width w:
//
//   h(r) = 1 - c B((|r| - w/2) / d)  for | |r| - w/2 | <= d,   1 elsewhere,
//
// i.e. a dip of depth c and half-width d centred on each stroke boundary.
// (r is the unsigned image distance to the base curve; the thesis' signed
// form is symmetric.) If the two dips overlap (d > w/2) the smaller value
// of the two is used.
struct WeightProfile {
  double width = 1.0;  // w, pixels
  double d = 0.5;      // dip half-width, pixels
  double c = 0.5;      // dip depth in [0, 1)

  double operator()(double r) const;

  // The profile with dip half-width d for softness f from the condition
  // (1 - c) / d = f of §2.5.3, with d measured in units of the stroke's
  // half-width so that f is dimensionless: c = 1 - f d / (w / 2). d is
  // clamped to [1e-6 w, w / 2] so c stays in [0, 1]; then c is capped at
  // 1 - min_weight so that h > 0 and the energy stays positive definite.
  static WeightProfile from_softness(double width, double softness, double d,
                                     double min_weight = 1e-4);
};

}  // namespace depict::shading
