#include "depict/texture/patch.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <queue>
#include <sstream>
#include <string>
#include <utility>

#include "depict/geometry/mesh_topology.h"
#include "depict/texture/errors.h"

namespace depict::texture {

using Kind = TextureError::Kind;

namespace {

int find_sorted(const Eigen::VectorXi& sorted, int value) {
  const int* begin = sorted.data();
  const int* end = begin + sorted.size();
  const int* it = std::lower_bound(begin, end, value);
  return (it != end && *it == value) ? static_cast<int>(it - begin) : -1;
}

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(int n) : parent(static_cast<std::size_t>(n)) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(int a, int b) { parent[find(a)] = find(b); }
};

std::string describe(const PatchTopology& t) {
  std::ostringstream s;
  s << t.components << " component(s), " << t.boundary_loops << " boundary loop(s), Euler characteristic "
    << t.euler_characteristic() << " (a disk has 1, 1 and 1)";
  return s.str();
}

}  // namespace

int Patch::local_face(int mesh_face) const { return find_sorted(faces, mesh_face); }
int Patch::local_vertex(int mesh_vertex) const { return find_sorted(vertices, mesh_vertex); }

std::vector<char> Patch::boundary_mask() const {
  std::vector<char> mask(static_cast<std::size_t>(num_vertices()), 0);
  for (int v : boundary) mask[v] = 1;
  return mask;
}

Eigen::Vector3d checked_barycentric(const SurfacePoint& point, int num_faces, const char* what) {
  if (point.face < 0 || point.face >= num_faces)
    throw TextureError(Kind::kInvalidArgument, std::string(what) + ": face " + std::to_string(point.face) +
                                                   " is outside [0, " + std::to_string(num_faces) + ")");
  const Eigen::Vector3d& w = point.barycentric;
  constexpr double kTolerance = 1e-6;
  if (!w.allFinite() || w.minCoeff() < -kTolerance || std::abs(w.sum() - 1.0) > kTolerance) {
    std::ostringstream s;
    s.precision(17);
    s << what << ": barycentric weights (" << w(0) << ", " << w(1) << ", " << w(2)
      << ") must be finite, >= 0 and sum to 1";
    throw TextureError(Kind::kInvalidArgument, s.str());
  }
  const Eigen::Vector3d clamped = w.cwiseMax(0.0);
  return clamped / clamped.sum();
}

PatchTopology patch_topology(const Eigen::Ref<const Faces>& F) {
  PatchTopology t;
  t.faces = static_cast<int>(F.rows());
  geometry::validate_face_array(F);
  if (F.rows() == 0) return t;
  // Vertices renumbered 0 .. n-1 in index order, so that memory follows
  // the face count and not the largest index.
  std::vector<int> ids(F.data(), F.data() + F.size());
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  const int n = static_cast<int>(ids.size());
  const auto local = [&ids](int v) {
    return static_cast<int>(std::lower_bound(ids.begin(), ids.end(), v) - ids.begin());
  };
  std::vector<char> used(static_cast<std::size_t>(n), 0);
  UnionFind components(n);
  std::vector<std::pair<int, int>> edges;
  edges.reserve(static_cast<std::size_t>(3 * F.rows()));
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = local(F(f, k)), b = local(F(f, (k + 1) % 3));
      used[a] = 1;
      components.unite(a, b);
      edges.emplace_back(std::min(a, b), std::max(a, b));
    }
  std::sort(edges.begin(), edges.end());
  // Boundary edges are the ones that appear once.
  UnionFind loops(n);
  std::vector<char> on_loop(static_cast<std::size_t>(n), 0);
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i;
    while (j < edges.size() && edges[j] == edges[i]) ++j;
    ++t.edges;
    if (j - i == 1) {
      loops.unite(edges[i].first, edges[i].second);
      on_loop[edges[i].first] = on_loop[edges[i].second] = 1;
    }
    i = j;
  }
  for (int v = 0; v < n; ++v) {
    if (!used[v]) continue;
    ++t.vertices;
    if (components.find(v) == v) ++t.components;
    if (on_loop[v] && loops.find(v) == v) ++t.boundary_loops;
  }
  return t;
}

