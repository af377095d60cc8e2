#include "depict/annotate/surface.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <limits>
#include <memory>
#include <mutex>
#include <system_error>
#include <thread>

#include <Eigen/Geometry>

#include "common.h"

// The distance field's AVX2 kernel (GCC / Clang on x86-64; chosen at run time).
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define DEPICT_FIELD_AVX2 1
#include <immintrin.h>
#else
#define DEPICT_FIELD_AVX2 0
#endif

namespace depict::annotate {

using detail::invalid;
using Eigen::Vector2d;
using Eigen::Vector3d;

void validate_surface_options(const SurfaceOptions& o) {
  // Upper bounds keep a mesh's size and the work in reach (4096 x 4096 is 16M vertices).
  if (o.segments < 3 || o.segments > 4096) {
    invalid("surface options: segments must be in [3, 4096], got " + std::to_string(o.segments));
  }
  if (o.cap_rings < 1 || o.cap_rings > 4096) {
    invalid("surface options: cap_rings must be in [1, 4096], got " + std::to_string(o.cap_rings));
  }
  if (o.ellipsoid_rings < 2 || o.ellipsoid_rings > 4096) {
    invalid("surface options: ellipsoid_rings must be in [2, 4096], got " + std::to_string(o.ellipsoid_rings));
  }
  if (o.field_exponent < 1 || o.field_exponent > 16) invalid("surface options: field_exponent must be in [1, 16]");
  if (!(o.field_radius_factor > 1.0) || !std::isfinite(o.field_radius_factor)) {
    invalid("surface options: field_radius_factor must be finite and > 1");
  }
  if (!(o.turn_tolerance > 0.0) || !std::isfinite(o.turn_tolerance)) {
    invalid("surface options: turn_tolerance must be finite and > 0");
  }
  detail::require_moderate(o.field_radius_factor, "surface options: field_radius_factor");
  detail::require_moderate(o.turn_tolerance, "surface options: turn_tolerance");
  if (o.max_steps < 1 || o.max_steps > 100000) invalid("surface options: max_steps must be in [1, 100000]");
  if (o.threads < 1 || o.threads > 256) {
    invalid("surface options: threads must be in [1, 256], got " + std::to_string(o.threads));
  }
  if (!(o.stop_coherence >= 0.0 && o.stop_coherence < o.slow_coherence && o.slow_coherence <= 1.0)) {
    invalid("surface options: need 0 <= stop_coherence < slow_coherence <= 1");
  }
}

// ---- smoothed distance field

namespace {

Vector3d chord_direction(const Vertices& spine, bool start) {
  const Eigen::Index n = spine.rows();
  if (n < 2) invalid("SmoothedDistanceField: needs >= 2 spine points");
  const Vector3d d = start ? Vector3d(spine.row(0) - spine.row(1)) : Vector3d(spine.row(n - 1) - spine.row(n - 2));
  if (!(d.norm() > 0.0)) invalid("SmoothedDistanceField: repeated spine point at an end");
  return d.normalized();
}

}  // namespace

SmoothedDistanceField::SmoothedDistanceField(const Vertices& spine, double reach, int exponent,
                                             double radius_factor)
    : SmoothedDistanceField(spine, reach, exponent, radius_factor, chord_direction(spine, true), 0.0,
                            chord_direction(spine, false), 0.0) {}

SmoothedDistanceField::SmoothedDistanceField(const Vertices& spine, double reach, int exponent,
                                             double radius_factor, const Vector3d& start_direction,
                                             double start_length, const Vector3d& end_direction,
                                             double end_length)
    : exponent_(exponent) {
  if (spine.rows() < 2 || !spine.allFinite()) invalid("SmoothedDistanceField: needs >= 2 finite spine points");
  if (!(reach > 0.0) || !std::isfinite(reach)) invalid("SmoothedDistanceField: reach must be finite and > 0");
  if (exponent < 1 || !(radius_factor > 1.0) || !std::isfinite(radius_factor)) {
    invalid("SmoothedDistanceField: exponent must be >= 1 and radius_factor > 1");
  }
  if (!start_direction.allFinite() || !end_direction.allFinite() || std::abs(start_direction.norm() - 1.0) > 1e-9 ||
      std::abs(end_direction.norm() - 1.0) > 1e-9 || !(start_length >= 0.0) || !(end_length >= 0.0) ||
      !std::isfinite(start_length) || !std::isfinite(end_length)) {
    invalid("SmoothedDistanceField: extension directions must be unit vectors and lengths finite, >= 0");
  }
  radius_ = radius_factor * reach;
  const Eigen::Index n = spine.rows();
  std::vector<Vector3d> ends;  // a_j, b_j of every segment, for the chunk spheres
  auto add = [&](const Vector3d& a, const Vector3d& b) {
    ends.push_back(a);
    ends.push_back(b);
    const Vector3d ab = b - a;
    ax_.push_back(a.x());
    ay_.push_back(a.y());
    az_.push_back(a.z());
    abx_.push_back(ab.x());
    aby_.push_back(ab.y());
    abz_.push_back(ab.z());
    inv_len2_.push_back(1.0 / ab.squaredNorm());
    weight_.push_back(ab.norm());
  };
  // Straight extensions beyond both ends, spaced like the end segments, so
  // the end rings see the field of a continuing tube (and the end-cap
  // rings start on them). They reach R beyond the caps.
  auto extension = [&](const Vector3d& end, const Vector3d& dir, double h, double length, bool before) {
    if (!(h > 0.0)) invalid("SmoothedDistanceField: repeated spine point at an end");
    const int count = static_cast<int>(std::min(4000.0, std::ceil((length + radius_) / h)));
    std::vector<Vector3d> pts;
    for (int k = 0; k <= count; ++k) pts.push_back(end + dir * (h * k));
    if (before) {
      for (int k = count; k > 0; --k) add(pts[static_cast<std::size_t>(k)], pts[static_cast<std::size_t>(k - 1)]);
    } else {
      for (int k = 0; k < count; ++k) add(pts[static_cast<std::size_t>(k)], pts[static_cast<std::size_t>(k + 1)]);
    }
  };
  extension(spine.row(0).transpose(), start_direction, (spine.row(1) - spine.row(0)).norm(), start_length, true);
  for (Eigen::Index i = 0; i + 1 < n; ++i) {
    const Vector3d a = spine.row(i).transpose(), b = spine.row(i + 1).transpose();
    if (!((b - a).norm() > 0.0)) invalid("SmoothedDistanceField: repeated spine point");
    add(a, b);
  }
  extension(spine.row(n - 1).transpose(), end_direction, (spine.row(n - 1) - spine.row(n - 2)).norm(), end_length,
            false);
  segments_ = static_cast<int>(ax_.size());
  // Pad to whole chunks with zero-weight copies of the last segment (their
  // terms are exactly 0), so a chunk is always kChunk lanes.
  while (ax_.size() % kChunk != 0) {
    for (std::vector<double>* column : {&ax_, &ay_, &az_, &abx_, &aby_, &abz_, &inv_len2_}) {
      column->push_back(column->back());
    }
    weight_.push_back(0.0);
  }
  for (std::size_t first = 0; first < ends.size(); first += 2 * kChunk) {
    const std::size_t last = std::min(ends.size(), first + 2 * kChunk);
    Eigen::AlignedBox3d box;
    for (std::size_t e = first; e < last; ++e) box.extend(ends[e]);
    const Vector3d centre = box.center();
    double bound = 0.0;
    for (std::size_t e = first; e < last; ++e) bound = std::max(bound, (ends[e] - centre).norm());
    chunk_x_.push_back(centre.x());
    chunk_y_.push_back(centre.y());
    chunk_z_.push_back(centre.z());
    chunk_radius_.push_back(bound);
  }
}

namespace {

// q^-(k+2) from q^2, unrolled for the compile-time exponent K (even K
// needs no square root).
template <int K>
inline double inverse_power(double q2) {
  const double inv = 1.0 / q2;
  double p = inv;
  for (int e = 1; e < (K + 2) / 2; ++e) p *= inv;
  if constexpr (K % 2 == 1) p /= std::sqrt(q2);
  return p;
}

constexpr std::size_t kLanes = static_cast<std::size_t>(SmoothedDistanceField::kChunk);

// The terms of one chunk of segments, one lane per segment: the gradient
// term's components and its length (c |x - c_j|); exactly 0 where a
// segment has no term.
struct ChunkTerms {
  double x[kLanes], y[kLanes], z[kLanes], length[kLanes];
};

// Pointers to the field's segment columns (see SmoothedDistanceField).
struct SegmentColumns {
  const double *ax, *ay, *az, *abx, *aby, *abz, *inv_len2, *weight;
};

// The terms of segments base .. base + kChunk - 1 at x, one at a time.
template <int K>
void chunk_terms(const SegmentColumns& s, std::size_t base, const Vector3d& x, double inv_r2, double k,
                 ChunkTerms& out) {
  for (std::size_t l = 0; l < kLanes; ++l) {
    const std::size_t j = base + l;
    const double px = x.x() - s.ax[j], py = x.y() - s.ay[j], pz = x.z() - s.az[j];
    double u = (px * s.abx[j] + py * s.aby[j] + pz * s.abz[j]) * s.inv_len2[j];
    u = u < 0.0 ? 0.0 : (u > 1.0 ? 1.0 : u);
    const double wx = px - u * s.abx[j], wy = py - u * s.aby[j], wz = pz - u * s.abz[j];
    const double q2 = (wx * wx + wy * wy + wz * wz) * inv_r2;
    if (q2 >= 1.0 || q2 < 1e-24) {  // outside the support, or on the segment (singular)
      out.x[l] = out.y[l] = out.z[l] = out.length[l] = 0.0;
      continue;
    }
    double p;
    if constexpr (K > 0) {
      p = inverse_power<K>(q2);
    } else {
      p = std::pow(q2, -0.5 * (k + 2.0));
    }
    const double one_minus = 1.0 - q2;
    const double c = s.weight[j] * p * one_minus * (k * one_minus + 4.0 * q2);
    out.x[l] = c * wx;
    out.y[l] = c * wy;
    out.z[l] = c * wz;
    out.length[l] = c * std::sqrt(q2);  // |term| up to the common factor R
  }
}

#if DEPICT_FIELD_AVX2
// The same terms four lanes at a time with AVX2 (chosen at run time where
// the CPU has it). Every lane does the scalar version's IEEE operations in
// the same order, and no fused multiply-add (not enabled for this
// function), so each term is bit for bit the scalar one; max/min/compare
// operand orders reproduce the scalar clamps and tests, NaN included.
template <int K>
__attribute__((target("avx2"))) void chunk_terms_avx2(const SegmentColumns& s, std::size_t base, const Vector3d& x,
                                                      double inv_r2, double k, ChunkTerms& out) {
  const __m256d zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0), tiny = _mm256_set1_pd(1e-24);
  const __m256d filler = _mm256_set1_pd(0.5), kv = _mm256_set1_pd(k), four = _mm256_set1_pd(4.0);
  const __m256d scale = _mm256_set1_pd(inv_r2);
  const __m256d xx = _mm256_set1_pd(x.x()), xy = _mm256_set1_pd(x.y()), xz = _mm256_set1_pd(x.z());
  for (std::size_t l = 0; l < kLanes; l += 4) {
    const std::size_t j = base + l;
    const __m256d abx = _mm256_loadu_pd(s.abx + j), aby = _mm256_loadu_pd(s.aby + j), abz = _mm256_loadu_pd(s.abz + j);
    const __m256d px = _mm256_sub_pd(xx, _mm256_loadu_pd(s.ax + j));
    const __m256d py = _mm256_sub_pd(xy, _mm256_loadu_pd(s.ay + j));
    const __m256d pz = _mm256_sub_pd(xz, _mm256_loadu_pd(s.az + j));
    __m256d u = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(px, abx), _mm256_mul_pd(py, aby)), _mm256_mul_pd(pz, abz));
    u = _mm256_mul_pd(u, _mm256_loadu_pd(s.inv_len2 + j));
    u = _mm256_min_pd(one, _mm256_max_pd(zero, u));  // = u < 0 ? 0 : (u > 1 ? 1 : u)
    const __m256d wx = _mm256_sub_pd(px, _mm256_mul_pd(u, abx));
    const __m256d wy = _mm256_sub_pd(py, _mm256_mul_pd(u, aby));
    const __m256d wz = _mm256_sub_pd(pz, _mm256_mul_pd(u, abz));
    const __m256d q2 = _mm256_mul_pd(
        _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(wx, wx), _mm256_mul_pd(wy, wy)), _mm256_mul_pd(wz, wz)), scale);
    // live = !(q2 >= 1) && !(q2 < 1e-24), as the scalar test.
    const __m256d live = _mm256_and_pd(_mm256_cmp_pd(q2, one, _CMP_NGE_UQ), _mm256_cmp_pd(q2, tiny, _CMP_NLT_UQ));
    const __m256d q2_live = _mm256_blendv_pd(filler, q2, live);  // finite terms in the dead lanes
    const __m256d inv = _mm256_div_pd(one, q2_live);
    __m256d p = inv;
    for (int e = 1; e < (K + 2) / 2; ++e) p = _mm256_mul_pd(p, inv);
    const __m256d root = _mm256_sqrt_pd(q2_live);
    if constexpr (K % 2 == 1) p = _mm256_div_pd(p, root);
    const __m256d one_minus = _mm256_sub_pd(one, q2_live);
    __m256d c = _mm256_mul_pd(_mm256_mul_pd(_mm256_loadu_pd(s.weight + j), p), one_minus);
    c = _mm256_mul_pd(c, _mm256_add_pd(_mm256_mul_pd(kv, one_minus), _mm256_mul_pd(four, q2_live)));
    c = _mm256_and_pd(c, live);
    _mm256_storeu_pd(out.x + l, _mm256_mul_pd(c, wx));
    _mm256_storeu_pd(out.y + l, _mm256_mul_pd(c, wy));
    _mm256_storeu_pd(out.z + l, _mm256_mul_pd(c, wz));
    _mm256_storeu_pd(out.length + l, _mm256_mul_pd(c, root));
  }
}

