// Tests for depict/texture/patch.h.
#include "depict/texture/patch.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "depict/texture/errors.h"
#include "texture/texture_fixtures.h"

namespace depict::texture {
namespace {

using Kind = TextureError::Kind;

// A torus of nu by nv quads (radii 1 and 0.3), closed genus 1.
geometry::MeshData torus(int nu, int nv) {
  geometry::MeshData m;
  m.V.resize(nu * nv, 3);
  m.F.resize(2 * nu * nv, 3);
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const double a = 2 * M_PI * i / nu, b = 2 * M_PI * j / nv;
      m.V.row(i * nv + j) << (1 + 0.3 * std::cos(b)) * std::cos(a), (1 + 0.3 * std::cos(b)) * std::sin(a),
          0.3 * std::sin(b);
      const int v00 = i * nv + j, v10 = ((i + 1) % nu) * nv + j, v01 = i * nv + (j + 1) % nv,
                v11 = ((i + 1) % nu) * nv + (j + 1) % nv;
      m.F.row(2 * (i * nv + j)) << v00, v10, v11;
      m.F.row(2 * (i * nv + j) + 1) << v00, v11, v01;
    }
  return m;
}

TEST(PatchTopology, DiskAnnulusAndClosed) {
  const geometry::MeshData disk = testing::flat_grid(4);
  EXPECT_TRUE(patch_topology(disk.F).is_disk());
  const geometry::MeshData t = torus(12, 8);
  const PatchTopology closed = patch_topology(t.F);
  EXPECT_EQ(closed.boundary_loops, 0);
  EXPECT_EQ(closed.euler_characteristic(), 0);
  // Grid without its centre cell: an annulus.
  geometry::MeshData ring = testing::flat_grid(3);
  Faces F(ring.F.rows() - 2, 3);
  for (Eigen::Index f = 0, k = 0; f < ring.F.rows(); ++f)
    if (f != 8 && f != 9) F.row(k++) = ring.F.row(f);
  const PatchTopology annulus = patch_topology(F);
  EXPECT_EQ(annulus.boundary_loops, 2);
  EXPECT_EQ(annulus.euler_characteristic(), 0);
  EXPECT_FALSE(annulus.is_disk());
}

// The audit's crash: a negative vertex index wrote outside patch_topology's
// per-vertex arrays (a segfault or "double free or corruption"). It is a
// MeshError naming the face and the index.
TEST(PatchTopology, NegativeIndexIsAMeshErrorNamingTheFace) {
  for (const int bad : {-1, -2, std::numeric_limits<int>::min()}) {
    geometry::MeshData disk = testing::flat_grid(3);
    disk.F(5, 2) = bad;
    try {
      (void)patch_topology(disk.F);
      ADD_FAILURE() << "no MeshError for index " << bad;
    } catch (const geometry::MeshError& e) {
      EXPECT_EQ(e.kind(), geometry::MeshError::Kind::kIndexOutOfRange);
      EXPECT_NE(std::string(e.what()).find("face 5 references vertex " + std::to_string(bad)), std::string::npos)
          << e.what();
    }
  }
  geometry::MeshData disk = testing::flat_grid(3);
  disk.F(4, 0) = disk.F(4, 1);
  EXPECT_THROW((void)patch_topology(disk.F), geometry::MeshError);
}

// Memory follows the faces, not the largest index: the counts of a disk
// whose vertex ids are spread up to INT_MAX are those of the same disk.
TEST(PatchTopology, HugeIndicesCountLikeContiguousOnes) {
  const geometry::MeshData disk = testing::flat_grid(3);
  const int top = disk.F.maxCoeff();
  Faces spread = disk.F;
  for (Eigen::Index i = 0; i < spread.size(); ++i)
    if (spread.data()[i] == top) spread.data()[i] = std::numeric_limits<int>::max();
  const PatchTopology a = patch_topology(disk.F), b = patch_topology(spread);
  EXPECT_EQ(b.vertices, a.vertices);
  EXPECT_EQ(b.edges, a.edges);
  EXPECT_EQ(b.components, 1);
  EXPECT_EQ(b.boundary_loops, 1);
  EXPECT_TRUE(b.is_disk());
}

TEST(ExtractPatch, LocalIndicesAndBoundary) {
  const geometry::MeshData m = testing::flat_grid(6);
  const geometry::TriangleMesh mesh(m.V, m.F);
  const Patch p = extract_patch(mesh, {5, 4, 17, 16, 6, 7, 18, 19});
  EXPECT_EQ(p.num_faces(), 8);
  for (int k = 0; k < p.num_faces(); ++k)
    for (int c = 0; c < 3; ++c) EXPECT_EQ(p.vertices(p.F(k, c)), m.F(p.faces(k), c));
  EXPECT_EQ(p.local_face(17), 5);
  EXPECT_EQ(p.local_face(0), -1);
  // 2 by 2 cells: 9 vertices, the centre one interior.
  EXPECT_EQ(p.num_vertices(), 9);
  EXPECT_EQ(p.boundary.size(), 8u);
  EXPECT_EQ(p.boundary_mask()[p.local_vertex(3 + 1 * 7)], 0);
}

TEST(ExtractPatch, RejectsNonDisksWithTheirTopology) {
  const geometry::MeshData m = testing::flat_grid(3);
  const geometry::TriangleMesh mesh(m.V, m.F);
  std::vector<int> faces;
  for (int f = 0; f < 18; ++f)
    if (f != 8 && f != 9) faces.push_back(f);
  try {
    extract_patch(mesh, faces);
    FAIL();
  } catch (const TextureError& e) {
    EXPECT_EQ(e.kind(), Kind::kNotADisk);
    EXPECT_NE(std::string(e.what()).find("2 boundary loop"), std::string::npos) << e.what();
  }
  // Two faces touching at one vertex.
  EXPECT_THROW(extract_patch(mesh, {0, 8}), TextureError);
  EXPECT_THROW(extract_patch(mesh, {}), TextureError);
  EXPECT_THROW(extract_patch(mesh, {99}), TextureError);
}

// A flat 20 x 20 grid over [-1, 1]^2 with a square finger of `height`
// rising from the cell whose corner is the origin (the cell's two faces
// become the finger's four walls, in `rings` storeys, and its cap).
geometry::MeshData grid_with_finger(double height, int rings) {
  const int n = 20;
  geometry::MeshData m = testing::flat_grid(n);
  const int a = (n / 2) + (n / 2) * (n + 1), b = a + 1, c = a + n + 2, d = a + n + 1;  // counter-clockwise
  std::vector<Eigen::Vector3i> faces;
  bool counter_clockwise = true;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const Eigen::Vector3i t = m.F.row(f).transpose();
    const auto corner = [&](int v) { return v == a || v == b || v == c || v == d; };
    if (corner(t(0)) && corner(t(1)) && corner(t(2))) {
      const Eigen::Vector3d e1 = m.V.row(t(1)) - m.V.row(t(0)), e2 = m.V.row(t(2)) - m.V.row(t(0));
      counter_clockwise = e1.cross(e2).z() > 0.0;
    } else {
      faces.push_back(t);
    }
  }
  const auto face = [&](int i, int j, int k) {
    faces.push_back(counter_clockwise ? Eigen::Vector3i(i, j, k) : Eigen::Vector3i(i, k, j));
  };
  std::vector<Eigen::Vector3d> V(m.V.rows());
  for (Eigen::Index v = 0; v < m.V.rows(); ++v) V[v] = m.V.row(v).transpose();
  std::array<int, 4> ring{a, b, c, d};
  for (int r = 1; r <= rings; ++r) {
    std::array<int, 4> up{};
    for (int k = 0; k < 4; ++k) {
      up[k] = static_cast<int>(V.size());
      V.push_back(V[ring[k]] + Eigen::Vector3d(0.0, 0.0, height / rings));
    }
    for (int k = 0; k < 4; ++k) {
      const int l = (k + 1) % 4;
      face(ring[k], ring[l], up[l]);
      face(ring[k], up[l], up[k]);
    }
    ring = up;
  }
  face(ring[0], ring[1], ring[2]);
  face(ring[0], ring[2], ring[3]);
  m.V.resize(static_cast<Eigen::Index>(V.size()), 3);
  for (std::size_t v = 0; v < V.size(); ++v) m.V.row(static_cast<Eigen::Index>(v)) = V[v].transpose();
  m.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (std::size_t f = 0; f < faces.size(); ++f) m.F.row(static_cast<Eigen::Index>(f)) = faces[f].transpose();
  return m;
}