Patch extract_patch(const geometry::TriangleMesh& mesh, const std::vector<int>& faces) {
  if (faces.empty()) throw TextureError(Kind::kInvalidArgument, "extract_patch: no faces given");
  std::vector<int> sorted = faces;
  std::sort(sorted.begin(), sorted.end());
  sorted.erase(std::unique(sorted.begin(), sorted.end()), sorted.end());
  if (sorted.front() < 0 || sorted.back() >= mesh.num_faces())
    throw TextureError(Kind::kInvalidArgument,
                       "extract_patch: face id " + std::to_string(sorted.front() < 0 ? sorted.front() : sorted.back()) +
                           " is outside [0, " + std::to_string(mesh.num_faces()) + ")");
  const Faces& MF = mesh.faces();
  std::vector<int> verts;
  verts.reserve(sorted.size() * 3);
  for (int f : sorted)
    for (int k = 0; k < 3; ++k) verts.push_back(MF(f, k));
  std::sort(verts.begin(), verts.end());
  verts.erase(std::unique(verts.begin(), verts.end()), verts.end());

  Patch patch;
  patch.faces = Eigen::Map<const Eigen::VectorXi>(sorted.data(), static_cast<Eigen::Index>(sorted.size()));
  patch.vertices = Eigen::Map<const Eigen::VectorXi>(verts.data(), static_cast<Eigen::Index>(verts.size()));
  patch.V.resize(patch.vertices.size(), 3);
  for (Eigen::Index i = 0; i < patch.vertices.size(); ++i) patch.V.row(i) = mesh.vertices().row(patch.vertices(i));
  patch.F.resize(patch.faces.size(), 3);
  for (Eigen::Index f = 0; f < patch.faces.size(); ++f)
    for (int k = 0; k < 3; ++k) patch.F(f, k) = patch.local_vertex(MF(patch.faces(f), k));

  const PatchTopology topology = patch_topology(patch.F);
  if (!topology.is_disk())
    throw TextureError(Kind::kNotADisk, "the texture's patch is not a disk: " + describe(topology) +
                                            "; it contains a hole of the mesh or wraps around a handle");
  try {
    patch.boundary = geometry::validated_topology(patch.V, patch.F, 0.0).boundary_loops().front();
  } catch (const geometry::MeshError& e) {
    throw TextureError(Kind::kNotADisk, std::string("the texture's patch is not a disk: ") + e.what());
  }
  return patch;
}

Eigen::VectorXd edge_distances(const geometry::TriangleMesh& mesh, const SurfacePoint& source) {
  const Eigen::Vector3d w = checked_barycentric(source, mesh.num_faces(), "edge_distances");
  const Vertices& V = mesh.vertices();
  const Faces& F = mesh.faces();
  const Eigen::Vector3d p = w(0) * V.row(F(source.face, 0)).transpose() +
                            w(1) * V.row(F(source.face, 1)).transpose() +
                            w(2) * V.row(F(source.face, 2)).transpose();
  const geometry::MeshTopology& topology = mesh.topology();
  Eigen::VectorXd dist = Eigen::VectorXd::Constant(mesh.num_vertices(), std::numeric_limits<double>::infinity());
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  for (int k = 0; k < 3; ++k) {
    const int v = F(source.face, k);
    const double d = (V.row(v).transpose() - p).norm();
    if (d < dist(v)) {
      dist(v) = d;
      queue.emplace(d, v);
    }
  }
  while (!queue.empty()) {
    const auto [d, v] = queue.top();
    queue.pop();
    if (d > dist(v)) continue;
    for (const int u : topology.neighbours(v)) {
      const double du = d + (V.row(u) - V.row(v)).norm();
      if (du < dist(u)) {
        dist(u) = du;
        queue.emplace(du, u);
      }
    }
  }
  return dist;
}