bool cpu_has_avx2() {
  static const bool has = __builtin_cpu_supports("avx2") != 0;
  return has;
}
#endif

// chunk_terms, with the AVX2 kernel where `simd` (vectorized()) says so.
template <int K>
void chunk_terms_dispatch(bool simd, const SegmentColumns& s, std::size_t base, const Vector3d& x, double inv_r2,
                          double k, ChunkTerms& out) {
#if DEPICT_FIELD_AVX2
  if constexpr (K > 0) {
    if (simd) {
      chunk_terms_avx2<K>(s, base, x, inv_r2, k, out);
      return;
    }
  }
#endif
  (void)simd;
  chunk_terms<K>(s, base, x, inv_r2, k, out);
}

}  // namespace

bool SmoothedDistanceField::vectorized() const {
#if DEPICT_FIELD_AVX2
  return !scalar_kernel_ && cpu_has_avx2() && exponent_ % 2 == 0 && exponent_ <= 6;
#else
  return false;
#endif
}

template <int K>
void SmoothedDistanceField::accumulate(const Vector3d& x, double& gx, double& gy, double& gz, double& total) const {
  const double inv_r2 = 1.0 / (radius_ * radius_);
  const double k = static_cast<double>(K > 0 ? K : exponent_);
  const SegmentColumns columns{ax_.data(),  ay_.data(),  az_.data(),       abx_.data(),
                               aby_.data(), abz_.data(), inv_len2_.data(), weight_.data()};
  const bool simd = K > 0 && vectorized();
  ChunkTerms terms;
  double sx = gx, sy = gy, sz = gz, st = total;  // locals: the sums stay in registers
  for (std::size_t chunk = 0; chunk < chunk_radius_.size(); ++chunk) {
    // Every point of the chunk is within chunk_radius of its centre: if
    // the centre is farther than R + chunk_radius, every q >= 1.
    const double cx = x.x() - chunk_x_[chunk], cy = x.y() - chunk_y_[chunk], cz = x.z() - chunk_z_[chunk];
    const double skip = radius_ + chunk_radius_[chunk];
    if (cx * cx + cy * cy + cz * cz >= skip * skip) continue;
    const std::size_t base = chunk * kLanes;
    chunk_terms_dispatch<K>(simd, columns, base, x, inv_r2, k, terms);
    // Summed in segment order (the padding after the last segment is 0).
    const std::size_t count = std::min(kLanes, static_cast<std::size_t>(segments_) - base);
    for (std::size_t l = 0; l < count; ++l) {
      sx += terms.x[l];
      sy += terms.y[l];
      sz += terms.z[l];
      st += terms.length[l];
    }
  }
  gx = sx;
  gy = sy;
  gz = sz;
  total = st;
}

