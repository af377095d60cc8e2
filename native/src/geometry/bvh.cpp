#include "depict/geometry/bvh.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include <Eigen/Geometry>

#include "depict/geometry/triangle_mesh.h"

namespace depict::geometry {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kEps = std::numeric_limits<double>::epsilon();

// Forward error bound factor: a signed volume d . (B x C) of already rounded
// differences B = b - o, C = c - o is off by at most about 7 eps times the
// same expression with absolute values (2 for the differences, 2 for the
// cross product, 3 for the dot product). Twice that, to stay conservative.
constexpr double kVolumeErrorFactor = 16.0 * kEps;

// Slab entry and exit distances are moved outwards by this relative amount
// so that a box touched exactly at an edge or corner is not missed through
// rounding (the two operations per slab each round by at most eps/2).
constexpr double kSlabPadding = 4.0 * kEps;

// Closest-point queries prune a box only if its squared distance exceeds
// the best squared distance by more than the rounding of both.
constexpr double kDistancePadding = 1.0 + 16.0 * kEps;

// Binned surface-area-heuristic build.
constexpr int kBins = 32;
constexpr double kTraversalCost = 1.0;  // relative to one triangle test

struct Box {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(kInf);
  Eigen::Vector3d hi = Eigen::Vector3d::Constant(-kInf);

  void extend(const Eigen::Vector3d& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  void extend(const Box& b) {
    lo = lo.cwiseMin(b.lo);
    hi = hi.cwiseMax(b.hi);
  }
  double half_area() const {
    if (!(lo.array() <= hi.array()).all()) return 0.0;
    const Eigen::Vector3d e = hi - lo;
    return e.x() * e.y() + e.y() * e.z() + e.z() * e.x();
  }
};

double signed_volume(const Eigen::Vector3d& d, const Eigen::Vector3d& B, const Eigen::Vector3d& C) {
  return d.dot(B.cross(C));
}

// |d| . (|B| x |C|) with the cross product's minus signs turned to plus:
// the magnitude against which signed_volume's rounding error is measured.
double volume_magnitude(const Eigen::Vector3d& d, const Eigen::Vector3d& B, const Eigen::Vector3d& C) {
  const Eigen::Vector3d ad = d.cwiseAbs(), aB = B.cwiseAbs(), aC = C.cwiseAbs();
  return ad.x() * (aB.y() * aC.z() + aB.z() * aC.y()) + ad.y() * (aB.z() * aC.x() + aB.x() * aC.z()) +
         ad.z() * (aB.x() * aC.y() + aB.y() * aC.x());
}

// Per-ray constants of the slab test.
struct Ray {
  Eigen::Vector3d origin;
  Eigen::Vector3d direction;
  Eigen::Vector3d inv_direction;
  std::array<int, 3> negative;  // 1 if the direction component is negative

  Ray(const Eigen::Vector3d& o, const Eigen::Vector3d& d) : origin(o) {
    // Adding +0.0 turns -0.0 into +0.0, so a zero component always has
    // inverse +inf and the NaN handling in entry_exit() applies.
    direction = d.array() + 0.0;
    for (int k = 0; k < 3; ++k) {
      inv_direction[k] = 1.0 / direction[k];
      negative[k] = direction[k] < 0.0 ? 1 : 0;
    }
  }
};

// Slab test. For a zero direction component, (bound - origin) * inf is NaN
// when the origin lies on that bound; the comparisons below are false for
// NaN, which keeps the running interval, i.e. treats the ray as inside that
// slab, which it is.
bool entry_exit(const Ray& ray, const double* lo, const double* hi, double t_lo, double t_hi,
                double& entry) {
  double near = t_lo, far = t_hi;
  for (int k = 0; k < 3; ++k) {
    const double first = ray.negative[k] ? hi[k] : lo[k];
    const double second = ray.negative[k] ? lo[k] : hi[k];
    double t0 = (first - ray.origin[k]) * ray.inv_direction[k];
    double t1 = (second - ray.origin[k]) * ray.inv_direction[k];
    // Scaling (not adding) keeps infinities infinite and NaN NaN.
    t0 *= t0 >= 0.0 ? 1.0 - kSlabPadding : 1.0 + kSlabPadding;
    t1 *= t1 >= 0.0 ? 1.0 + kSlabPadding : 1.0 - kSlabPadding;
    near = t0 > near ? t0 : near;
    far = t1 < far ? t1 : far;
  }
  entry = near;
  return near <= far;
}

double box_distance_squared(const Eigen::Vector3d& p, const double* lo, const double* hi) {
  double d2 = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double below = lo[k] - p[k], above = p[k] - hi[k];
    const double gap = std::max({below, above, 0.0});
    d2 += gap * gap;
  }
  return d2;
}

// Depth-first traversal stack: inline for usual depths, heap beyond.
struct StackEntry {
  int node;
  double key;  // entry distance (rays) or squared box distance (points)
};

class TraversalStack {
 public:
  explicit TraversalStack(int depth) {
    if (depth > static_cast<int>(inline_.size())) heap_.resize(static_cast<std::size_t>(depth));
    data_ = heap_.empty() ? inline_.data() : heap_.data();
  }
  bool empty() const { return size_ == 0; }
  void push(int node, double key) { data_[size_++] = {node, key}; }
  StackEntry pop() { return data_[--size_]; }

