// A default cross-section radius for a new cylinder, fitted to the drawing
// under its stroke (thesis §3.4.1 starts every cylinder at 5% of the screen
// width, too thick for most parts of a character).
#pragma once

#include <optional>

#include "depict/annotate/types.h"

namespace depict::annotate {

// An image's alpha channel, height by width, row 0 the image's top row.
using AlphaImage = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Half the drawing's local width along a stroke (pixels, origin top-left):
// at `samples` points evenly spaced along the stroke, the opaque run
// (alpha >= threshold) through the point, measured across the stroke in
// one-pixel steps, and the median of half their lengths. nullopt when fewer
// than half the samples lie on opaque pixels (the stroke is not drawn over
// a shape, or the image has no transparency there). Throws
// AnnotateError(kInvalidArgument) for a stroke of fewer than 2 distinct
// points, a non-finite point, an empty image, samples outside [1, 4096] or a threshold
// outside (0, 1].
std::optional<double> radius_from_alpha(const Points2& stroke, const AlphaImage& alpha, double threshold = 0.5,
                                        int samples = 16);

}  // namespace depict::annotate