bool SmoothedDistanceField::direction(const Vector3d& x, Vector3d& out, double* coherence) const {
  // -grad F = sum_j l_j (-dW/dq)(q_j) / R * (x - c_j) / d_j with q = d / R and
  // -dW/dq = q^-(k+1) (1 - q^2) (k (1 - q^2) + 4 q^2), so each term is
  // l_j / R^2 * q^-(k+2) (1 - q^2) (k (1 - q^2) + 4 q^2) (x - c_j); the
  // common factor 1 / R^2 does not change the direction.
  double gx = 0.0, gy = 0.0, gz = 0.0, total = 0.0;
  switch (exponent_) {
    case 2: accumulate<2>(x, gx, gy, gz, total); break;
    case 4: accumulate<4>(x, gx, gy, gz, total); break;
    case 6: accumulate<6>(x, gx, gy, gz, total); break;
    default: accumulate<0>(x, gx, gy, gz, total); break;
  }
  const double norm = std::sqrt(gx * gx + gy * gy + gz * gz);
  if (coherence != nullptr) *coherence = total > 0.0 ? norm / (total * radius_) : 0.0;
  if (!(norm > 0.0) || !std::isfinite(norm)) return false;
  out = Vector3d(gx, gy, gz) / norm;
  return true;
}

Vector3d SmoothedDistanceField::trace(const Vector3d& start, const Vector3d& initial, double length,
                                      const SurfaceOptions& options) const {
  if (!(length > 0.0)) return start;
  // The followed field: the unit gradient direction times a speed that
  // falls from 1 to 0 as the coherence drops (see SurfaceOptions).
  double coherence = 1.0;
  auto field = [&](const Vector3d& at) -> Vector3d {
    Vector3d v;
    double c = 0.0;
    const bool ok = direction(at, v, &c);
    coherence = std::min(coherence, c);
    if (!ok) return Vector3d::Zero();
    const double u = (c - options.stop_coherence) / (options.slow_coherence - options.stop_coherence);
    return detail::smoothstep(u) * v;
  };
  // The field is singular on the spine: leave it straight first. Near the
  // spine the field points along `initial` (perpendicular to the spine), so
  // that is the direction at the start of the first step.
  Vector3d x = start + 0.1 * length * initial;
  double remaining = 0.9 * length;
  Vector3d f1 = initial;
  double h = remaining;
  const double min_step = 1e-3 * length;
  int evaluations = 0;
  bool first = true;
  while (remaining > 1e-12 * length && evaluations < 2 * options.max_steps) {
    h = std::min(h, remaining);
    // Midpoint rule; the field at the step's end is checked too, so a step
    // cannot jump over a place where it turns sharply (where two branches
    // of the spine meet), and is reused as the next step's start.
    // Where branches of the spine compete (lower coherence) the curves of
    // both sides come close: integrate three times more carefully there.
    auto tolerance_at = [&](double c) {
      return c >= options.slow_coherence + 0.2 ? options.turn_tolerance : options.turn_tolerance / 3.0;
    };
    coherence = 1.0;
    const Vector3d f2 = field(x + 0.5 * h * f1);
    evaluations += 2;  // the step's budget, whether or not f3 is needed
    // On the first step f1 is `initial`, not a field value (the field's
    // direction near a polyline joint differs from it a little): only the
    // second half is compared.
    const double first_half = first ? 0.0 : (f2 - f1).norm();
    // The tolerance only falls with f3's coherence, so a first half that
    // already turns too much rejects the step without evaluating f3.
    if (first_half > tolerance_at(coherence) && h > min_step) {
      h = std::max(0.5 * h, min_step);
      continue;
    }
    const Vector3d f3 = field(x + h * f2);
    const double tolerance = tolerance_at(coherence);
    const double change = std::max(first_half, (f3 - f2).norm());
    if (change > tolerance && h > min_step) {
      h = std::max(0.5 * h, min_step);
      continue;
    }
    x += h * f2;
    remaining -= h;
    f1 = f3;
    first = false;
    if (change < 0.25 * tolerance) h *= 2.0;
  }
  // Out of steps (a curve crawling through a stagnation region): stop
  // where it is rather than jump; the surface is only compressed more.
  return x;
}

