// Disk-like patches of a mesh: the part of the surface a texture lives on
// (thesis ch.1 §1.3 "texture placement mode"; the thesis leaves the choice of
// region to the system, Depict grows a geodesic disk around the pick).
//
// A patch is a connected set of mesh faces that is a topological disk:
// one component, one boundary loop, Euler characteristic V - E + F = 1.
// Only disks can be flattened without cuts; a region with a hole (a mesh
// boundary inside it) or a handle (it wraps around a torus' tube) is
// rejected with TextureError::Kind::kNotADisk naming what was found.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "depict/geometry/triangle_mesh.h"
#include "depict/texture/types.h"

namespace depict::texture {

struct Patch {
  Eigen::VectorXi faces;      // #PF mesh face ids, ascending
  Eigen::VectorXi vertices;   // #PV mesh vertex ids, ascending; local vertex i is mesh vertex vertices(i)
  Vertices V;                 // #PV by 3 positions of the local vertices
  Faces F;                    // #PF by 3 local vertex ids; row k is mesh face faces(k), same corner order
  std::vector<int> boundary;  // local ids of the boundary loop in order (counter-clockwise seen from outside)

  int num_vertices() const { return static_cast<int>(vertices.size()); }
  int num_faces() const { return static_cast<int>(faces.size()); }
  // Row of F for a mesh face, or -1 if the face is not in the patch. O(log #PF).
  int local_face(int mesh_face) const;
  // Local id of a mesh vertex, or -1. O(log #PV).
  int local_vertex(int mesh_vertex) const;
  // Per local vertex: 1 on the boundary loop, else 0.
  std::vector<char> boundary_mask() const;
};

// Counts of a face set, over the vertices it references.
struct PatchTopology {
  int vertices = 0;
  int edges = 0;
  int faces = 0;
  int components = 0;      // connected through shared vertices
  int boundary_loops = 0;  // cycles of edges used by exactly one face
  int euler_characteristic() const { return vertices - edges + faces; }
  bool is_disk() const { return components == 1 && boundary_loops == 1 && euler_characteristic() == 1; }
};

// Topology of an arbitrary face array (#F by 3, indices >= 0); vertices
// are those that some face references, so indices need not be contiguous
// and memory is O(#F) whatever the largest index. Throws
// geometry::MeshError naming the face for a negative index or a face that
// repeats a vertex (validate_face_array). Assumes edge-manifold input
// (every edge in <= 2 faces), as every mesh accepted by TriangleMesh is;
// other input gets counts, not an error. O(#F log #F).
PatchTopology patch_topology(const Eigen::Ref<const Faces>& F);

// The patch made of the given mesh faces (any order, duplicates allowed).
// Throws TextureError: kInvalidArgument for an empty list or a face id
// outside [0, #F); kNotADisk unless the faces form a disk (the message gives
// the components, boundary loops and Euler characteristic, or the vertex
// where the region touches itself).
Patch extract_patch(const geometry::TriangleMesh& mesh, const std::vector<int>& faces);

// Shortest-path distance along mesh edges (Dijkstra; each corner of the
// source face starts at its straight-line distance to the source point) to
// every mesh vertex; +inf for vertices in other connected components.
// Overestimates the geodesic distance by a bounded factor (at most ~1.2 on
// regular meshes), which growth only needs to be monotone. Throws
// TextureError (kInvalidArgument) for a bad face id or barycentric weights.
Eigen::VectorXd edge_distances(const geometry::TriangleMesh& mesh, const SurfacePoint& source);

// A disk-like patch around the source point reaching about `radius` (mesh
// units) along the surface: every face with a corner closer than radius
// (plus the source face), then
//   - complement regions the ball encloses (they touch no mesh boundary
//     and have less area than the ball; the rest of the surface has more)
//     are filled in, so a bump or a finger inside the ball does not leave a
//     hole; on a closed surface whose every region is smaller, the largest
//     stays out;
//   - a vertex where the region touches itself gets its whole star of faces.
// When the ball covers its whole connected component the result is that
// component (a disk only if the component is). Throws TextureError:
// kInvalidArgument (bad source, radius <= 0 or not finite), kNotADisk (the
// ball reaches around a handle, or contains a hole of the mesh). Its cost
// is that of the ball and the holes it fills, plus clearing a flag per mesh
// face and vertex.
Patch grow_disk_patch(const geometry::TriangleMesh& mesh, const SurfacePoint& source, double radius);

// Checks a surface point: 0 <= face < num_faces, finite weights, each >=
// -1e-6 and summing to 1 within 1e-6. Returns the weights clamped to >= 0
// and renormalised. Throws TextureError (kInvalidArgument) naming `what`.
Eigen::Vector3d checked_barycentric(const SurfacePoint& point, int num_faces, const char* what);

}  // namespace depict::texture
