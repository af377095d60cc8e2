// Two-finger texture placement (thesis §1.3, Fig. 1.3): "two fingers
// completely determine the texture's translation, rotation, and scale".
//
// Two points p0, p1 where the fingers went down and two points q0, q1 where
// they are now determine exactly one 2D similarity S (uniform scale,
// rotation, translation) with S(p0) = q0 and S(p1) = q1. Composing the
// texture's placement at touch-down with S keeps the texture point that
// was under each finger under that finger. In complex numbers,
//
//   S(z) = a z + b,   a = (q1 - q0) / (p1 - p0),   b = q0 - a p0,
//
// with scale |a| and rotation arg a.
//
// Coordinates must be isotropic (pixels, mm): TouchContact x, y are
// normalized per axis and a non-square device would turn a rotation into a
// shear. Scale them by the region's or the device's size first.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "depict/touch/slot_state_machine.h"

namespace depict::touch {

struct Point2 {
  double x = 0.0;
  double y = 0.0;
};

// z -> a z + b with a = a_re + i a_im, b = tx + i ty. As a 2x3 matrix:
//   [ a_re  -a_im  tx ]
//   [ a_im   a_re  ty ]
// The rotation angle turns +x towards +y of the coordinate frame used; in
// a y-down frame (screen pixels) a positive angle is clockwise on screen.
struct Similarity2D {
  double a_re = 1.0;
  double a_im = 0.0;
  double tx = 0.0;
  double ty = 0.0;

  static Similarity2D identity() { return {}; }
  static Similarity2D translation(double dx, double dy) { return {1.0, 0.0, dx, dy}; }
  // S(z) = scale e^{i rotation} z + (tx, ty)
  static Similarity2D from_parts(double scale, double rotation, double tx, double ty);

  double scale() const;     // |a|
  double rotation() const;  // arg a in (-pi, pi]
  Point2 apply(const Point2& p) const;
  // The inverse map; requires scale() > 0.
  Similarity2D inverse() const;
  // this, then next: (next ∘ this)(z) = next(this(z)).
  Similarity2D then(const Similarity2D& next) const;
};

// Fingers closer than this at touch-down (in the caller's units) define no
// rotation or scale.
inline constexpr double kMinFingerSeparation = 1e-9;

// The similarity with S(p0) = q0 and S(p1) = q1. nullopt when
// |p1 - p0| < min_separation, or when they are so close that the similarity
// overflows (a min_separation of 0). If the fingers now coincide (q0 = q1) the
// result has scale 0: callers clamp the scale to what the texture allows.
std::optional<Similarity2D> similarity_from_two_fingers(const Point2& p0, const Point2& p1,
                                                        const Point2& q0, const Point2& q1,
                                                        double min_separation = kMinFingerSeparation);

// Follows a two-finger placement gesture over a frame sequence and reports
// the transform from the start of the gesture to now.
//
// The first two contacts down drive the gesture; others are ignored. With
// two fingers the transform is similarity_from_two_fingers; with one (the
// other lifted, or not down yet) it is the translation of that finger.
// When the driving set changes (a second finger arrives, one lifts and
// another takes its place), the transform so far is kept and the new
// fingers continue from where they are, so the texture never jumps. The
// gesture ends when no driving finger is left.
class TwoFingerPlacement {
 public:
  struct Update {
    Similarity2D transform;  // from the gesture's start to this frame
    int fingers = 0;         // driving fingers down after this frame (0, 1, 2)
    bool began = false;      // the gesture started in this frame
    bool ended = false;      // the last driving finger lifted in this frame
  };

  // TouchContact x, y are multiplied by width and height to get isotropic
  // coordinates (for example the viewport region in pixels, or the
  // device's length_mm()); the transform is in those units.
  TwoFingerPlacement(double width, double height);

  // nullopt when the frame neither continues nor starts a gesture.
  std::optional<Update> update(const TouchFrame& frame);
  bool active() const { return !fingers_.empty(); }

 private:
  struct Finger {
    std::uint64_t id = 0;
    Point2 start;    // where the current segment began
    Point2 current;
  };
  Similarity2D segment() const;
  void rebase();

  double width_;
  double height_;
  std::vector<Finger> fingers_;  // at most 2, in the order they went down
  Similarity2D base_;            // transform of the finished segments
};

}  // namespace depict::touch
