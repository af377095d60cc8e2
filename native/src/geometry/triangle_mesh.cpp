// GCC 12 at -O2 and above reports OpenMesh's deliberately uninitialised
// VectorT default constructor (PropertyT<Vec3d>::push_back) as
// -Wmaybe-uninitialized from inside system headers; only this file
// instantiates OpenMesh, so the suppression stays local.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include "depict/geometry/triangle_mesh.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <mutex>
#include <numeric>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

namespace depict::geometry {

const char* to_string(MeshError::Kind kind) {
  using K = MeshError::Kind;
  switch (kind) {
    case K::kEmpty: return "empty";
    case K::kIndexOutOfRange: return "index_out_of_range";
    case K::kNonFiniteVertex: return "non_finite_vertex";
    case K::kDegenerateFace: return "degenerate_face";
    case K::kNonManifoldEdge: return "non_manifold_edge";
    case K::kNonManifoldVertex: return "non_manifold_vertex";
  }
  return "unknown";
}

// OpenMesh kernel with double-precision points (OpenMesh's default is float).
struct OpenMeshTraits : OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
};
using OpenMeshType = OpenMesh::TriMesh_ArrayKernelT<OpenMeshTraits>;

struct TriangleMesh::Impl {
  Vertices V;
  Faces F;
  MeshTopology topology;
  // Built on the first halfedge query (most callers need only V, F and
  // topology: a third of the construction time on a large mesh).
  mutable std::once_flag openmesh_built;
  mutable OpenMeshType openmesh;  // vertex handle idx == row of V, face handle idx == row of F

  const OpenMeshType& mesh() const {
    std::call_once(openmesh_built, [this] {
      openmesh.reserve(static_cast<std::size_t>(V.rows()), static_cast<std::size_t>(3 * F.rows()),
                       static_cast<std::size_t>(F.rows()));
      for (Eigen::Index v = 0; v < V.rows(); ++v) {
        openmesh.add_vertex(OpenMeshType::Point(V(v, 0), V(v, 1), V(v, 2)));
      }
      for (Eigen::Index f = 0; f < F.rows(); ++f) {
        const auto fh = openmesh.add_face(OpenMesh::VertexHandle(F(f, 0)), OpenMesh::VertexHandle(F(f, 1)),
                                          OpenMesh::VertexHandle(F(f, 2)));
        // validate_mesh() admits only meshes OpenMesh can represent.
        if (!fh.is_valid() || fh.idx() != f) {
          throw std::logic_error("TriangleMesh: OpenMesh rejected validated face " + std::to_string(f));
        }
      }
    });
    return openmesh;
  }
};

namespace {

using Kind = MeshError::Kind;

[[noreturn]] void fail(Kind kind, const std::string& what) {
  throw MeshError(kind, "invalid mesh: " + what);
}

std::string format_double(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

void check_counts(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F) {
  if (V.rows() == 0) fail(Kind::kEmpty, "no vertices (V has 0 rows)");
  if (F.rows() == 0) fail(Kind::kEmpty, "no faces (F has 0 rows)");
}

// The checks below run on every call of the per-triangle functions, so
// each first answers "all good?" with one vectorised pass over the array
// as a flat vector (rows are contiguous for arrays from NumPy) and only
// looks for the offending element when the answer is no.
template <typename Matrix>
bool contiguous(const Eigen::Ref<const Matrix>& A) {
  return A.outerStride() == A.cols();
}

void check_indices(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F) {
  const Eigen::Index n = V.rows();
  if (F.rows() == 0) return;
  if (contiguous(F)) {
    const Eigen::Map<const Eigen::VectorXi> all(F.data(), F.size());
    if (all.minCoeff() >= 0 && all.maxCoeff() < n) return;
  } else if (F.minCoeff() >= 0 && F.maxCoeff() < n) {
    return;
  }
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int i = F(f, k);
      if (i < 0 || i >= n) {
        fail(Kind::kIndexOutOfRange, "face " + std::to_string(f) + " references vertex " +
                                         std::to_string(i) + ", out of range [0, " +
                                         std::to_string(n) + ")");
      }
    }
  }
}

void check_finite(const Eigen::Ref<const Vertices>& V) {
  if (contiguous(V) ? Eigen::Map<const Eigen::VectorXd>(V.data(), V.size()).allFinite() : V.allFinite()) return;
  for (Eigen::Index v = 0; v < V.rows(); ++v) {
    if (!V.row(v).allFinite()) {
      fail(Kind::kNonFiniteVertex, "vertex " + std::to_string(v) +
                                       " has a non-finite coordinate (" +
                                       format_double(V(v, 0)) + ", " + format_double(V(v, 1)) +
                                       ", " + format_double(V(v, 2)) + ")");
    }
  }
}

