// Initial texture placement (thesis ch.1 §1.3 "texture placement mode"):
// a free-boundary parameterization of a disk around the pick, large enough
// that the whole image lies inside the mesh, then the two-point similarity
// placement (translation, rotation and scale from two surface points).
//
// Coordinates used here:
//   param  #PV by 2, the patch's free_boundary_parameterization (mesh units)
//   image  "physical" image plane: the image spans [0, aspect] x [0, 1],
//          aspect = image width / height, so that similarities keep the
//          image's proportions; image (X, Y) <-> texture uv (X / aspect, Y)
//   uv     #PV by 2 texture coordinates (texture/types.h), image = [0, 1]^2
#pragma once

#include <complex>
#include <string>

#include <Eigen/Core>

#include "depict/geometry/triangle_mesh.h"
#include "depict/texture/patch.h"
#include "depict/texture/types.h"

namespace depict::texture {

// z -> a z + b on the complex plane (x + iy): rotation arg(a), uniform
// scale |a|, translation b. a != 0.
struct Similarity2d {
  std::complex<double> a{1.0, 0.0};
  std::complex<double> b{0.0, 0.0};

  Eigen::Vector2d apply(const Eigen::Vector2d& p) const;
  TextureCoords apply_rows(const Eigen::Ref<const TextureCoords>& P) const;  // apply() to each row
  Similarity2d inverse() const;
  double scale() const { return std::abs(a); }
  double rotation() const { return std::arg(a); }  // radians, counter-clockwise
};

// The unique similarity with p1 -> q1 and p2 -> q2 (thesis Fig. 1.3).
// Throws TextureError (kInvalidArgument) if p1 and p2 coincide (closer than
// 1e-12 of their magnitude) or q1 == q2, or an input is not finite.
Similarity2d two_point_similarity(const Eigen::Vector2d& p1, const Eigen::Vector2d& p2, const Eigen::Vector2d& q1,
                                  const Eigen::Vector2d& q2);

// Value of per-vertex coordinates X (#PV by 2) at a surface point of the
// patch. Throws TextureError: kPickOutsidePatch if point.face is not a face
// of the patch, kInvalidArgument for bad weights or an X that is not #PV by 2
// finite coordinates (O(#PV)).
Eigen::Vector2d interpolate_at(const Patch& patch, const Eigen::Ref<const TextureCoords>& X,
                               const SurfacePoint& point);

// Two-point placement: the texture coordinates, a similarity of param in
// image space, that put texture point uv1 at surface point s1 and uv2 at s2.
// Throws TextureError: kPickOutsidePatch, kInvalidArgument (coincident
// points, aspect <= 0, param of the wrong size or not finite, a result that
// overflows).
TextureCoords place_two_points(const Patch& patch, const Eigen::Ref<const TextureCoords>& param,
                               const SurfacePoint& s1, const Eigen::Vector2d& uv1, const SurfacePoint& s2,
                               const Eigen::Vector2d& uv2, double aspect);

// True if the whole image [0, 1]^2 lies inside the patch's texture image
// (the polygon uv[patch.boundary]): its corners are inside and no boundary
// edge meets its sides. Assumes uv is injective on the boundary. Throws
// TextureError(kInvalidArgument) for uv of the wrong size or not finite.
bool texture_inside_patch(const Patch& patch, const Eigen::Ref<const TextureCoords>& uv);

struct TexturePlacementRequest {
  SurfacePoint center;                                 // the image's centre (uv (0.5, 0.5)) lands here
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();       // image +v follows up projected onto the surface
  double height = 1.0;                                 // image height on the surface, mesh units
  double aspect = 1.0;                                 // image width / height
  double margin = 0.05;                                // extra radius fraction for the first patch
};

struct TexturePlacement {
  Patch patch;
  TextureCoords param;          // #PV by 2, free_boundary_parameterization(patch)
  TextureCoords uv;             // #PV by 2, texture coordinates
  bool texture_inside = false;  // texture_inside_patch(patch, uv)
  double radius = 0.0;          // edge-distance radius of the final patch
  int attempts = 0;             // patches grown and parameterized
  // The image needed a patch with a hole or a handle (no fold-free
  // flattening exists): the patch shrank back to the largest disk grown and
  // the image is clipped at its boundary; limit says where and why.
  bool shrunk = false;
  std::string limit;
  // Faces whose texture coordinates lie over kPatchReach image sizes past
  // the image were cut away (their part of the map was magnified, showing
  // nothing).
  bool trimmed = false;
};

// How far past the image, in image sizes (uv units), a placement's patch reaches.
constexpr double kPatchReach = 1.5;

// Places a texture of the requested size: grows grow_disk_patch() around
// the centre, starting at the image's half diagonal times (1 + margin) and
// growing by 25% until the image lies inside (texture_inside), or the patch
// is the whole connected component (then texture_inside is false and the
// image is clipped at the patch boundary). The placement maps the centre to
// uv (0.5, 0.5), scales by the parameterization's local stretch at the centre
// face so the image is `height` mesh units tall there, and turns image +v
// toward `up` (or the parameter v axis if up is normal to the centre face).
// When a grown patch reaches a hole or a handle, the placement shrinks back
// to the previous (disk) patch, clipped (`shrunk`). Last, faces mapped over
// kPatchReach image sizes past the image are cut away when the rest stays a disk
// (`trimmed`). Throws TextureError:
// kInvalidArgument (bad request), kNotADisk (already the first patch, the
// image's half diagonal, reaches a hole or a handle; the message gives the
// radius).
TexturePlacement place_texture(const geometry::TriangleMesh& mesh, const TexturePlacementRequest& request);

}  // namespace depict::texture
