// The orthographic interaction view: an image of width x height pixels
// (pixel (0, 0) is the top-left corner of the image, y grows downward)
// centred on the world origin, each pixel pixel_size world units wide.
//
//   world x = (px - width / 2) * pixel_size
//   world y = (height / 2 - py) * pixel_size
//
// World z is depth toward the viewer (types.h) and does not depend on the
// view. Strokes arrive in pixels; every primitive is stored in world units.
#pragma once

#include "depict/annotate/types.h"

namespace depict::annotate {

struct View {
  double width = 1000.0;      // pixels, > 0
  double height = 1000.0;     // pixels, > 0
  double pixel_size = 0.001;  // world units per pixel, > 0
};

// Throws AnnotateError(kInvalidArgument) unless width, height and
// pixel_size are finite, > 0 and at most kMaxMagnitude.
void validate_view(const View& view);

// Width of the image in world units, width * pixel_size.
double view_width(const View& view);

// #P by 2 pixel positions -> #P by 2 world xy, and back. Throw
// AnnotateError(kInvalidArgument) for an invalid view, a non-finite entry or
// a result that overflows.
Points2 image_to_world(const View& view, const Points2& pixels);
Points2 world_to_image(const View& view, const Points2& world);

}  // namespace depict::annotate