// Fails when face f (vertices a, b, c) names one vertex twice.
void require_distinct(Eigen::Index f, int a, int b, int c) {
  if (a == b || b == c || c == a) {
    const int repeated = (a == b || a == c) ? a : b;
    fail(Kind::kDegenerateFace, "face " + std::to_string(f) + " is degenerate: vertex " +
                                    std::to_string(repeated) + " is repeated");
  }
}

// The combinatorial half of step 4: a face naming one vertex twice.
void check_repeated(const Eigen::Ref<const Faces>& F) {
  bool any = false;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const int a = F(f, 0), b = F(f, 1), c = F(f, 2);
    any |= (a == b) | (b == c) | (c == a);
  }
  if (!any) return;
  for (Eigen::Index f = 0; f < F.rows(); ++f) require_distinct(f, F(f, 0), F(f, 1), F(f, 2));
}

// (2 area, longest edge^2) of face f: 2 area / longest^2 bounds the sine of
// every angle from below, a scale-free flatness measure.
std::pair<double, double> twice_area_and_longest_sq(const Eigen::Ref<const Vertices>& V, int a, int b, int c) {
  const Eigen::RowVector3d e0 = V.row(b) - V.row(a);
  const Eigen::RowVector3d e1 = V.row(c) - V.row(b);
  const Eigen::RowVector3d e2 = V.row(a) - V.row(c);
  return {e0.cross(-e2).norm(), std::max({e0.squaredNorm(), e1.squaredNorm(), e2.squaredNorm()})};
}

void check_degenerate(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F,
                      double tolerance) {
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const int a = F(f, 0), b = F(f, 1), c = F(f, 2);
    require_distinct(f, a, b, c);
    const auto [twice_area, longest_sq] = twice_area_and_longest_sq(V, a, b, c);
    if (!(twice_area > tolerance * longest_sq)) {
      const double ratio = longest_sq > 0.0 ? twice_area / longest_sq : 0.0;
      fail(Kind::kDegenerateFace, "face " + std::to_string(f) +
                                      " is degenerate: zero area (2*area/longest_edge^2 = " +
                                      format_double(ratio) + ", tolerance " +
                                      format_double(tolerance) + ")");
    }
  }
}

// twin[h]: the opposite halfedge of halfedge h = 3 f + k, or -1 on a
// boundary edge.
std::vector<int> twins(const Eigen::Ref<const Faces>& F, const MeshTopology& topology) {
  const Faces& adjacency = topology.face_adjacency();
  std::vector<int> twin(static_cast<std::size_t>(3 * F.rows()), -1);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int g = adjacency(f, k);
      if (g < 0) continue;
      const int to = F(f, (k + 1) % 3);
      const int j = F(g, 0) == to ? 0 : F(g, 1) == to ? 1 : 2;
      twin[static_cast<std::size_t>(3 * f + k)] = static_cast<int>(3 * g + j);
    }
  }
  return twin;
}

int find_root(std::vector<int>& parent, int x) {
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];  // path halving
    x = parent[x];
  }
  return x;
}

// Step 6: corners (f, k) at the same vertex are joined when their faces
// share an edge incident to that vertex; a manifold vertex has one class.
void check_fans(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F,
                const std::vector<int>& twin) {
  const int num_corners = static_cast<int>(3 * F.rows());
  std::vector<int> parent(static_cast<std::size_t>(num_corners));
  std::iota(parent.begin(), parent.end(), 0);
  for (int h = 0; h < num_corners; ++h) {
    // h leaves vertex F[h]; its twin g arrives at F[h], whose corner in g's
    // face is the next one.
    const int g = twin[h];
    if (g < 0) continue;
    const int corner = 3 * (g / 3) + (g % 3 + 1) % 3;
    const int rh = find_root(parent, h), rc = find_root(parent, corner);
    if (rh != rc) parent[rh] = rc;
  }
  std::vector<int> fan(static_cast<std::size_t>(V.rows()), -1);
  std::vector<int> seen_roots;
  for (int c = 0; c < num_corners; ++c) {
    const int v = F(c / 3, c % 3);
    const int root = find_root(parent, c);
    if (fan[v] == -1) {
      fan[v] = root;
    } else if (fan[v] != root) {
      // Count distinct fans exactly for the message; cheap, only on failure.
      seen_roots.clear();
      for (int c2 = 0; c2 < num_corners; ++c2) {
        if (F(c2 / 3, c2 % 3) == v) seen_roots.push_back(find_root(parent, c2));
      }
      std::sort(seen_roots.begin(), seen_roots.end());
      const auto fans = std::unique(seen_roots.begin(), seen_roots.end()) - seen_roots.begin();
      fail(Kind::kNonManifoldVertex, "non-manifold vertex " + std::to_string(v) +
                                         ": its faces form " + std::to_string(fans) +
                                         " separate fans (bowtie)");
    }
  }
}