// ---- cylinder surface

namespace {

struct CapProfile {
  std::vector<double> x, y;  // ring j = 1..K at (x_j, y_j); the tip at (e, 0)
  double e = 0.0;
};

// §3.5.1: cubic Bezier with control points (0, s0), (e/2, s0 + s' e/2),
// (e, (s0 + s' e)/2), (e, 0), sampled at tau = j / (K + 1).
CapProfile cap_profile(double s0, double slope, double e, int rings) {
  CapProfile p;
  p.e = e;
  double se = slope * e;
  se = std::clamp(se, -s0, s0);
  const Vector2d c0(0.0, s0), c1(e / 2, s0 + se / 2), c2(e, (s0 + se) / 2), c3(e, 0.0);
  for (int j = 1; j <= rings; ++j) {
    const double u = static_cast<double>(j) / (rings + 1), v = 1.0 - u;
    const Vector2d b = v * v * v * c0 + 3 * v * v * u * c1 + 3 * v * u * u * c2 + u * u * u * c3;
    p.x.push_back(b.x());
    p.y.push_back(b.y());
  }
  return p;
}

struct RingLayout {
  int S, M, K;
  int body(int i, int k) const { return i * M + k; }
  int start_cap(int j, int k) const { return S * M + (j - 1) * M + k; }  // j = 1..K
  int end_cap(int j, int k) const { return S * M + K * M + (j - 1) * M + k; }
  int start_tip() const { return S * M + 2 * K * M; }
  int end_tip() const { return start_tip() + 1; }
  int num_vertices() const { return end_tip() + 1; }
  // Rings in order along +T: start cap K..1, body 0..S-1, end cap 1..K.
  int num_rings() const { return S + 2 * K; }
  int ring_vertex(int r, int k) const {
    if (r < K) return start_cap(K - r, k);
    if (r < K + S) return body(r - K, k);
    return end_cap(r - K - S + 1, k);
  }
};

Faces ring_faces(const RingLayout& L) {
  const int M = L.M, R = L.num_rings();
  Faces F(2 * M * (R - 1) + 2 * M, 3);
  Eigen::Index f = 0;
  for (int r = 0; r + 1 < R; ++r) {
    for (int k = 0; k < M; ++k) {
      const int k1 = (k + 1) % M;
      const int a0 = L.ring_vertex(r, k), a1 = L.ring_vertex(r, k1);
      const int b0 = L.ring_vertex(r + 1, k), b1 = L.ring_vertex(r + 1, k1);
      F.row(f++) << a0, a1, b1;
      F.row(f++) << a0, b1, b0;
    }
  }
  for (int k = 0; k < M; ++k) {
    const int k1 = (k + 1) % M;
    F.row(f++) << L.start_tip(), L.ring_vertex(0, k1), L.ring_vertex(0, k);
    F.row(f++) << L.ring_vertex(R - 1, k), L.ring_vertex(R - 1, k1), L.end_tip();
  }
  return F;
}

void require_solved(const GeneralizedCylinder& gc) {
  if (gc.spine.rows() < 3) invalid("cylinder surface: the cylinder is not solved (use solve_cylinder)");
  validate_solved_cylinder(gc);
}

// Radii of all samples for M directions.
std::vector<Eigen::VectorXd> all_radii(const GeneralizedCylinder& gc, int M) {
  const std::vector<Eigen::VectorXd> keys = detail::key_radii(gc.sections, M);
  std::vector<Eigen::VectorXd> out;
  for (Eigen::Index i = 0; i < gc.t.size(); ++i) out.push_back(detail::blend_radii(gc.sections, keys, gc.t(i), M));
  return out;
}

Vector3d ring_direction(const GeneralizedCylinder& gc, Eigen::Index i, double theta) {
  return (std::cos(theta) * gc.director.row(i) + std::sin(theta) * gc.binormal.row(i)).transpose();
}

// Outward derivative of the scale w.r.t. 3D arc length at an end.
double outward_slope(const GeneralizedCylinder& gc, bool start) {
  const Eigen::Index n = gc.spine.rows();
  const Eigen::Index a = start ? 0 : n - 1, b = start ? 1 : n - 2;
  return (gc.scale(a) - gc.scale(b)) / (gc.spine.row(a) - gc.spine.row(b)).norm();
}

// Calls job(r) once for every r in [0, count), on `threads` threads (the
// calling one among them) that take the next r as they finish, so uneven
// jobs (rings where the spine bends) balance. The first exception thrown
// by a job is rethrown here after every thread has stopped.
//
// The helpers are detached, and the caller waits only for those that have
// started working: a helper the scheduler has not run by the time the
// caller took the last r finds the work closed and touches nothing. On a
// loaded machine a small surface is then traced on the calling thread in
// its own time, instead of waiting a scheduler slice for a helper to start
// and find nothing left.
template <typename Job>
void parallel_for(int count, int threads, const Job& job) {
  struct Shared {
    std::atomic<int> next{0};
    std::mutex mutex;
    std::condition_variable idle;
    bool closed = false;
    int working = 0;
    std::exception_ptr error;
  };
  const auto shared = std::make_shared<Shared>();
  const auto work = [count, &job](Shared& state) {
    for (int r = state.next++; r < count; r = state.next++) {
      try {
        job(r);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(state.mutex);
        if (!state.error) state.error = std::current_exception();
        state.next = count;
      }
    }
  };
  for (int t = 1; t < std::min(threads, count); ++t) {
    try {
      std::thread([shared, &work] {
        {
          const std::lock_guard<std::mutex> lock(shared->mutex);
          if (shared->closed) return;  // the caller has returned: work and job may be gone
          ++shared->working;
        }
        work(*shared);
        const std::lock_guard<std::mutex> lock(shared->mutex);
        if (--shared->working == 0) shared->idle.notify_all();
      }).detach();
    } catch (const std::system_error&) {
      break;  // no more threads available: the running ones do the rest
    }
  }
  work(*shared);
  std::unique_lock<std::mutex> lock(shared->mutex);
  shared->closed = true;
  // wait_for, not wait: GCC 12's condition_variable::wait needs GLIBCXX_3.4.30,
  // newer than the libstdc++ of the glibc 2.34 systems the wheels support.
  while (!shared->idle.wait_for(lock, std::chrono::seconds(1), [&] { return shared->working == 0; })) {
  }
  if (shared->error) std::rethrow_exception(shared->error);
}

}  // namespace