 private:
  std::array<StackEntry, 64> inline_;
  std::vector<StackEntry> heap_;
  StackEntry* data_;
  std::size_t size_ = 0;
};

// MeshError naming the first non-finite vertex; the scan itself is the
// cheap allFinite() so that refit() pays no more than before.
void check_finite(const Eigen::Ref<const Vertices>& V) {
  if (!V.allFinite()) validate_finite_vertices(V);
}

// Closest point of segment [a, b] to p, as parameter s along it.
double segment_parameter(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  if (!(len2 > 0.0)) return 0.0;
  return std::clamp((p - a).dot(ab) / len2, 0.0, 1.0);
}

}  // namespace

std::optional<RayHit> intersect_triangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                         const Eigen::Vector3d& c, const Eigen::Vector3d& origin,
                                         const Eigen::Vector3d& direction, double t_min, double t_max) {
  const Eigen::Vector3d A = a - origin, B = b - origin, C = c - origin;
  // w_i is six times the signed volume of the tetrahedron spanned by the ray
  // and the edge opposite corner i; normalised, they are the barycentric
  // coordinates of the ray's intersection with the plane (Möller–Trumbore's
  // Cramer's-rule solve, expressed relative to the origin).
  double w0 = signed_volume(direction, B, C);
  double w1 = signed_volume(direction, C, A);
  double w2 = signed_volume(direction, A, B);
  const double sum = w0 + w1 + w2;  // = direction . ((b - a) x (c - a))
  if (sum == 0.0 || !std::isfinite(sum)) return std::nullopt;
  const double sign = sum > 0.0 ? 1.0 : -1.0;

  // Accept each volume down to minus its rounding error bound, computed only
  // when the volume is negative (the rare case near an edge, or a miss).
  const auto outside = [&](double w, const Eigen::Vector3d& P, const Eigen::Vector3d& Q) {
    return sign * w < 0.0 && sign * w < -kVolumeErrorFactor * volume_magnitude(direction, P, Q);
  };
  if (outside(w0, B, C) || outside(w1, C, A) || outside(w2, A, B)) return std::nullopt;

  const Eigen::Vector3d normal = (b - a).cross(c - a);
  const double t = A.dot(normal) / direction.dot(normal);
  if (!(t >= t_min && t <= t_max)) return std::nullopt;  // also rejects NaN

  w0 = std::max(sign * w0, 0.0);
  w1 = std::max(sign * w1, 0.0);
  w2 = std::max(sign * w2, 0.0);
  const double total = w0 + w1 + w2;
  if (!(total > 0.0)) return std::nullopt;
  RayHit hit;
  hit.barycentric = Eigen::Vector3d(w0, w1, w2) / total;
  hit.t = t;
  return hit;
}

