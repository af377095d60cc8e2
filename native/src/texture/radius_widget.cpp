#include "depict/texture/radius_widget.h"

#include <cmath>
#include <string>

#include "depict/texture/errors.h"

namespace depict::texture {

std::vector<int> faces_under_circle(const Eigen::Ref<const ScreenPoints>& screen,
                                    const Eigen::Ref<const Faces>& F, const Eigen::Vector2d& center,
                                    double radius) {
  using Kind = TextureError::Kind;
  if (!(radius > 0.0) || !std::isfinite(radius) || !center.allFinite())
    throw TextureError(Kind::kInvalidArgument, "faces_under_circle: radius must be positive and finite and the "
                                               "center finite, got radius " + std::to_string(radius));
  const Eigen::Index n = screen.rows();
  std::vector<char> inside(static_cast<std::size_t>(n));
  const double r2 = radius * radius;
  for (Eigen::Index v = 0; v < n; ++v) {
    const Eigen::Vector2d p = screen.row(v).transpose();
    inside[v] = (p.allFinite() && (p - center).squaredNorm() < r2) ? 1 : 0;
  }
  std::vector<int> faces;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    int in = 0;
    for (int k = 0; k < 3; ++k) {
      const int v = F(f, k);
      if (v < 0 || v >= n)
        throw TextureError(Kind::kInvalidArgument, "faces_under_circle: face " + std::to_string(f) +
                                                       " has vertex " + std::to_string(v) + " outside [0, " +
                                                       std::to_string(n) + ")");
      in += inside[v];
    }
    if (in > 0 && in < 3) faces.push_back(static_cast<int>(f));
  }
  return faces;
}

}  // namespace depict::texture