TEST(GrowDiskPatch, GrowsWithRadiusAndCoversTheComponent) {
  const geometry::MeshData m = testing::curved_grid(20);
  const geometry::TriangleMesh mesh(m.V, m.F);
  const SurfacePoint c = testing::point_above(m, 0.0, 0.0);
  const Patch small = grow_disk_patch(mesh, c, 0.3);
  const Patch large = grow_disk_patch(mesh, c, 0.8);
  EXPECT_GT(large.num_faces(), small.num_faces());
  EXPECT_GE(small.local_face(c.face), 0);
  const Patch all = grow_disk_patch(mesh, c, 100.0);
  EXPECT_EQ(all.num_faces(), m.F.rows());
}

TEST(GrowDiskPatch, FillsEnclosedRegionsOnClosedSurfaces) {
  const geometry::MeshData s = geometry::icosphere(3);
  const geometry::TriangleMesh mesh(s.V, s.F);
  const Patch p = grow_disk_patch(mesh, {0, Eigen::Vector3d(1, 1, 1) / 3.0}, 1.2);
  EXPECT_TRUE(patch_topology(p.F).is_disk());
  // The whole sphere is not a disk.
  try {
    grow_disk_patch(mesh, {0, Eigen::Vector3d(1, 1, 1) / 3.0}, 10.0);
    FAIL();
  } catch (const TextureError& e) {
    EXPECT_EQ(e.kind(), Kind::kNotADisk);
  }
}