ClosestPoint closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                       const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  ClosestPoint best;
  best.distance = kInf;
  const auto consider = [&](const Eigen::Vector3d& w) {
    const Eigen::Vector3d q = w[0] * a + w[1] * b + w[2] * c;
    const double dist = (q - p).norm();
    if (dist < best.distance) {
      best.barycentric = w;
      best.point = q;
      best.distance = dist;
    }
  };

  // Interior: project p onto the plane; with n = ab x ac, the coordinates
  // of p - a along ab and ac are ((p - a) x ac) . n / |n|^2 and
  // (ab x (p - a)) . n / |n|^2.
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const Eigen::Vector3d n = ab.cross(ac);
  const double n2 = n.squaredNorm();
  // Degenerate when |n|^2 is lost in the rounding of its own computation.
  if (n2 > 64.0 * kEps * ab.squaredNorm() * ac.squaredNorm()) {
    const double v = ap.cross(ac).dot(n) / n2;
    const double w = ab.cross(ap).dot(n) / n2;
    if (v >= 0.0 && w >= 0.0 && v + w <= 1.0) {
      consider(Eigen::Vector3d(1.0 - v - w, v, w));
      return best;
    }
  }
  // Otherwise the nearest point is on the boundary.
  const double s_ab = segment_parameter(p, a, b);
  const double s_bc = segment_parameter(p, b, c);
  const double s_ca = segment_parameter(p, c, a);
  consider(Eigen::Vector3d(1.0 - s_ab, s_ab, 0.0));
  consider(Eigen::Vector3d(0.0, 1.0 - s_bc, s_bc));
  consider(Eigen::Vector3d(s_ca, 0.0, 1.0 - s_ca));
  return best;
}

struct TriangleBvh::BuildItem {
  Box box;
  Eigen::Vector3d centroid;
  int face;
};

TriangleBvh::TriangleBvh(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F) {
  check_finite(V);
  if (V.rows() > std::numeric_limits<int>::max() || F.rows() >= std::numeric_limits<std::int32_t>::max())
    throw std::invalid_argument("TriangleBvh: mesh too large for 32-bit indices");
  num_vertices_ = static_cast<int>(V.rows());
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      if (F(f, k) < 0 || F(f, k) >= num_vertices_)
        throw MeshError(MeshError::Kind::kIndexOutOfRange,
                        "TriangleBvh: F(" + std::to_string(f) + ", " + std::to_string(k) + ") = " +
                            std::to_string(F(f, k)) + " is not a vertex index in [0, " +
                            std::to_string(num_vertices_) + ")");

  const auto m = static_cast<std::size_t>(F.rows());
  std::vector<BuildItem> items(m);
  for (std::size_t f = 0; f < m; ++f) {
    const auto i = static_cast<Eigen::Index>(f);
    BuildItem& item = items[f];
    item.face = static_cast<int>(f);
    for (int k = 0; k < 3; ++k) item.box.extend(V.row(F(i, k)).transpose());
    item.centroid = (V.row(F(i, 0)) + V.row(F(i, 1)) + V.row(F(i, 2))).transpose() / 3.0;
  }
  build(items);

  // Copy corners and faces into slot (leaf) order.
  face_of_slot_.resize(m);
  triangles_.resize(m);
  faces_in_slot_order_.resize(F.rows(), 3);
  for (std::size_t s = 0; s < m; ++s) {
    const int f = items[s].face;
    face_of_slot_[s] = f;
    triangles_[s] = {V.row(F(f, 0)).transpose(), V.row(F(f, 1)).transpose(), V.row(F(f, 2)).transpose()};
    faces_in_slot_order_.row(static_cast<Eigen::Index>(s)) = F.row(f);
  }
  refit_boxes();
}

namespace {

// A node's face boxes and centroids binned along all three axes.
struct CentroidBins {
  int bins = 0;  // per axis, at most kBins
  Eigen::Vector3d lo, extent, scale;
  std::array<std::array<Box, kBins>, 3> box;
  std::array<std::array<int, kBins>, 3> count;