// 2 area / longest edge^2 of triangle (a, b, c): check_degenerate's
// measure, a lower bound on the sine of every angle; 0 for a point.
double triangle_quality(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d e0 = b - a, e1 = c - b, e2 = a - c;
  const double longest_sq = std::max({e0.squaredNorm(), e1.squaredNorm(), e2.squaredNorm()});
  return longest_sq > 0.0 ? e0.cross(-e2).norm() / longest_sq : 0.0;
}

// Ear clipping of one polygon with corners P (k >= 3, in order); appends
// its k - 2 triangles as local corner indices. See triangulate_polygons().
void clip_polygon(const std::vector<Eigen::Vector3d>& P, std::vector<Eigen::Vector3i>& out) {
  const int k = static_cast<int>(P.size());
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& p : P) centre += p / k;
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // Newell: 2 area times the unit normal
  for (int i = 0; i < k; ++i) normal += (P[i] - centre).cross(P[(i + 1) % k] - centre);
  const Eigen::Vector3d u = normal.isZero(0.0) ? Eigen::Vector3d::UnitX().eval() : normal.unitOrthogonal();
  const Eigen::Vector3d v = normal.normalized().cross(u);  // (u, v) sees the polygon counter-clockwise
  std::vector<Eigen::Vector2d> q(static_cast<std::size_t>(k));
  double extent_sq = 0.0;
  for (int i = 0; i < k; ++i) {
    q[i] = {(P[i] - centre).dot(u), (P[i] - centre).dot(v)};
    extent_sq = std::max(extent_sq, q[i].squaredNorm());
  }
  // Twice the signed area of (a, b, c) in the plane; "on an edge" within
  // rounding of the polygon's size counts as inside, so that no ear leaves
  // a corner on its new edge.
  auto orient = [&q](int a, int b, int c) {
    const Eigen::Vector2d x = q[b] - q[a], y = q[c] - q[a];
    return x.x() * y.y() - x.y() * y.x();
  };
  const double on_edge = -1e-12 * extent_sq;
  std::vector<int> prev(static_cast<std::size_t>(k)), next(static_cast<std::size_t>(k));
  for (int i = 0; i < k; ++i) {
    prev[i] = (i + k - 1) % k;
    next[i] = (i + 1) % k;
  }
  // An ear's quality, or -1 when i is reflex, flat or its triangle holds another corner.
  auto ear = [&](int i) {
    const int a = prev[i], c = next[i];
    if (!(orient(a, i, c) > 0.0)) return -1.0;
    for (int j = next[c]; j != a; j = next[j]) {
      if (orient(a, i, j) >= on_edge && orient(i, c, j) >= on_edge && orient(c, a, j) >= on_edge) return -1.0;
    }
    return triangle_quality(P[a], P[i], P[c]);
  };
  std::vector<double> score(static_cast<std::size_t>(k));
  for (int i = 0; i < k; ++i) score[i] = ear(i);
  int start = 0;
  for (int left = k; left > 3; --left) {
    auto widest = [&]() {
      int best = start;
      for (int i = next[start]; i != start; i = next[i]) {
        if (score[i] > score[best]) best = i;
      }
      return best;
    };
    int best = widest();
    if (score[best] < 0.0) {  // scores of far corners go stale as corners leave: refresh once
      for (int i = start, n = 0; n < left; i = next[i], ++n) score[i] = ear(i);
      best = widest();
    }
    if (score[best] < 0.0) {  // self-overlapping or flat: the most convex corner, as a last resort
      for (int i = next[start]; i != start; i = next[i]) {
        if (orient(prev[i], i, next[i]) > orient(prev[best], best, next[best])) best = i;
      }
    }
    const int a = prev[best], c = next[best];
    out.emplace_back(a, best, c);
    next[a] = c;
    prev[c] = a;
    start = a;
    score[a] = ear(a);
    score[c] = ear(c);
  }
  out.emplace_back(start, next[start], next[next[start]]);  // a triangle keeps its corners' order
}

}  // namespace

