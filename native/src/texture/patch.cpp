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

namespace {

// Dijkstra along mesh edges from the source point, stopped at `limit`: every
// vertex closer than `limit` gets its distance, the others keep +inf or an
// upper bound >= limit. `reached` (if given) receives the vertices closer
// than limit, nearest first. Its search costs what the ball does (the distance
// array is one value per mesh vertex).
Eigen::VectorXd bounded_edge_distances(const geometry::TriangleMesh& mesh, const SurfacePoint& source, double limit,
                                       std::vector<int>* reached) {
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
    if (!(d < limit)) break;
    queue.pop();
    if (d > dist(v)) continue;
    if (reached) reached->push_back(v);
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

double face_area(const Vertices& V, const Faces& F, int f) {
  const Eigen::Vector3d e1 = V.row(F(f, 1)) - V.row(F(f, 0));
  const Eigen::Vector3d e2 = V.row(F(f, 2)) - V.row(F(f, 0));
  return 0.5 * e1.cross(e2).norm();
}

// Faces of the ball of `radius`, holes filled and pinches removed. Local:
// the searches cost what the ball and the holes it fills do, whatever the
// mesh (its flag arrays are one per face and vertex).
std::vector<int> ball_faces(const geometry::TriangleMesh& mesh, const SurfacePoint& source, double radius) {
  const Faces& F = mesh.faces();
  const Vertices& V = mesh.vertices();
  const geometry::MeshTopology& topology = mesh.topology();
  const Faces& adjacency = topology.face_adjacency();
  const int nf = mesh.num_faces();
  std::vector<int> reached;  // the vertices closer than radius: the ball is their faces
  bounded_edge_distances(mesh, source, radius, &reached);
  std::vector<char> in(static_cast<std::size_t>(nf), 0);
  std::vector<int> ball;
  const auto add = [&](int f) {
    if (!in[f]) {
      in[f] = 1;
      ball.push_back(f);
    }
  };
  add(source.face);
  for (const int v : reached)
    for (const int f : topology.vertex_faces(v)) add(f);

  std::vector<int> region(static_cast<std::size_t>(nf), -1);
  std::vector<int> fan_starts(static_cast<std::size_t>(mesh.num_vertices()), 0);
  for (int round = 0; round < 8; ++round) {
    double ball_area = 0.0;
    for (const int f : ball) ball_area += face_area(V, F, f);
    // Complement regions next to the ball, each flooded until it reaches
    // the mesh boundary, another region left open, or more area than the
    // ball: such a region is the rest of the surface and is kept. A region
    // flooded whole is a hole the ball encloses and is filled, except that
    // on a closed surface with nothing kept the largest one stays.
    struct Region {
      std::vector<int> faces;
      double area = 0.0;
      bool kept = false;  // the flood stopped early: the rest of the surface
    };
    std::vector<Region> regions;
    std::vector<int> visited;
    for (std::size_t i = 0; i < ball.size(); ++i) {
      for (int k = 0; k < 3; ++k) {
        const int start = adjacency(ball[i], k);
        if (start < 0 || in[start] || region[start] >= 0) continue;
        const int id = static_cast<int>(regions.size());
        regions.emplace_back();
        Region& r = regions.back();
        std::vector<int> stack{start};
        region[start] = id;
        visited.push_back(start);
        while (!stack.empty() && !r.kept) {
          const int g = stack.back();
          stack.pop_back();
          r.faces.push_back(g);
          r.area += face_area(V, F, g);
          if (r.area > ball_area) r.kept = true;
          for (int j = 0; j < 3 && !r.kept; ++j) {
            const int h = adjacency(g, j);
            if (h < 0 || (!in[h] && region[h] >= 0 && region[h] != id)) {
              r.kept = true;  // the mesh boundary, or a region left open: the same rest of the surface
            } else if (!in[h] && region[h] < 0) {
              region[h] = id;
              visited.push_back(h);
              stack.push_back(h);
            }
          }
        }
      }
    }
    const bool any_kept = std::any_of(regions.begin(), regions.end(), [](const Region& r) { return r.kept; });
    int keep = -1;
    if (!any_kept && !regions.empty()) {
      keep = static_cast<int>(std::max_element(regions.begin(), regions.end(), [](const Region& a, const Region& b) {
                                return a.area < b.area;
                              }) - regions.begin());
    }
    bool changed = false;
    for (std::size_t r = 0; r < regions.size(); ++r) {
      if (regions[r].kept || static_cast<int>(r) == keep) continue;
      for (const int g : regions[r].faces) add(g);
      changed = true;
    }
    for (const int g : visited) region[g] = -1;
    // Pinch vertices: the selected faces around a vertex form several fans.
    // Going around v, a fan starts at each selected face whose neighbour
    // across its edge (F(f, k-1), F(f, k)) is not selected (or missing);
    // counting those starts per vertex counts the fans (0 for a full ring).
    std::vector<int> counted;
    for (const int f : ball) {
      for (int k = 0; k < 3; ++k) {
        const int h = adjacency(f, (k + 2) % 3);
        if (h < 0 || !in[h]) {
          if (fan_starts[F(f, k)]++ == 0) counted.push_back(F(f, k));
        }
      }
    }
    // Each pinch vertex gets its whole star (the faces around it).
    for (const int v : counted) {
      if (fan_starts[v] > 1) {
        for (const int f : topology.vertex_faces(v)) {
          if (!in[f]) {
            add(f);
            changed = true;
          }
        }
      }
    }
    for (const int v : counted) fan_starts[v] = 0;
    if (!changed) break;
  }
  std::sort(ball.begin(), ball.end());
  return ball;
}

}  // namespace

Eigen::VectorXd edge_distances(const geometry::TriangleMesh& mesh, const SurfacePoint& source) {
  return bounded_edge_distances(mesh, source, std::numeric_limits<double>::infinity(), nullptr);
}

Patch grow_disk_patch(const geometry::TriangleMesh& mesh, const SurfacePoint& source, double radius) {
  if (!(radius > 0.0) || !std::isfinite(radius))
    throw TextureError(Kind::kInvalidArgument, "grow_disk_patch: radius must be positive and finite, got " +
                                                   std::to_string(radius));
  return extract_patch(mesh, ball_faces(mesh, source, radius));
}

}  // namespace depict::texture