  // Small nodes get fewer bins: the per-node cost of the sweep in
  // cheapest_split() would otherwise dominate the lower levels, where most
  // nodes are.
  void reset(const Box& centroid_bounds, int items) {
    bins = std::min(kBins, std::max(4, items));
    lo = centroid_bounds.lo;
    extent = centroid_bounds.hi - centroid_bounds.lo;
    for (int axis = 0; axis < 3; ++axis) scale[axis] = extent[axis] > 0.0 ? bins / extent[axis] : 0.0;
    for (int axis = 0; axis < 3; ++axis)
      for (int b = 0; b < bins; ++b) {
        box[static_cast<std::size_t>(axis)][static_cast<std::size_t>(b)] = Box{};
        count[static_cast<std::size_t>(axis)][static_cast<std::size_t>(b)] = 0;
      }
  }
  // Bin index of a centroid along an axis with positive extent.
  int bin_of(const Eigen::Vector3d& centroid, int axis) const {
    const auto b = static_cast<int>((centroid[axis] - lo[axis]) * scale[axis]);
    return std::clamp(b, 0, bins - 1);
  }
  template <typename Iterator>
  void add(Iterator first, Iterator last) {
    for (auto it = first; it != last; ++it)
      for (int axis = 0; axis < 3; ++axis) {
        const auto b = static_cast<std::size_t>(bin_of(it->centroid, axis));
        ++count[static_cast<std::size_t>(axis)][b];
        box[static_cast<std::size_t>(axis)][b].extend(it->box);
      }
  }
};

// The plane between bins split - 1 and split along axis; axis -1 if none
// separates the items.
struct SplitPlane {
  double cost = kInf;  // sum over both sides of half area times count
  int axis = -1;
  int split = 0;
};

// The cheapest of the 3 * (bins - 1) planes by the surface area heuristic.
SplitPlane cheapest_split(const CentroidBins& bins, int items) {
  SplitPlane best;
  for (int axis = 0; axis < 3; ++axis) {
    if (!(bins.extent[axis] > 0.0)) continue;
    const auto& boxes = bins.box[static_cast<std::size_t>(axis)];
    const auto& counts = bins.count[static_cast<std::size_t>(axis)];
    // right_cost[i]: half area times count of bins [i, kBins).
    std::array<double, kBins> right_cost;
    Box right;
    int right_count = 0;
    for (auto i = static_cast<std::size_t>(bins.bins - 1); i > 0; --i) {
      right.extend(boxes[i]);
      right_count += counts[i];
      right_cost[i] = right.half_area() * right_count;
    }
    Box left;
    int left_count = 0;
    for (std::size_t i = 1; i < static_cast<std::size_t>(bins.bins); ++i) {
      left.extend(boxes[i - 1]);
      left_count += counts[i - 1];
      if (left_count == 0 || left_count == items) continue;
      const double cost = left.half_area() * left_count + right_cost[i];
      if (cost < best.cost) best = {cost, axis, static_cast<int>(i)};
    }
  }
  return best;
}

}  // namespace

// Top-down binned SAH: each node's items are binned by centroid along all
// three axes in one pass, the cheapest of the 3 * (kBins - 1) planes is
// taken if it beats a leaf, and the items are partitioned in place, so
// items end up in slot order. Nodes are emitted depth first.
void TriangleBvh::build(std::vector<BuildItem>& items) {
  nodes_.clear();
  depth_ = 0;
  const int m = static_cast<int>(items.size());
  if (m == 0) return;
  nodes_.reserve(static_cast<std::size_t>(m));

  struct Task {
    int begin, end;
    int parent;  // inner node whose second child this is, or -1
    int level;
  };
  std::vector<Task> tasks{{0, m, -1, 1}};
  CentroidBins bins;  // reused by every node

  while (!tasks.empty()) {
    const Task task = tasks.back();
    tasks.pop_back();
    const int index = static_cast<int>(nodes_.size());
    nodes_.push_back(Node{});
    if (task.parent >= 0) nodes_[static_cast<std::size_t>(task.parent)].first_or_second_child = index;
    depth_ = std::max(depth_, task.level);

    const int count = task.end - task.begin;
    const auto make_leaf = [&] {
      Node& node = nodes_.back();
      node.first_or_second_child = task.begin;
      node.count = count;
    };
    if (count == 1) {
      make_leaf();
      continue;
    }
    const auto first = items.begin() + task.begin, last = items.begin() + task.end;
    Box bounds, centroid_bounds;
    for (auto it = first; it != last; ++it) {
      bounds.extend(it->box);
      centroid_bounds.extend(it->centroid);
    }
    bins.reset(centroid_bounds, count);
    bins.add(first, last);
    const SplitPlane best = cheapest_split(bins, count);

    int middle;
    if (best.axis >= 0) {
      // SAH: a leaf costs count triangle tests, a split one traversal step
      // plus each child's tests weighted by its share of the surface area.
      const double area = bounds.half_area();
      const double split_cost = kTraversalCost + (area > 0.0 ? best.cost / area : 0.0);
      if (split_cost >= count && count <= kMaxLeafSize) {
        make_leaf();
        continue;
      }
      middle = static_cast<int>(std::partition(first, last, [&](const BuildItem& item) {
                                  return bins.bin_of(item.centroid, best.axis) < best.split;
                                }) -
                                items.begin());
    } else {
      // All centroids coincide: no plane separates them.
      if (count <= kMaxLeafSize) {
        make_leaf();
        continue;
      }
      middle = task.begin + count / 2;
    }
    nodes_.back().count = 0;
    // The first child is popped next, so it becomes node index + 1.
    tasks.push_back({middle, task.end, index, task.level + 1});
    tasks.push_back({task.begin, middle, -1, task.level + 1});
  }
}

