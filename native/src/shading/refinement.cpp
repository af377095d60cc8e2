#include "depict/shading/refinement.h"

// GCC 12 at -O3 reports a false -Wmaybe-uninitialized inside OpenMesh's
// PropertyT<Vec3d>::push_back (a value-initialised T()) once it is inlined
// into add_vertex; the warning is about third-party code.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include "curve_distance.h"
#include "depict/geometry/triangle_mesh.h"

namespace depict::shading {
namespace {

using geometry::Faces;
using geometry::Vertices;
// OpenMesh kernel with double-precision points (OpenMesh's default is float).
struct MeshTraits : OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
};
using Mesh = OpenMesh::TriMesh_ArrayKernelT<MeshTraits>;
using Weights = std::vector<std::pair<int, double>>;  // sparse combination of input vertices

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

// True if the image segment qa-qb meets the level set at distance `level`
// from the base curve (the stroke boundary for level = w/2, the base curve
// for 0). da, db: distances of its ends, +infinity beyond cutoff, which must
// be at least level + |qb - qa|. The distance r to the curve is 1-Lipschitz,
// so from a point with |r - level| = s the segment cannot meet the level set
// within s: march by that much (sphere tracing), and report a meeting once
// within a quarter pixel of it.
bool overlaps_level(const Eigen::Vector2d& qa, const Eigen::Vector2d& qb, double da, double db, double level,
                    double cutoff, const detail::CurveDistance& distance) {
  const double len = (qb - qa).norm();
  if (!std::isfinite(len)) return false;
  // Every point is within len/2 of an end: both ends far means all far.
  if (std::isinf(da) && std::isinf(db)) return false;
  if ((da - level) * (db - level) <= 0.0) return true;
  if (len <= 0.0) return false;
  constexpr double kTolerance = 0.25;
  const Eigen::Vector2d dir = (qb - qa) / len;
  double t = 0.0, r = std::isinf(da) ? cutoff : da;
  for (int step = 0; step < 4096; ++step) {
    const double gap = std::abs(r - level);
    if (gap <= kTolerance) return true;
    t += gap;
    if (t >= len) return false;
    r = distance(qa + t * dir, cutoff);
    if (std::isinf(r)) r = cutoff;
  }
  return false;
}

// overlaps_level for the stroke boundary, computing the end distances.
bool overlaps_boundary(const Eigen::Vector2d& qa, const Eigen::Vector2d& qb, double half,
                       const detail::CurveDistance& distance) {
  const double cutoff = half + (qb - qa).norm();
  return overlaps_level(qa, qb, distance(qa, cutoff), distance(qb, cutoff), half, cutoff, distance);
}

double median(std::vector<double> x) {
  if (x.empty()) return 0.0;
  const auto mid = x.begin() + static_cast<std::ptrdiff_t>(x.size() / 2);
  std::nth_element(x.begin(), mid, x.end());
  return *mid;
}

}  // namespace

BoundaryEdges boundary_edge_pixels(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F,
                                   const geometry::MeshTopology& topology, const Camera& camera,
                                   const Eigen::Ref<const Curve2>& curve, double width,
                                   const std::vector<bool>& allowed) {
  topology.require_size(V.rows(), F.rows(), "boundary_edge_pixels");
  if (!allowed.empty() && static_cast<Eigen::Index>(allowed.size()) != V.rows()) {
    throw std::invalid_argument("boundary_edge_pixels: allowed must have #V entries or none");
  }
  const detail::CurveDistance distance(curve, std::max(4.0, width / 4.0));
  const Eigen::Index n = V.rows();
  std::vector<Eigen::Vector2d> q(static_cast<std::size_t>(n));
  std::vector<char> in_front(static_cast<std::size_t>(n));
  for (Eigen::Index v = 0; v < n; ++v) {
    const Eigen::Vector3d x = V.row(v).transpose();
    in_front[v] = camera.projection == Projection::kOrthographic || camera.depth(x) > 0.0;
    q[v] = camera.project(x);
  }
  // Faces with a mesh-boundary edge are left out (refinement does not
  // split them, see refinement.h).
  const Faces& adjacency = topology.face_adjacency();
  std::vector<double> lengths;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const int a = F(f, 0), b = F(f, 1), c = F(f, 2);
    if (!in_front[a] || !in_front[b] || !in_front[c]) continue;
    if (!allowed.empty() && !allowed[a] && !allowed[b] && !allowed[c]) continue;
    if (!(cross2(q[b] - q[a], q[c] - q[a]) > 0.0)) continue;
    if (adjacency(f, 0) < 0 || adjacency(f, 1) < 0 || adjacency(f, 2) < 0) continue;
    for (int k = 0; k < 3; ++k) {
      const int u = F(f, k), w = F(f, (k + 1) % 3);
      // Each interior edge once: from the face where it runs u -> w, u < w.
      if (u > w) continue;
      if (overlaps_boundary(q[u], q[w], width / 2.0, distance)) {
        lengths.push_back((q[w] - q[u]).norm());
      }
    }
  }
  BoundaryEdges out;
  out.count = static_cast<int>(lengths.size());
  if (!lengths.empty()) out.max = *std::max_element(lengths.begin(), lengths.end());
  out.median = median(std::move(lengths));
  return out;
}

