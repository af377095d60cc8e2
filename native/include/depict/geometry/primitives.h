// Mesh generators for tests and benchmarks. Every result is a valid mesh in
// the sense of validate_mesh() (triangle_mesh.h): manifold, consistently
// oriented (counter-clockwise seen from outside, or from +z for planar
// meshes), no degenerate faces and no loose vertices.
#pragma once

#include "depict/geometry/types.h"

namespace depict::geometry {

// A vertex array and a face array, as taken by every geometry function.
struct MeshData {
  Vertices V;  // #V by 3
  Faces F;     // #F by 3
};

// Planar grid of nx by ny rectangular cells covering [0, width] x [0, height]
// at z = 0, each cell split into two triangles along the same diagonal
// (from (i, j) to (i+1, j+1)). Vertex (i, j), 0 <= i <= nx, 0 <= j <= ny, is
// row i + j * (nx + 1) at (i * width / nx, j * height / ny, 0). Faces are
// counter-clockwise seen from +z, so face normals are +z.
// #V = (nx + 1) (ny + 1), #F = 2 nx ny, and the mesh is a disk.
// Throws std::invalid_argument unless nx, ny >= 1 and width, height > 0
// (finite).
MeshData grid_mesh(int nx, int ny, double width = 1.0, double height = 1.0);

// Unit sphere centred at the origin: an icosahedron whose faces are split
// into 4 `subdivisions` times, new vertices projected onto the sphere.
// #V = 10 * 4^s + 2, #F = 20 * 4^s, closed genus 0, outward orientation.
// Throws std::invalid_argument unless 0 <= subdivisions <= 10.
MeshData icosphere(int subdivisions);

// Unit sphere centred at the origin from `segments` meridians and `rings`
// latitude bands: a single vertex at each pole (z = +1 first row, z = -1
// last row), segments * (rings - 1) vertices in between. Triangles near the
// poles are thin, which makes it a stress test for cotangent weights.
// #V = segments * (rings - 1) + 2, #F = 2 * segments * (rings - 1).
// Throws std::invalid_argument unless segments >= 3 and rings >= 2.
MeshData uv_sphere(int segments, int rings);

}  // namespace depict::geometry