void TriangleBvh::refit_boxes() {
  for (std::size_t i = nodes_.size(); i-- > 0;) {
    Node& node = nodes_[i];
    Box box;
    if (node.count > 0) {
      for (int s = node.first_or_second_child; s < node.first_or_second_child + node.count; ++s) {
        const Triangle& t = triangles_[static_cast<std::size_t>(s)];
        box.extend(t.a);
        box.extend(t.b);
        box.extend(t.c);
      }
    } else {
      const Node& first = nodes_[i + 1];
      const Node& second = nodes_[static_cast<std::size_t>(node.first_or_second_child)];
      for (int k = 0; k < 3; ++k) {
        box.lo[k] = std::min(first.lo[k], second.lo[k]);
        box.hi[k] = std::max(first.hi[k], second.hi[k]);
      }
    }
    for (int k = 0; k < 3; ++k) {
      node.lo[k] = box.lo[k];
      node.hi[k] = box.hi[k];
    }
  }
}

void TriangleBvh::refit(const Eigen::Ref<const Vertices>& V) {
  if (V.rows() != num_vertices_)
    throw std::invalid_argument("TriangleBvh::refit: V has " + std::to_string(V.rows()) +
                                " rows, the tree was built for " + std::to_string(num_vertices_) + " vertices");
  check_finite(V);
  for (std::size_t s = 0; s < triangles_.size(); ++s) {
    const auto i = static_cast<Eigen::Index>(s);
    Triangle& t = triangles_[s];
    t.a = V.row(faces_in_slot_order_(i, 0)).transpose();
    t.b = V.row(faces_in_slot_order_(i, 1)).transpose();
    t.c = V.row(faces_in_slot_order_(i, 2)).transpose();
  }
  refit_boxes();
}

std::optional<RayHit> TriangleBvh::intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                                             double t_min, double t_max) const {
  if (nodes_.empty() || !(t_min <= t_max) || !origin.allFinite() || !direction.allFinite() ||
      direction.isZero(0.0))
    return std::nullopt;
  const Ray ray(origin, direction);
  std::optional<RayHit> best;
  double best_t = t_max;

  const auto visit_leaf = [&](const Node& node) {
    for (int s = node.first_or_second_child; s < node.first_or_second_child + node.count; ++s) {
      const Triangle& tri = triangles_[static_cast<std::size_t>(s)];
      auto hit = intersect_triangle(tri.a, tri.b, tri.c, ray.origin, ray.direction, t_min, best_t);
      if (!hit) continue;
      const int face = face_of_slot_[static_cast<std::size_t>(s)];
      if (best && hit->t == best->t && face > best->face) continue;
      hit->face = face;
      best = hit;
      best_t = hit->t;
    }
  };

  TraversalStack stack(depth_);
  double entry;
  if (!entry_exit(ray, nodes_[0].lo, nodes_[0].hi, t_min, t_max, entry)) return std::nullopt;
  stack.push(0, entry);
  while (!stack.empty()) {
    const StackEntry top = stack.pop();
    if (top.key > best_t) continue;
    int index = top.node;
    // Descend towards the nearer child, deferring the other.
    while (true) {
      const Node& node = nodes_[static_cast<std::size_t>(index)];
      if (node.count > 0) {
        visit_leaf(node);
        break;
      }
      const int first = index + 1, second = node.first_or_second_child;
      double entry_first, entry_second;
      const Node& a = nodes_[static_cast<std::size_t>(first)];
      const Node& b = nodes_[static_cast<std::size_t>(second)];
      const bool hit_first = entry_exit(ray, a.lo, a.hi, t_min, best_t, entry_first);
      const bool hit_second = entry_exit(ray, b.lo, b.hi, t_min, best_t, entry_second);
      if (hit_first && hit_second) {
        if (entry_second < entry_first) {
          stack.push(first, entry_first);
          index = second;
        } else {
          stack.push(second, entry_second);
          index = first;
        }
      } else if (hit_first) {
        index = first;
      } else if (hit_second) {
        index = second;
      } else {
        break;
      }
    }
  }
  return best;
}