PrimitiveMesh cylinder_surface(const GeneralizedCylinder& gc, const SurfaceOptions& options, CancelToken* cancel) {
  validate_surface_options(options);
  require_solved(gc);
  const int S = detail::to_int(gc.spine.rows()), M = options.segments, K = options.cap_rings;
  const RingLayout L{S, M, K};
  const std::vector<Eigen::VectorXd> radii = all_radii(gc, M);
  double reach = 0.0;
  for (int i = 0; i < S; ++i) reach = std::max(reach, gc.scale(i) * radii[static_cast<std::size_t>(i)].maxCoeff());
  const Vector3d out_start = -gc.tangent.row(0).transpose(), out_end = gc.tangent.row(S - 1).transpose();
  const SmoothedDistanceField field(gc.spine, reach, options.field_exponent, options.field_radius_factor,
                                    out_start, gc.cap_start, out_end, gc.cap_end);

  // End-caps (§3.5.1): the end cross-section swept along the outward
  // tangent and scaled by the Bezier profile, each vertex traced from its
  // point on the field's straight extension.
  const CapProfile start_cap = cap_profile(gc.scale(0), outward_slope(gc, true), gc.cap_start, K);
  const CapProfile end_cap = cap_profile(gc.scale(S - 1), outward_slope(gc, false), gc.cap_end, K);

  PrimitiveMesh mesh;
  mesh.V.resize(L.num_vertices(), 3);
  // Ring r < S is body ring r; the others are cap ring j of one end. Every
  // vertex is its own integral curve, so rings can be traced in any order
  // and on several threads, each writing only its own rows.
  auto trace_ring = [&](int r) {
    check_cancelled(cancel);  // parallel_for rethrows it once every helper has stopped
    if (r < S) {
      const Vector3d origin = gc.spine.row(r).transpose();
      for (int k = 0; k < M; ++k) {
        const double length = gc.scale(r) * radii[static_cast<std::size_t>(r)](k);
        mesh.V.row(L.body(r, k)) = field.trace(origin, ring_direction(gc, r, 2.0 * M_PI * k / M), length, options)
                                       .transpose();
      }
      return;
    }
    const bool start = r < S + K;
    const int j = start ? r - S + 1 : r - S - K + 1, i = start ? 0 : S - 1;
    const CapProfile& profile = start ? start_cap : end_cap;
    const Vector3d seed =
        gc.spine.row(i).transpose() + profile.x[static_cast<std::size_t>(j - 1)] * (start ? out_start : out_end);
    const double y = profile.y[static_cast<std::size_t>(j - 1)];
    const Eigen::VectorXd& radius = radii[static_cast<std::size_t>(i)];
    for (int k = 0; k < M; ++k) {
      const Vector3d p = field.trace(seed, ring_direction(gc, i, 2.0 * M_PI * k / M), y * radius(k), options);
      mesh.V.row(start ? L.start_cap(j, k) : L.end_cap(j, k)) = p.transpose();
    }
  };
  parallel_for(S + 2 * K, options.threads, trace_ring);
  mesh.V.row(L.start_tip()) = (gc.spine.row(0).transpose() + start_cap.e * out_start).transpose();
  mesh.V.row(L.end_tip()) = (gc.spine.row(S - 1).transpose() + end_cap.e * out_end).transpose();
  mesh.F = ring_faces(L);
  return mesh;
}

