#include "depict/texture/airbrush.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/LU>

#include "depict/texture/errors.h"

namespace depict::texture {

using Kind = TextureError::Kind;

namespace {

void check_triangle(const Eigen::Matrix<double, 3, 2>& t, const char* what) {
  if (!t.allFinite())
    throw TextureError(Kind::kInvalidArgument, std::string("airbrush: ") + what + " triangle is not finite");
  const Eigen::Vector2d e1 = t.row(1) - t.row(0), e2 = t.row(2) - t.row(0), e3 = t.row(2) - t.row(1);
  const double cross = std::abs(e1.x() * e2.y() - e1.y() * e2.x());
  const double longest = std::max({e1.squaredNorm(), e2.squaredNorm(), e3.squaredNorm()});
  if (!(cross > 1e-14 * longest))
    throw TextureError(Kind::kInvalidArgument, std::string("airbrush: the picked triangle is degenerate in ") + what +
                                                   " space");
}

}  // namespace

TextureToScreen TextureToScreen::from_triangle(const Eigen::Matrix<double, 3, 2>& uv,
                                               const Eigen::Matrix<double, 3, 2>& screen) {
  check_triangle(uv, "texture");
  check_triangle(screen, "screen");
  Eigen::Matrix2d U, P;
  U << (uv.row(1) - uv.row(0)).transpose(), (uv.row(2) - uv.row(0)).transpose();
  P << (screen.row(1) - screen.row(0)).transpose(), (screen.row(2) - screen.row(0)).transpose();
  TextureToScreen map;
  map.linear = P * U.inverse();
  map.offset = screen.row(0).transpose() - map.linear * uv.row(0).transpose();
  return map;
}

double airbrush_falloff(double s) {
  if (!(s < 1.0)) return 0.0;
  const double t = 2.0 - std::max(s, 0.0);
  return 1.0 - 1.0 / (t * t);
}

TexelRect airbrush_dab(const RgbaImage& image, const TextureToScreen& map, const Eigen::Vector2d& center,
                       double radius, double flow) {
  if (image.pixels == nullptr || image.width <= 0 || image.height <= 0)
    throw TextureError(Kind::kInvalidArgument, "airbrush: empty image (" + std::to_string(image.width) + " x " +
                                                   std::to_string(image.height) + ")");
  if (!(radius > 0.0) || !std::isfinite(radius) || !center.allFinite() || !std::isfinite(flow) ||
      !map.linear.allFinite() || !map.offset.allFinite())
    throw TextureError(Kind::kInvalidArgument,
                       "airbrush: radius must be positive and finite, center, flow and map finite");
  const double det = map.linear.determinant();
  if (!(std::abs(det) > 0.0) || !std::isfinite(det))
    throw TextureError(Kind::kInvalidArgument, "airbrush: the texture-to-screen map is singular");
  const Eigen::Matrix2d inv = map.linear.inverse();
  const double W = image.width, H = image.height;

  // Bounding box of the ellipse inv * (circle - offset), in texel indices.
  const Eigen::Vector2d c_uv = inv * (center - map.offset);
  const double eu = radius * inv.row(0).norm(), ev = radius * inv.row(1).norm();
  TexelRect rect;
  const double x_lo = std::floor((c_uv.x() - eu) * W - 0.5), x_hi = std::ceil((c_uv.x() + eu) * W - 0.5);
  const double y_lo = std::floor((c_uv.y() - ev) * H - 0.5), y_hi = std::ceil((c_uv.y() + ev) * H - 0.5);
  rect.x0 = static_cast<int>(std::clamp(x_lo, 0.0, W));
  rect.x1 = static_cast<int>(std::clamp(x_hi + 1.0, 0.0, W));
  rect.y0 = static_cast<int>(std::clamp(y_lo, 0.0, H));
  rect.y1 = static_cast<int>(std::clamp(y_hi + 1.0, 0.0, H));
  if (rect.empty()) return TexelRect{};

  // screen(x, y) = base + x * step_x + y * step_y for texel centres.
  const Eigen::Vector2d step_x = map.linear.col(0) / W, step_y = map.linear.col(1) / H;
  const Eigen::Vector2d base = map(Eigen::Vector2d(0.5 / W, 0.5 / H)) - center;
  const double r2 = radius * radius;
  const double a = step_x.squaredNorm();
  for (int y = rect.y0; y < rect.y1; ++y) {
    const Eigen::Vector2d row0 = base + static_cast<double>(y) * step_y;
    // |row0 + x step_x|^2 < r^2 <=> a x^2 + 2 b x + c < 0.
    const double b = row0.dot(step_x), c = row0.squaredNorm() - r2;
    const double disc = b * b - a * c;
    if (disc <= 0.0) continue;
    const double root = std::sqrt(disc);
    const double lo = std::floor((-b - root) / a), hi = std::ceil((-b + root) / a) + 1.0;
    const int xs = static_cast<int>(std::clamp(lo, static_cast<double>(rect.x0), static_cast<double>(rect.x1)));
    const int xe = static_cast<int>(std::clamp(hi, static_cast<double>(rect.x0), static_cast<double>(rect.x1)));
    float* texel = image.pixels + (static_cast<std::ptrdiff_t>(y) * image.width) * 4;
    for (int x = xs; x < xe; ++x) {
      const double d2 = (row0 + static_cast<double>(x) * step_x).squaredNorm();
      if (!(d2 < r2)) continue;
      float& alpha = texel[static_cast<std::ptrdiff_t>(x) * 4 + 3];
      const double updated = alpha - flow * airbrush_falloff(std::sqrt(d2) / radius);
      alpha = static_cast<float>(std::clamp(updated, 0.0, 1.0));
    }
  }
  return rect;
}

}  // namespace depict::texture