RayHits TriangleBvh::intersect_many(const Eigen::Ref<const Rays>& origins, const Eigen::Ref<const Rays>& directions,
                                    double t_min, double t_max) const {
  if (origins.rows() != directions.rows())
    throw std::invalid_argument("TriangleBvh::intersect_many: " + std::to_string(origins.rows()) + " origins but " +
                                std::to_string(directions.rows()) + " directions");
  const Eigen::Index k = origins.rows();
  RayHits hits;
  hits.face = Eigen::VectorXi::Constant(k, -1);
  hits.barycentric = Rays::Zero(k, 3);
  hits.t = Eigen::VectorXd::Constant(k, kInf);
  for (Eigen::Index r = 0; r < k; ++r) {
    const auto hit = intersect(origins.row(r).transpose(), directions.row(r).transpose(), t_min, t_max);
    if (!hit) continue;
    hits.face[r] = hit->face;
    hits.barycentric.row(r) = hit->barycentric.transpose();
    hits.t[r] = hit->t;
  }
  return hits;
}

std::optional<ClosestPoint> TriangleBvh::closest_point(const Eigen::Vector3d& p, double max_distance) const {
  if (nodes_.empty() || !p.allFinite() || !(max_distance > 0.0)) return std::nullopt;
  std::optional<ClosestPoint> best;
  // Candidates compare by distance; boxes by squared distance, pruned only
  // beyond the squared best distance plus its rounding.
  double best_distance = max_distance;
  double prune_d2 = max_distance * max_distance * kDistancePadding;

  TraversalStack stack(depth_);
  const double root_d2 = box_distance_squared(p, nodes_[0].lo, nodes_[0].hi);
  if (root_d2 > prune_d2) return std::nullopt;
  stack.push(0, root_d2);
  while (!stack.empty()) {
    const StackEntry top = stack.pop();
    if (top.key > prune_d2) continue;
    int index = top.node;
    while (true) {
      const Node& node = nodes_[static_cast<std::size_t>(index)];
      if (node.count > 0) {
        for (int s = node.first_or_second_child; s < node.first_or_second_child + node.count; ++s) {
          const Triangle& tri = triangles_[static_cast<std::size_t>(s)];
          ClosestPoint candidate = closest_point_on_triangle(p, tri.a, tri.b, tri.c);
          const int face = face_of_slot_[static_cast<std::size_t>(s)];
          const bool better = candidate.distance < best_distance ||
                              (best && candidate.distance == best_distance && face < best->face);
          if (!better) continue;
          candidate.face = face;
          best = candidate;
          best_distance = candidate.distance;
          prune_d2 = best_distance * best_distance * kDistancePadding;
        }
        break;
      }
      const int first = index + 1, second = node.first_or_second_child;
      const Node& a = nodes_[static_cast<std::size_t>(first)];
      const Node& b = nodes_[static_cast<std::size_t>(second)];
      const double d_first = box_distance_squared(p, a.lo, a.hi);
      const double d_second = box_distance_squared(p, b.lo, b.hi);
      const bool near_first = d_first <= prune_d2, near_second = d_second <= prune_d2;
      if (near_first && near_second) {
        if (d_second < d_first) {
          stack.push(first, d_first);
          index = second;
        } else {
          stack.push(second, d_second);
          index = first;
        }
      } else if (near_first) {
        index = first;
      } else if (near_second) {
        index = second;
      } else {
        break;
      }
    }
  }
  return best;
}

}  // namespace depict::geometry