// ---- outline

namespace {

double cross2(const Vector2d& a, const Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

// Convex hull, counter-clockwise, collinear points dropped (monotone chain).
std::vector<Vector2d> convex_hull(std::vector<Vector2d> pts) {
  std::sort(pts.begin(), pts.end(), [](const Vector2d& a, const Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  if (pts.size() < 3) return pts;
  std::vector<Vector2d> hull(2 * pts.size());
  std::size_t k = 0;
  for (const Vector2d& p : pts) {
    while (k >= 2 && cross2(hull[k - 1] - hull[k - 2], p - hull[k - 2]) <= 0.0) --k;
    hull[k++] = p;
  }
  for (std::size_t i = pts.size() - 1, lower = k + 1; i-- > 0;) {
    while (k >= lower && cross2(hull[k - 1] - hull[k - 2], pts[i] - hull[k - 2]) <= 0.0) --k;
    hull[k++] = pts[i];
  }
  hull.resize(k - 1);
  return hull;
}

// The hull's counter-clockwise chain from the vertex nearest `from` to the
// vertex nearest `to`, without points that coincide with from / to.
std::vector<Vector2d> hull_chain(const std::vector<Vector2d>& hull, const Vector2d& from, const Vector2d& to,
                                 double tolerance) {
  auto nearest = [&](const Vector2d& p) {
    std::size_t best = 0;
    for (std::size_t i = 1; i < hull.size(); ++i) {
      if ((hull[i] - p).norm() < (hull[best] - p).norm()) best = i;
    }
    return best;
  };
  std::vector<Vector2d> chain;
  if (hull.empty()) return chain;
  const std::size_t a = nearest(from), b = nearest(to);
  for (std::size_t i = a;; i = (i + 1) % hull.size()) {
    if ((hull[i] - from).norm() > tolerance && (hull[i] - to).norm() > tolerance) chain.push_back(hull[i]);
    if (i == b) break;
  }
  return chain;
}

}  // namespace

Points2 cylinder_outline(const GeneralizedCylinder& gc, const SurfaceOptions& options) {
  validate_surface_options(options);
  require_solved(gc);
  const int S = detail::to_int(gc.spine.rows()), M = options.segments, K = options.cap_rings;
  const std::vector<Eigen::VectorXd> radii = all_radii(gc, M);
  std::vector<Vector2d> left(static_cast<std::size_t>(S)), right(static_cast<std::size_t>(S));
  for (int i = 0; i < S; ++i) {
    const Vector2d p(gc.spine(i, 0), gc.spine(i, 1));
    const Vector2d t2 = Vector2d(gc.tangent(i, 0), gc.tangent(i, 1)).normalized();
    const Vector2d n2(-t2.y(), t2.x());
    double plus = 0.0, minus = 0.0;
    for (int k = 0; k < M; ++k) {
      const double e = radii[static_cast<std::size_t>(i)](k) * std::cos(2.0 * M_PI * k / M + gc.director_angle(i));
      plus = std::max(plus, e);
      minus = std::max(minus, -e);
    }
    left[static_cast<std::size_t>(i)] = p + gc.scale(i) * plus * n2;
    right[static_cast<std::size_t>(i)] = p - gc.scale(i) * minus * n2;
  }
  // Projected end-cap rings (straight cross-sections, as drawn).
  auto cap_points = [&](bool start) {
    const int i = start ? 0 : S - 1;
    const Vector3d origin = gc.spine.row(i).transpose();
    const Vector3d out = (start ? -1.0 : 1.0) * gc.tangent.row(i).transpose();
    const double s0 = gc.scale(i);
    const CapProfile profile = cap_profile(s0, outward_slope(gc, start), start ? gc.cap_start : gc.cap_end, K);
    std::vector<Vector2d> pts;
    for (int j = 0; j <= K; ++j) {
      const double x = j == 0 ? 0.0 : profile.x[static_cast<std::size_t>(j - 1)];
      const double y = j == 0 ? s0 : profile.y[static_cast<std::size_t>(j - 1)];
      for (int k = 0; k < M; ++k) {
        const Vector3d q = origin + x * out +
                           y * radii[static_cast<std::size_t>(i)](k) * ring_direction(gc, i, 2.0 * M_PI * k / M);
        pts.emplace_back(q.x(), q.y());
      }
    }
    const Vector3d tip = origin + profile.e * out;
    pts.emplace_back(tip.x(), tip.y());
    return convex_hull(pts);
  };
  const double tol = 1e-9 * std::max(gc.scale.maxCoeff(), 1e-300);
  std::vector<Vector2d> outline;
  for (int i = 0; i < S; ++i) outline.push_back(right[static_cast<std::size_t>(i)]);
  for (const Vector2d& p : hull_chain(cap_points(false), right.back(), left.back(), tol)) outline.push_back(p);
  for (int i = S - 1; i >= 0; --i) outline.push_back(left[static_cast<std::size_t>(i)]);
  for (const Vector2d& p : hull_chain(cap_points(true), left.front(), right.front(), tol)) outline.push_back(p);
  Points2 P(static_cast<Eigen::Index>(outline.size()), 2);
  for (std::size_t k = 0; k < outline.size(); ++k) P.row(static_cast<Eigen::Index>(k)) = outline[k].transpose();
  return P;
}

std::vector<Vertices> symmetry_sheet_curves(const GeneralizedCylinder& gc, const PrimitiveMesh& mesh,
                                            const SurfaceOptions& options) {
  validate_surface_options(options);
  require_solved(gc);
  const int S = detail::to_int(gc.spine.rows()), M = options.segments, K = options.cap_rings;
  const RingLayout L{S, M, K};
  if (mesh.V.rows() != L.num_vertices()) {
    invalid("symmetry_sheet_curves: the mesh does not have the layout of these options (expected " +
            std::to_string(L.num_vertices()) + " vertices, got " + std::to_string(mesh.V.rows()) + ")");
  }
  std::vector<Vertices> curves;
  for (int k : {0, M / 2}) {
    if (k == M / 2 && M % 2 != 0) break;
    Vertices c(L.num_rings() + 2, 3);
    c.row(0) = mesh.V.row(L.start_tip());
    for (int r = 0; r < L.num_rings(); ++r) c.row(r + 1) = mesh.V.row(L.ring_vertex(r, k));
    c.row(L.num_rings() + 1) = mesh.V.row(L.end_tip());
    curves.push_back(c);
  }
  return curves;
}

}  // namespace depict::annotate