Refinement refine_under_stroke(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F,
                               const geometry::MeshTopology& topology, const Camera& camera,
                               const Eigen::Ref<const Curve2>& curve, double width,
                               const RefinementOptions& options, const std::vector<bool>& allowed,
                               const std::vector<int>& face_labels,
                               const Eigen::Ref<const Eigen::Matrix<int, Eigen::Dynamic, 2, Eigen::RowMajor>>&
                                   locked_edges) {
  const int n0 = static_cast<int>(V.rows());
  const int f0 = static_cast<int>(F.rows());
  if (!allowed.empty() && static_cast<int>(allowed.size()) != n0) {
    throw std::invalid_argument("refine_under_stroke: allowed must have #V = " + std::to_string(n0) +
                                " entries or none, got " + std::to_string(allowed.size()));
  }
  if (!face_labels.empty() && static_cast<int>(face_labels.size()) != f0) {
    throw std::invalid_argument("refine_under_stroke: face_labels must have #F = " + std::to_string(f0) +
                                " entries or none, got " + std::to_string(face_labels.size()));
  }
  if (!(options.max_edge_pixels > 0.0)) {
    throw std::invalid_argument("refine_under_stroke: max_edge_pixels must be > 0");
  }
  geometry::validate_face_indices(V, F);
  topology.require_size(V.rows(), F.rows(), "refine_under_stroke");
  // Per input edge. A flip never makes an edge between two input vertices
  // (sqrt(3) flips join two new centroids), so every such edge met below is
  // an input edge.
  std::vector<char> locked(static_cast<std::size_t>(topology.num_edges()), 0);
  for (Eigen::Index i = 0; i < locked_edges.rows(); ++i) {
    if (locked_edges(i, 0) < 0 || locked_edges(i, 0) >= n0 || locked_edges(i, 1) < 0 || locked_edges(i, 1) >= n0) {
      throw std::invalid_argument("refine_under_stroke: locked_edges holds a vertex index out of range");
    }
    const int e = topology.edge(locked_edges(i, 0), locked_edges(i, 1));
    if (e >= 0) locked[static_cast<std::size_t>(e)] = 1;
  }
  const auto is_locked = [&](int a, int b) {
    const int e = topology.edge(a, b);
    return e >= 0 && locked[static_cast<std::size_t>(e)];
  };

  const detail::CurveDistance distance(curve, std::max(4.0, width / 4.0));
  const double half = width / 2.0;

  // Faces that can reach the stroke: some vertex within half + (longest
  // edge) of the base curve. Only they are examined (split children inherit
  // the flag), and only a submesh around them is given to OpenMesh.
  std::vector<Eigen::Vector2d> q0(static_cast<std::size_t>(n0));
  std::vector<char> front0(static_cast<std::size_t>(n0));
  for (int v = 0; v < n0; ++v) {
    const Eigen::Vector3d x = V.row(v).transpose();
    front0[v] = camera.projection == Projection::kOrthographic || camera.depth(x) > 0.0;
    q0[v] = camera.project(x);
  }
  // Each vertex's distance is asked once, up to half + its longest image
  // edge: the largest cutoff any of its faces needs below.
  std::vector<double> face_len(static_cast<std::size_t>(f0)), vertex_len(static_cast<std::size_t>(n0), 0.0);
  for (int f = 0; f < f0; ++f) {
    const int a = F(f, 0), b = F(f, 1), c = F(f, 2);
    face_len[f] = std::max({(q0[a] - q0[b]).norm(), (q0[b] - q0[c]).norm(), (q0[c] - q0[a]).norm()});
    for (const int u : {a, b, c}) vertex_len[u] = std::max(vertex_len[u], face_len[f]);
  }
  std::vector<double> dist0(static_cast<std::size_t>(n0), std::numeric_limits<double>::infinity());
  for (int v = 0; v < n0; ++v) {
    if (front0[v]) dist0[v] = distance(q0[v], half + vertex_len[v]);
  }
  double cutoff = half;  // covers every edge examined: refinement only shortens edges
  std::vector<char> near0(static_cast<std::size_t>(f0), 0);
  for (int f = 0; f < f0; ++f) {
    const double len = face_len[f];
    bool reach = false;
    for (int k = 0; k < 3; ++k) reach = reach || dist0[F(f, k)] <= half + len;
    near0[f] = reach;
    if (reach && std::isfinite(len)) cutoff = std::max(cutoff, half + len);
  }
  // The submesh: near faces and two rings of faces around them, so that
  // near faces keep their neighbours (faces on the submesh border are not
  // refined, like faces on the mesh boundary).
  std::vector<int> region;  // global face of each local face
  {
    std::vector<char> in(static_cast<std::size_t>(f0), 0);
    for (int f = 0; f < f0; ++f) in[f] = near0[f];
    for (int ring = 0; ring < 2; ++ring) {
      std::vector<char> grow = in;
      for (int f = 0; f < f0; ++f) {
        if (!in[f]) continue;
        for (int k = 0; k < 3; ++k) {
          for (const int g : topology.vertex_faces(F(f, k))) grow[g] = 1;
        }
      }
      in.swap(grow);
    }
    for (int f = 0; f < f0; ++f) {
      if (in[f]) region.push_back(f);
    }
  }

  Mesh mesh;
  std::vector<int> global_of_local;  // input vertex of each original local vertex
  std::vector<int> local_of_global(static_cast<std::size_t>(n0), -1);
  const auto build = [&](const std::vector<int>& faces) {
    mesh.clear();
    global_of_local.clear();
    std::fill(local_of_global.begin(), local_of_global.end(), -1);
    for (int f : faces) {
      OpenMesh::VertexHandle h[3];
      for (int k = 0; k < 3; ++k) {
        const int g = F(f, k);
        if (local_of_global[g] < 0) {
          local_of_global[g] = static_cast<int>(global_of_local.size());
          global_of_local.push_back(g);
          mesh.add_vertex(Mesh::Point(V(g, 0), V(g, 1), V(g, 2)));
        }
        h[k] = OpenMesh::VertexHandle(local_of_global[g]);
      }
      if (!mesh.add_face(h[0], h[1], h[2]).is_valid()) return false;
    }
    return true;
  };
  // OpenMesh may refuse a submesh whose border passes a vertex twice; the
  // whole mesh always works (it is manifold).
  if (!build(region)) {
    region.resize(static_cast<std::size_t>(f0));
    for (int f = 0; f < f0; ++f) region[f] = f;
    if (!build(region)) throw std::invalid_argument("refine_under_stroke: (V, F) is not a manifold mesh");
  }
  const int nl0 = static_cast<int>(global_of_local.size());
  const int fl0 = static_cast<int>(region.size());
  const auto global_vertex = [&](int local) { return local < nl0 ? global_of_local[local] : n0 + (local - nl0); };

  OpenMesh::FPropHandleT<int> parent, label, born;
  OpenMesh::FPropHandleT<char> near;
  mesh.add_property(parent);
  mesh.add_property(label);
  mesh.add_property(born);
  mesh.add_property(near);
  // An old edge of a split face that could not be flipped because its other
  // face was not split: splitting the same side again would thin its
  // triangles, so marking a face marks the face across its pending edges.
  OpenMesh::EPropHandleT<char> pending;
  mesh.add_property(pending);
  for (auto eh : mesh.edges()) mesh.property(pending, eh) = 0;
  for (int r = 0; r < fl0; ++r) {
    const OpenMesh::FaceHandle fh(r);
    const int f = region[r];
    mesh.property(parent, fh) = f;
    mesh.property(label, fh) = face_labels.empty() ? 0 : face_labels[f];
    mesh.property(born, fh) = -1;
    mesh.property(near, fh) = near0[f];
  }

  // Per local vertex: weights over input vertices, un-lifted position.
  std::vector<Weights> weights(static_cast<std::size_t>(nl0));
  std::vector<Eigen::Vector3d> linear(static_cast<std::size_t>(nl0));
  for (int v = 0; v < nl0; ++v) {
    weights[v] = {{global_of_local[v], 1.0}};
    linear[v] = V.row(global_of_local[v]).transpose();
  }
  std::vector<Eigen::Vector2d> q;
  std::vector<char> in_front, may;
  const auto point = [&](OpenMesh::VertexHandle vh) {
    const auto& p = mesh.point(vh);
    return Eigen::Vector3d(p[0], p[1], p[2]);
  };
  const auto update_vertex = [&](int v) {
    const Eigen::Vector3d x = point(OpenMesh::VertexHandle(v));
    if (static_cast<int>(q.size()) <= v) {
      q.resize(v + 1);
      in_front.resize(v + 1);
      may.resize(v + 1);
    }
    in_front[v] = camera.projection == Projection::kOrthographic || camera.depth(x) > 0.0;
    q[v] = camera.project(x);
  };
  for (int v = 0; v < nl0; ++v) {
    update_vertex(v);
    may[v] = allowed.empty() || allowed[global_of_local[v]];
  }
  const auto vertex_normal = [&](OpenMesh::VertexHandle vh) {
    Eigen::Vector3d n = Eigen::Vector3d::Zero();
    for (auto fh : mesh.vf_range(vh)) {
      Eigen::Vector3d c[3];
      int k = 0;
      for (auto u : mesh.fv_range(fh)) c[k++] = point(u);
      n += (c[1] - c[0]).cross(c[2] - c[0]);
    }
    return n.norm() > 0.0 ? Eigen::Vector3d(n.normalized()) : n;
  };
  // Longest overlapped interior edge of a face (0 if none), and whether the
  // face may be refined at all.
  // Distances of vertices to the curve, +infinity beyond `cutoff`.
  std::vector<double> vdist;
  const auto vertex_distance = [&](int v) {
    if (static_cast<int>(vdist.size()) <= v) vdist.resize(v + 1, -1.0);
    if (vdist[v] < 0.0) vdist[v] = in_front[v] ? distance(q[v], cutoff) : std::numeric_limits<double>::infinity();
    return vdist[v];
  };
  const auto face_excess = [&](OpenMesh::FaceHandle fh, double* longest, double* longest_base = nullptr) {
    int c[3];
    int k = 0;
    for (auto u : mesh.fv_range(fh)) c[k++] = u.idx();
    *longest = 0.0;
    if (longest_base) *longest_base = 0.0;
    if (!in_front[c[0]] || !in_front[c[1]] || !in_front[c[2]]) return false;
    if (!may[c[0]] && !may[c[1]] && !may[c[2]]) return false;
    if (!(cross2(q[c[1]] - q[c[0]], q[c[2]] - q[c[0]]) > 0.0)) return false;
    for (auto heh : mesh.fh_range(fh)) {
      if (mesh.is_boundary(mesh.edge_handle(heh))) return false;
    }
    for (auto heh : mesh.fh_range(fh)) {
      const int u = mesh.from_vertex_handle(heh).idx(), w = mesh.to_vertex_handle(heh).idx();
      const double len = (q[w] - q[u]).norm();
      const double du = vertex_distance(u), dw = vertex_distance(w);
      if (len > *longest && overlaps_level(q[u], q[w], du, dw, half, cutoff, distance)) *longest = len;
      // Edges crossed by the base curve (its distance 0 level set).
      if (longest_base && len > *longest_base && overlaps_level(q[u], q[w], du, dw, 0.0, cutoff, distance)) {
        *longest_base = len;
      }
    }
    return true;
  };

  Refinement out;
  int rounds = 0;
  for (; rounds <= options.max_rounds; ++rounds) {
    std::vector<OpenMesh::FaceHandle> marked;
    std::vector<double> longest_per_face;
    for (auto fh : mesh.faces()) {
      if (!mesh.property(near, fh)) continue;
      double longest = 0.0, longest_base = 0.0;
      const bool base = options.base_curve_edge_pixels > 0.0;
      if (!face_excess(fh, &longest, base ? &longest_base : nullptr)) continue;
      if (longest > 0.0) longest_per_face.push_back(longest);
      if (longest > options.max_edge_pixels || (base && longest_base > options.base_curve_edge_pixels)) {
        marked.push_back(fh);
      }
    }
    const double longest_all =
        longest_per_face.empty() ? 0.0 : *std::max_element(longest_per_face.begin(), longest_per_face.end());
    if (rounds == 0) out.max_edge_pixels_before = longest_all;
    out.max_edge_pixels_after = longest_all;
    out.median_edge_pixels_after = median(std::move(longest_per_face));
    if (marked.empty() || rounds == options.max_rounds) break;
    // Closure over pending edges (the adaptive rule that keeps neighbouring
    // refinement levels within one of each other).
    // A face whose pending edge borders a face that may not be split
    // (mesh boundary, back-facing, outside `allowed`) is left alone.
    std::vector<char> is_marked(mesh.n_faces(), 0);
    for (auto fh : marked) is_marked[fh.idx()] = 1;
    std::vector<char> blocked(mesh.n_faces(), 0);
    for (std::size_t i = 0; i < marked.size(); ++i) {
      for (auto heh : mesh.fh_range(marked[i])) {
        if (!mesh.property(pending, mesh.edge_handle(heh))) continue;
        const auto other = mesh.opposite_face_handle(heh);
        if (!other.is_valid()) continue;
        double ignored = 0.0;
        if (!face_excess(other, &ignored)) {
          blocked[marked[i].idx()] = 1;
        } else if (!is_marked[other.idx()]) {
          is_marked[other.idx()] = 1;
          marked.push_back(other);
        }
      }
    }
    // Blocking propagates: a face must not split if a face it needs is blocked.
    for (bool changed = true; changed;) {
      changed = false;
      for (auto fh : marked) {
        if (blocked[fh.idx()]) continue;
        for (auto heh : mesh.fh_range(fh)) {
          if (!mesh.property(pending, mesh.edge_handle(heh))) continue;
          const auto other = mesh.opposite_face_handle(heh);
          if (other.is_valid() && blocked[other.idx()]) {
            blocked[fh.idx()] = 1;
            changed = true;
            break;
          }
        }
      }
    }
    marked.erase(std::remove_if(marked.begin(), marked.end(), [&](auto fh) { return blocked[fh.idx()] != 0; }),
                 marked.end());
    if (marked.empty()) break;
    if (static_cast<int>(mesh.n_vertices()) + static_cast<int>(marked.size()) - nl0 > options.max_new_vertices) break;

    // Old edges of the marked faces, candidates for the flip.
    std::vector<OpenMesh::EdgeHandle> old_edges;
    for (auto fh : marked) {
      for (auto eh : mesh.fe_range(fh)) old_edges.push_back(eh);
    }
    std::sort(old_edges.begin(), old_edges.end());
    old_edges.erase(std::unique(old_edges.begin(), old_edges.end()), old_edges.end());

    for (auto fh : marked) {
      OpenMesh::VertexHandle c[3];
      int k = 0;
      for (auto u : mesh.fv_range(fh)) c[k++] = u;
      Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
      Eigen::Vector3d lifted = Eigen::Vector3d::Zero();
      Eigen::Vector3d lin = Eigen::Vector3d::Zero();
      Weights w;
      for (int j = 0; j < 3; ++j) centroid += point(c[j]) / 3.0;
      for (int j = 0; j < 3; ++j) {
        const Eigen::Vector3d p = point(c[j]);
        const Eigen::Vector3d nj = vertex_normal(c[j]);
        lifted += (centroid - (centroid - p).dot(nj) * nj) / 3.0;
        lin += linear[c[j].idx()] / 3.0;
        for (const auto& [u, wu] : weights[c[j].idx()]) w.emplace_back(u, wu / 3.0);
      }
      std::sort(w.begin(), w.end());
      Weights merged;
      for (const auto& e : w) {
        if (!merged.empty() && merged.back().first == e.first) {
          merged.back().second += e.second;
        } else {
          merged.push_back(e);
        }
      }
      const Eigen::Vector3d p = (1.0 - options.phong_lift) * centroid + options.phong_lift * lifted;
      mesh.property(born, fh) = rounds;
      const auto vh = mesh.add_vertex(Mesh::Point(p.x(), p.y(), p.z()));
      mesh.split_copy(fh, vh);
      weights.push_back(std::move(merged));
      linear.push_back(lin);
      update_vertex(vh.idx());
      may[vh.idx()] = 1;
    }
    for (auto eh : old_edges) {
      if (mesh.is_boundary(eh)) continue;
      const auto h0 = mesh.halfedge_handle(eh, 0), h1 = mesh.halfedge_handle(eh, 1);
      const auto fa = mesh.face_handle(h0), fb = mesh.face_handle(h1);
      const int a = global_vertex(mesh.from_vertex_handle(h0).idx());
      const int b = global_vertex(mesh.to_vertex_handle(h0).idx());
      const bool flip = mesh.property(born, fa) == rounds && mesh.property(born, fb) == rounds &&
                        mesh.property(label, fa) == mesh.property(label, fb) &&
                        !(a < n0 && b < n0 && is_locked(a, b)) && mesh.is_flip_ok(eh);
      if (flip) mesh.flip(eh);
      mesh.property(pending, eh) = !flip;
    }
  }
  out.rounds = rounds;

  // Back to input indexing: input vertices keep their rows, new vertices
  // follow; faces outside the submesh keep their rows, each submesh face
  // keeps the row of its input face (for the child that kept its handle)
  // and the other children follow.
  const int added_v = static_cast<int>(mesh.n_vertices()) - nl0;
  const int added_f = static_cast<int>(mesh.n_faces()) - fl0;
  const int n = n0 + added_v;
  const int m = f0 + added_f;
  out.V.resize(n, 3);
  out.V.topRows(n0) = V;  // bit for bit
  for (int v = nl0; v < nl0 + added_v; ++v) out.V.row(n0 + v - nl0) = point(OpenMesh::VertexHandle(v)).transpose();
  out.F.resize(m, 3);
  out.F.topRows(f0) = F;
  out.face_parent.resize(m);
  for (int f = 0; f < f0; ++f) out.face_parent[f] = f;
  out.corner_barycentric.resize(3 * m, 3);
  for (int f = 0; f < f0; ++f) out.corner_barycentric.middleRows<3>(3 * f).setIdentity();
  for (int r = 0; r < fl0 + added_f; ++r) {
    const OpenMesh::FaceHandle fh(r);
    const int row = r < fl0 ? region[r] : f0 + (r - fl0);
    int k = 0;
    int local[3];
    for (auto u : mesh.fv_range(fh)) {
      local[k] = u.idx();
      out.F(row, k) = global_vertex(u.idx());
      ++k;
    }
    const int pf = mesh.property(parent, fh);
    out.face_parent[row] = pf;
    const Eigen::Vector3d A = V.row(F(pf, 0)).transpose(), B = V.row(F(pf, 1)).transpose(),
                          C = V.row(F(pf, 2)).transpose();
    for (int j = 0; j < 3; ++j) {
      const int v = local[j];
      Eigen::Vector3d bary = Eigen::Vector3d::Zero();
      bool exact = true;
      for (const auto& [u, wu] : weights[v]) {
        int slot = -1;
        for (int s = 0; s < 3; ++s) {
          if (F(pf, s) == u) slot = s;
        }
        if (slot < 0) {
          exact = false;
          break;
        }
        bary[slot] += wu;
      }
      if (!exact) {
        // Least-squares barycentrics of the un-lifted position in pf's plane.
        Eigen::Matrix<double, 3, 2> E;
        E.col(0) = B - A;
        E.col(1) = C - A;
        const Eigen::Vector2d st = (E.transpose() * E).ldlt().solve(E.transpose() * (linear[v] - A));
        bary = Eigen::Vector3d(1.0 - st.sum(), st.x(), st.y());
      }
      out.corner_barycentric.row(3 * row + j) = bary.transpose();
    }
  }
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(static_cast<std::size_t>(n0) + static_cast<std::size_t>(added_v) * 6);
  for (int v = 0; v < n0; ++v) t.emplace_back(v, v, 1.0);
  for (int v = nl0; v < nl0 + added_v; ++v) {
    for (const auto& [u, wu] : weights[v]) t.emplace_back(n0 + v - nl0, u, wu);
  }
  out.prolongation.resize(n, n0);
  out.prolongation.setFromTriplets(t.begin(), t.end());
  return out;
}

}  // namespace depict::shading