Faces triangulate_polygons(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Eigen::VectorXi>& corners,
                           const Eigen::Ref<const Eigen::VectorXi>& sizes) {
  Eigen::Index total = 0;
  for (Eigen::Index p = 0; p < sizes.size(); ++p) {
    if (sizes(p) < 3) {
      throw std::invalid_argument("polygon " + std::to_string(p) + " has " + std::to_string(sizes(p)) +
                                  " corners; a polygon needs at least 3");
    }
    total += sizes(p);
  }
  if (total != corners.size()) {
    throw std::invalid_argument("the polygon sizes add up to " + std::to_string(total) + " corners, but " +
                                std::to_string(corners.size()) + " corners were given");
  }
  const Eigen::Index n = V.rows();
  for (Eigen::Index c = 0; c < corners.size(); ++c) {
    const int i = corners(c);
    if (i < 0 || i >= n) {
      fail(Kind::kIndexOutOfRange, "polygon corner " + std::to_string(c) + " references vertex " +
                                       std::to_string(i) + ", out of range [0, " + std::to_string(n) + ")");
    }
    if (!V.row(i).allFinite()) {
      fail(Kind::kNonFiniteVertex, "vertex " + std::to_string(i) + " has a non-finite coordinate (" +
                                       format_double(V(i, 0)) + ", " + format_double(V(i, 1)) + ", " +
                                       format_double(V(i, 2)) + ")");
    }
  }
  Faces T(total - 2 * sizes.size(), 3);
  std::vector<Eigen::Vector3d> P;
  std::vector<Eigen::Vector3i> local;
  Eigen::Index first = 0, row = 0;
  for (Eigen::Index p = 0; p < sizes.size(); ++p) {
    P.clear();
    local.clear();
    for (int k = 0; k < sizes(p); ++k) P.push_back(V.row(corners(first + k)).transpose());
    clip_polygon(P, local);
    const int offset = static_cast<int>(first);
    for (const auto& t : local) {
      T.row(row++) << t(0) + offset, t(1) + offset, t(2) + offset;
    }
    first += sizes(p);
  }
  return T;
}

void validate_face_indices(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F) {
  check_counts(V, F);
  check_indices(V, F);
}

void validate_triangle_soup(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F) {
  validate_face_indices(V, F);
  check_finite(V);
  check_repeated(F);
}

void validate_finite_vertices(const Eigen::Ref<const Vertices>& V) { check_finite(V); }

void validate_face_array(const Eigen::Ref<const Faces>& F) {
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      if (F(f, k) < 0) {
        fail(Kind::kIndexOutOfRange, "face " + std::to_string(f) + " references vertex " +
                                         std::to_string(F(f, k)) + ", a negative index");
      }
    }
  }
  check_repeated(F);
}

MeshTopology validated_topology(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F,
                                double degenerate_tolerance) {
  validate_face_indices(V, F);
  check_finite(V);
  check_degenerate(V, F, degenerate_tolerance);
  MeshTopology topology(V.rows(), F);  // step 5: throws kNonManifoldEdge
  check_fans(V, F, twins(F, topology));
  return topology;
}

Eigen::Array<bool, Eigen::Dynamic, 1> degenerate_faces(const Eigen::Ref<const Vertices>& V,
                                                       const Eigen::Ref<const Faces>& F,
                                                       double degenerate_tolerance) {
  check_indices(V, F);
  Eigen::Array<bool, Eigen::Dynamic, 1> degenerate(F.rows());
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const int a = F(f, 0), b = F(f, 1), c = F(f, 2);
    const auto [twice_area, longest_sq] = twice_area_and_longest_sq(V, a, b, c);
    const bool finite = std::isfinite(twice_area) && std::isfinite(longest_sq);
    degenerate(f) = a == b || b == c || c == a || (finite && !(twice_area > degenerate_tolerance * longest_sq));
  }
  return degenerate;
}

void validate_mesh(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F,
                   double degenerate_tolerance) {
  validated_topology(V, F, degenerate_tolerance);
}

TriangleMesh::TriangleMesh(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F,
                           double degenerate_tolerance) {
  auto impl = std::make_shared<Impl>();
  impl->topology = validated_topology(V, F, degenerate_tolerance);
  impl->V = V;
  impl->F = F;
  impl_ = std::move(impl);
}

int TriangleMesh::num_vertices() const { return static_cast<int>(impl_->V.rows()); }
int TriangleMesh::num_faces() const { return static_cast<int>(impl_->F.rows()); }
int TriangleMesh::num_edges() const { return impl_->topology.num_edges(); }
const Vertices& TriangleMesh::vertices() const { return impl_->V; }
const Faces& TriangleMesh::faces() const { return impl_->F; }