namespace {

// Faces of the ball of `radius`, holes filled and pinches removed.
std::vector<int> ball_faces(const geometry::TriangleMesh& mesh, const Faces& adjacency, const Eigen::VectorXd& dist,
                            int source_face, double radius) {
  const Faces& F = mesh.faces();
  const Vertices& V = mesh.vertices();
  const int nf = mesh.num_faces();
  std::vector<char> in(static_cast<std::size_t>(nf), 0);
  std::vector<char> reachable(static_cast<std::size_t>(nf), 0);
  for (int f = 0; f < nf; ++f) {
    const double dmin = std::min({dist(F(f, 0)), dist(F(f, 1)), dist(F(f, 2))});
    reachable[f] = std::isfinite(dmin) ? 1 : 0;
    in[f] = dmin < radius ? 1 : 0;
  }
  in[source_face] = 1;

  for (int round = 0; round < 8; ++round) {
    bool changed = false;
    // Complement regions within the source's component.
    std::vector<int> region(static_cast<std::size_t>(nf), -1);
    std::vector<std::vector<int>> regions;
    std::vector<char> touches_mesh_boundary;
    std::vector<double> region_area;
    for (int f = 0; f < nf; ++f) {
      if (in[f] || !reachable[f] || region[f] >= 0) continue;
      const int id = static_cast<int>(regions.size());
      regions.emplace_back();
      touches_mesh_boundary.push_back(0);
      region_area.push_back(0.0);
      std::vector<int> stack{f};
      region[f] = id;
      while (!stack.empty()) {
        const int g = stack.back();
        stack.pop_back();
        regions[id].push_back(g);
        const Eigen::Vector3d e1 = V.row(F(g, 1)) - V.row(F(g, 0));
        const Eigen::Vector3d e2 = V.row(F(g, 2)) - V.row(F(g, 0));
        region_area[id] += 0.5 * e1.cross(e2).norm();
        for (int k = 0; k < 3; ++k) {
          const int h = adjacency(g, k);
          if (h < 0) {
            touches_mesh_boundary[id] = 1;
          } else if (!in[h] && region[h] < 0) {
            region[h] = id;
            stack.push_back(h);
          }
        }
      }
    }
    // Keep every region that reaches the mesh boundary; on a closed
    // component keep the largest; fill the rest.
    int keep = -1;
    const bool any_boundary =
        std::find(touches_mesh_boundary.begin(), touches_mesh_boundary.end(), 1) != touches_mesh_boundary.end();
    if (!any_boundary && !regions.empty())
      keep = static_cast<int>(std::max_element(region_area.begin(), region_area.end()) - region_area.begin());
    for (std::size_t r = 0; r < regions.size(); ++r) {
      if (touches_mesh_boundary[r] || static_cast<int>(r) == keep) continue;
      for (int g : regions[r]) in[g] = 1;
      changed = true;
    }
    // Pinch vertices: the selected faces around a vertex form several fans.
    // Going around v, a fan starts at each selected face whose neighbour
    // across its edge (F(f, k-1), F(f, k)) is not selected (or missing);
    // counting those starts per vertex counts the fans (0 for a full ring).
    std::vector<int> fan_starts(static_cast<std::size_t>(mesh.num_vertices()), 0);
    for (int f = 0; f < nf; ++f) {
      if (!in[f]) continue;
      for (int k = 0; k < 3; ++k) {
        const int h = adjacency(f, (k + 2) % 3);
        if (h < 0 || !in[h]) ++fan_starts[F(f, k)];
      }
    }
    std::vector<int> pinched;
    for (int v = 0; v < mesh.num_vertices(); ++v)
      if (fan_starts[v] > 1) pinched.push_back(v);
    // Each pinch vertex gets its whole star (the faces around it).
    if (!pinched.empty()) {
      std::vector<char> is_pinched(static_cast<std::size_t>(mesh.num_vertices()), 0);
      for (int v : pinched) is_pinched[v] = 1;
      for (int f = 0; f < nf; ++f)
        if (!in[f] && (is_pinched[F(f, 0)] || is_pinched[F(f, 1)] || is_pinched[F(f, 2)])) {
          in[f] = 1;
          changed = true;
        }
    }
    if (!changed) break;
  }
  std::vector<int> faces;
  for (int f = 0; f < nf; ++f)
    if (in[f]) faces.push_back(f);
  return faces;
}

}  // namespace

Patch grow_disk_patch(const geometry::TriangleMesh& mesh, const SurfacePoint& source, double radius) {
  if (!(radius > 0.0) || !std::isfinite(radius))
    throw TextureError(Kind::kInvalidArgument, "grow_disk_patch: radius must be positive and finite, got " +
                                                   std::to_string(radius));
  const Eigen::VectorXd dist = edge_distances(mesh, source);
  return extract_patch(mesh, ball_faces(mesh, mesh.topology().face_adjacency(), dist, source.face, radius));
}

}  // namespace depict::texture
