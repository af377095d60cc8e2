#include "depict/touch/two_finger_similarity.h"

#include <algorithm>
#include <cmath>
#include <complex>

namespace depict::touch {

namespace {

using Complex = std::complex<double>;

Complex to_complex(const Point2& p) { return {p.x, p.y}; }

}  // namespace

Similarity2D Similarity2D::from_parts(double scale, double rotation, double tx, double ty) {
  return {scale * std::cos(rotation), scale * std::sin(rotation), tx, ty};
}

double Similarity2D::scale() const { return std::hypot(a_re, a_im); }

double Similarity2D::rotation() const { return std::atan2(a_im, a_re); }

Point2 Similarity2D::apply(const Point2& p) const {
  return {a_re * p.x - a_im * p.y + tx, a_im * p.x + a_re * p.y + ty};
}

Similarity2D Similarity2D::inverse() const {
  // z = a^-1 (w - b)
  const Complex inv = 1.0 / Complex(a_re, a_im);
  const Complex b = -inv * Complex(tx, ty);
  return {inv.real(), inv.imag(), b.real(), b.imag()};
}

Similarity2D Similarity2D::then(const Similarity2D& next) const {
  // next(this(z)) = a2 (a1 z + b1) + b2
  const Complex a1(a_re, a_im), b1(tx, ty), a2(next.a_re, next.a_im), b2(next.tx, next.ty);
  const Complex a = a2 * a1;
  const Complex b = a2 * b1 + b2;
  return {a.real(), a.imag(), b.real(), b.imag()};
}

std::optional<Similarity2D> similarity_from_two_fingers(const Point2& p0, const Point2& p1,
                                                        const Point2& q0, const Point2& q1,
                                                        double min_separation) {
  const Complex dp = to_complex(p1) - to_complex(p0);
  if (std::abs(dp) < min_separation) return std::nullopt;
  // Fig. 1.3: the finger segment p0p1 maps onto q0q1.
  const Complex a = (to_complex(q1) - to_complex(q0)) / dp;
  // Anchored at the midpoints: both fingers' residuals are then of the
  // same (rounding) size instead of all of it landing on finger 1.
  const Complex pm = 0.5 * (to_complex(p0) + to_complex(p1));
  const Complex qm = 0.5 * (to_complex(q0) + to_complex(q1));
  const Complex b = qm - a * pm;
  // Fingers so close that the scale overflows (a min_separation near 0): no similarity.
  if (!std::isfinite(a.real()) || !std::isfinite(a.imag()) || !std::isfinite(b.real()) || !std::isfinite(b.imag())) {
    return std::nullopt;
  }
  return Similarity2D{a.real(), a.imag(), b.real(), b.imag()};
}

TwoFingerPlacement::TwoFingerPlacement(double width, double height)
    : width_(width), height_(height) {}

Similarity2D TwoFingerPlacement::segment() const {
  if (fingers_.size() == 2) {
    if (auto s = similarity_from_two_fingers(fingers_[0].start, fingers_[1].start,
                                             fingers_[0].current, fingers_[1].current)) {
      return *s;
    }
  }
  if (fingers_.empty()) return Similarity2D::identity();
  // One finger, or two that went down on the same point: translation.
  return Similarity2D::translation(fingers_[0].current.x - fingers_[0].start.x,
                                   fingers_[0].current.y - fingers_[0].start.y);
}

void TwoFingerPlacement::rebase() {
  base_ = base_.then(segment());
  for (Finger& f : fingers_) f.start = f.current;
}

std::optional<TwoFingerPlacement::Update> TwoFingerPlacement::update(const TouchFrame& frame) {
  const bool was_active = active();
  bool set_changed = false;
  // Positions first, with the set of driving fingers as it was.
  for (const TouchContact& c : frame.contacts) {
    for (Finger& f : fingers_) {
      if (f.id == c.id) f.current = {c.x * width_, c.y * height_};
    }
  }
  // Lifted driving fingers leave; their last position counts.
  for (const TouchContact& c : frame.contacts) {
    if (c.phase != TouchPhase::up) continue;
    auto it = std::find_if(fingers_.begin(), fingers_.end(),
                           [&](const Finger& f) { return f.id == c.id; });
    if (it == fingers_.end()) continue;
    if (!set_changed) rebase();
    set_changed = true;
    fingers_.erase(it);
  }
  // A finger that goes down joins while fewer than two drive; one already
  // down (a third finger whose turn comes) does not, so that the texture
  // does not jump to a finger that was ignored until now.
  for (const TouchContact& c : frame.contacts) {
    if (fingers_.size() >= 2 || c.phase == TouchPhase::up) continue;
    const bool known = std::any_of(fingers_.begin(), fingers_.end(),
                                   [&](const Finger& f) { return f.id == c.id; });
    if (known || c.phase != TouchPhase::down) continue;
    if (!set_changed) rebase();
    set_changed = true;
    const Point2 p{c.x * width_, c.y * height_};
    fingers_.push_back({c.id, p, p});
  }

  if (!was_active && !active()) return std::nullopt;
  Update u;
  u.began = !was_active;
  if (u.began) base_ = Similarity2D::identity();
  u.transform = base_.then(segment());
  u.fingers = static_cast<int>(fingers_.size());
  u.ended = was_active && !active();
  if (u.ended) base_ = Similarity2D::identity();
  return u;
}

}  // namespace depict::touch