TriangleMesh::Edges TriangleMesh::edges() const {
  const OpenMeshType& mesh = impl_->mesh();
  std::vector<std::pair<int, int>> list;
  list.reserve(mesh.n_edges());
  for (const auto eh : mesh.edges()) {
    const int a = eh.v0().idx(), b = eh.v1().idx();
    list.emplace_back(std::min(a, b), std::max(a, b));
  }
  std::sort(list.begin(), list.end());
  Edges E(static_cast<Eigen::Index>(list.size()), 2);
  for (std::size_t e = 0; e < list.size(); ++e) {
    E(static_cast<Eigen::Index>(e), 0) = list[e].first;
    E(static_cast<Eigen::Index>(e), 1) = list[e].second;
  }
  return E;
}

bool TriangleMesh::is_boundary_vertex(int v) const {
  const OpenMeshType& mesh = impl_->mesh();
  if (v < 0 || v >= num_vertices()) throw std::out_of_range("vertex index out of range");
  const OpenMesh::VertexHandle vh(v);
  return !mesh.is_isolated(vh) && mesh.is_boundary(vh);
}

bool TriangleMesh::is_loose_vertex(int v) const {
  const OpenMeshType& mesh = impl_->mesh();
  if (v < 0 || v >= num_vertices()) throw std::out_of_range("vertex index out of range");
  return mesh.is_isolated(OpenMesh::VertexHandle(v));
}

std::vector<int> TriangleMesh::boundary_vertices() const {
  std::vector<int> out;
  for (int v = 0; v < num_vertices(); ++v) {
    if (is_boundary_vertex(v)) out.push_back(v);
  }
  return out;
}

std::vector<std::vector<int>> TriangleMesh::boundary_loops() const {
  const OpenMeshType& mesh = impl_->mesh();
  std::vector<std::vector<int>> loops;
  std::vector<bool> visited(mesh.n_halfedges(), false);
  for (const auto start : mesh.halfedges()) {
    if (!start.is_boundary() || visited[static_cast<std::size_t>(start.idx())]) continue;
    // Boundary halfedges (no face) run against the faces' direction; walk
    // them and reverse, so the loop follows the faces' own edges.
    std::vector<int> loop;
    auto h = start;
    do {
      visited[static_cast<std::size_t>(h.idx())] = true;
      loop.push_back(h.from().idx());
      h = h.next();
    } while (h != start);
    std::reverse(loop.begin(), loop.end());
    std::rotate(loop.begin(), std::min_element(loop.begin(), loop.end()), loop.end());
    loops.push_back(std::move(loop));
  }
  std::sort(loops.begin(), loops.end(),
            [](const std::vector<int>& x, const std::vector<int>& y) { return x[0] < y[0]; });
  return loops;
}

std::vector<int> TriangleMesh::vertex_one_ring(int v) const {
  const OpenMeshType& mesh = impl_->mesh();
  if (v < 0 || v >= num_vertices()) {
    throw std::out_of_range("vertex_one_ring: vertex " + std::to_string(v) +
                            " out of range [0, " + std::to_string(num_vertices()) + ")");
  }
  std::vector<int> ring;
  const auto vh = OpenMesh::make_smart(OpenMesh::VertexHandle(v), mesh);
  if (mesh.is_isolated(vh)) return ring;
  // OpenMesh keeps a boundary vertex's outgoing halfedge on the boundary:
  // its face-less side is the hole. Rotating counter-clockwise from there
  // first crosses the hole, so start one step later and end on it.
  auto start = vh.out();
  if (start.is_boundary()) start = start.prev().opp();
  auto h = start;
  do {
    ring.push_back(h.to().idx());
    h = h.prev().opp();  // counter-clockwise rotation around v
  } while (h != start);
  return ring;
}

Faces TriangleMesh::face_adjacency() const {
  const OpenMeshType& mesh = impl_->mesh();
  const Faces& F = impl_->F;
  Faces A(F.rows(), 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const auto h = mesh.find_halfedge(OpenMesh::VertexHandle(F(f, k)),
                                         OpenMesh::VertexHandle(F(f, (k + 1) % 3)));
      const auto opposite_face = mesh.opposite_face_handle(h);
      A(f, k) = opposite_face.is_valid() ? opposite_face.idx() : -1;
    }
  }
  return A;
}

const MeshTopology& TriangleMesh::topology() const { return impl_->topology; }

}  // namespace depict::geometry
