// Transparency airbrush (thesis ch.1 §1.3 "blending", §1.4 "texture
// blending implementation"): lowers the alpha of a texture's mask around a
// screen point, seen through the picked triangle's texture-to-screen map.
//
// For every texel whose centre projects within `radius` pixels of the
// screen point C,
//
//   alpha <- alpha - flow * (1 - 1 / (2 - s)^2),   s = |screen(texel) - C| / radius,
//
// so the falloff is 3/4 at the centre (s = 0) and 0 at the rim (s = 1),
// smooth in between; alpha is then clamped to [0, 1] (a negative flow
// paints opacity back). Texels are found as in the thesis: the inverse map
// gives the exact bounding box of the circle in texture space (an ellipse),
// and each texel of the box is mapped to the screen and tested; rows are
// clipped to the ellipse analytically so the work is proportional to the
// texels inside.
#pragma once

#include <Eigen/Core>

namespace depict::texture {

// A float RGBA image in memory, not owned: `height` rows of `width` texels
// of 4 floats (r, g, b, a), row-major. Row 0 is the bottom row (v = 0) and
// column 0 the left (u = 0), as in Blender's Image.pixels; texel (x, y) has
// its centre at uv ((x + 0.5) / width, (y + 0.5) / height).
struct RgbaImage {
  float* pixels = nullptr;
  int width = 0;
  int height = 0;
};

// Affine map from texture coordinates to region pixels,
// screen = linear * uv + offset, exact on the triangle it is built from.
struct TextureToScreen {
  Eigen::Matrix2d linear = Eigen::Matrix2d::Identity();
  Eigen::Vector2d offset = Eigen::Vector2d::Zero();

  // From a triangle's three texture coordinates (rows of uv) and their
  // screen positions (rows of screen). Throws TextureError
  // (kInvalidArgument) if either triangle is degenerate (twice its area
  // below 1e-14 of its squared longest side) or not finite.
  static TextureToScreen from_triangle(const Eigen::Matrix<double, 3, 2>& uv,
                                       const Eigen::Matrix<double, 3, 2>& screen);

  Eigen::Vector2d operator()(const Eigen::Vector2d& uv) const { return linear * uv + offset; }
};

// Texels [x0, x1) x [y0, y1) (columns, rows); empty when x0 >= x1 or y0 >= y1.
struct TexelRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool empty() const { return x0 >= x1 || y0 >= y1; }
};

// 1 - 1 / (2 - s)^2 for 0 <= s < 1, and 0 for s >= 1 (outside the brush).
double airbrush_falloff(double s);

// One dab at screen point `center` (region pixels) of `radius` pixels.
// Changes only the alpha channel of texels inside the circle and returns the
// rectangle of texels it visited (the caller updates only that part of the
// GPU image); empty if the circle misses the image. Throws TextureError
// (kInvalidArgument) for a null or empty image, radius <= 0, or a non-finite
// center, flow or map.
TexelRect airbrush_dab(const RgbaImage& image, const TextureToScreen& map, const Eigen::Vector2d& center,
                       double radius, double flow);

}  // namespace depict::texture