// A finger inside the ball is a hole of the ball and is filled; a region
// with more area than the ball is the rest of the surface and stays out,
// so a ball around the base of a long finger is an annulus, not a disk.
TEST(GrowDiskPatch, FillsASmallFingerAndLeavesALongOneOut) {
  const double radius = 0.5;
  const geometry::MeshData short_finger = grid_with_finger(0.8, 8);
  const geometry::TriangleMesh with_short(short_finger.V, short_finger.F);
  const SurfacePoint source = testing::point_above(short_finger, 0.25, 0.05);
  ASSERT_GE(source.face, 0);
  const Patch p = grow_disk_patch(with_short, source, radius);
  EXPECT_TRUE(patch_topology(p.F).is_disk());
  EXPECT_GE(p.local_vertex(static_cast<int>(short_finger.V.rows()) - 1), 0) << "the finger's tip is in the patch";

  const geometry::MeshData long_finger = grid_with_finger(6.0, 60);
  const geometry::TriangleMesh with_long(long_finger.V, long_finger.F);
  try {
    grow_disk_patch(with_long, testing::point_above(long_finger, 0.25, 0.05), radius);
    FAIL() << "a ball around a long finger's base is an annulus";
  } catch (const TextureError& e) {
    EXPECT_EQ(e.kind(), Kind::kNotADisk);
  }
}

TEST(GrowDiskPatch, RejectsHandles) {
  const geometry::MeshData t = torus(24, 12);
  const geometry::TriangleMesh mesh(t.V, t.F);
  EXPECT_TRUE(patch_topology(grow_disk_patch(mesh, {0, Eigen::Vector3d(1, 1, 1) / 3.0}, 0.4).F).is_disk());
  try {
    grow_disk_patch(mesh, {0, Eigen::Vector3d(1, 1, 1) / 3.0}, 1.5);  // wraps around the tube
    FAIL();
  } catch (const TextureError& e) {
    EXPECT_EQ(e.kind(), Kind::kNotADisk);
    EXPECT_NE(std::string(e.what()).find("handle"), std::string::npos) << e.what();
  }
}

TEST(GrowDiskPatch, RejectsHolesOfTheMesh) {
  geometry::MeshData m = testing::flat_grid(10);
  // Cut a hole near the centre: drop the two faces of one cell.
  Faces F(m.F.rows() - 2, 3);
  for (Eigen::Index f = 0, k = 0; f < m.F.rows(); ++f)
    if (f != 2 * 55 && f != 2 * 55 + 1) F.row(k++) = m.F.row(f);
  const geometry::TriangleMesh mesh(m.V, F);
  const SurfacePoint c{0, Eigen::Vector3d(1, 1, 1) / 3.0};
  try {
    grow_disk_patch(mesh, c, 2.0);
    FAIL();
  } catch (const TextureError& e) {
    EXPECT_EQ(e.kind(), Kind::kNotADisk);
  }
}

TEST(EdgeDistances, ExactAlongAStraightEdgeChain) {
  const geometry::MeshData m = testing::flat_grid(4);  // spacing 0.5
  const geometry::TriangleMesh mesh(m.V, m.F);
  const Eigen::VectorXd d = edge_distances(mesh, {0, Eigen::Vector3d(1, 0, 0)});
  EXPECT_DOUBLE_EQ(d(0), 0.0);
  EXPECT_DOUBLE_EQ(d(4), 2.0);
  EXPECT_THROW(edge_distances(mesh, {0, Eigen::Vector3d(2, 0, 0)}), TextureError);
}

}  // namespace
}  // namespace depict::texture
