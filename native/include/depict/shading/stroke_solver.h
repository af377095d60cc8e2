// The surface update of a stroke (thesis ch.2 §2.6.2): minimise
//
//   E = sum_i g_i A_i |Delta x_i - Delta x0_i|^2 + w_lsq (E_tangent + E_midpoint [+ E_point])
//
// over the positions x of the region of interest (ROI), every other vertex
// fixed. Delta is the cotangent Laplacian of the undeformed mesh divided by
// the mixed Voronoi area A_i (geometry/laplacian.h), g_i = h(d(P(x0_i), C))
// the weighting of eq. 2.3, and
//
//   E_tangent  = sum_e |(x_v0 - x_v1) - e^trg|^2      (crossed edges and end edges)
//   E_midpoint = sum_e |P_e(a x_v0 + (1 - a) x_v1 - p_e)|^2
//   E_point    = sum_k |sum_j b_kj x_j - x^trg_k|^2          (highlight motion)
//
// where P_e = I - v_e v_e^T removes the component along the view direction
// v_e at p_e. For an orthographic camera this keeps P(p) fixed; for a
// perspective camera it keeps p on its view ray. Both are linear.
//
// Choices beyond the thesis, and why:
//   - The Laplacian rows of the fixed vertices next to the ROI (weight 1)
//     are included: they depend on ROI positions, and penalising them joins
//     the edited patch smoothly to the fixed surface (§2.5.2).
//   - Constraint residuals are measured in units of the mean ROI edge
//     length l, i.e. w_lsq is divided by l^2, so results do not depend on
//     the model's scale. w_lsq = 1e7 as in the thesis.
//   - A tiny Tikhonov term (1e-9 x mean diagonal) keeps the system positive
//     definite when nothing pins a translation (an ROI with no fixed
//     neighbour); it changes solutions by about that relative amount.
//
// Decoupling (§2.6.2): the unknowns are displacements in the camera frame
// (right, up, forward). With an orthographic camera every term separates by
// coordinate and the system splits into one matrix for (right, up), which
// carries E_midpoint, and one for forward, with the same sparsity pattern:
// one symbolic analysis serves both, and their numeric factorizations run
// side by side on two threads (solver/system_factorizations.h). A perspective
// camera couples the coordinates through P_e; then one 3 #ROI system is
// solved.
//
// Preview mode (StrokeSolver(SolveMode::kPreview), the live preview while
// a stroke is drawn): orthographic cameras factor only the right/up matrix
// and solve the forward coordinate with it too, so E_midpoint also keeps
// the crossing points' depth. The image depends on the normals only, which
// change very little: on a 10k-vertex ROI with the light tilted 17 degrees
// the intensities differ from the exact solve by less than 0.001 (hard
// stroke) and 0.004 (softness 0.5), for one factorization instead of two.
// Perspective cameras solve one system either way.
//
// precompute() / solve() split, as in libigl's min_quad_with_fixed: all
// matrix work depends only on the mesh, the ROI, the weights and which
// edges are constrained, so changing a stroke's value, opacity, mode or
// slope only changes right-hand sides and re-solving is two triangular
// solves. precompute() on a system whose matrix pattern equals the previous
// one skips the symbolic analysis.
#pragma once

#include <limits>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "depict/geometry/mesh_topology.h"
#include "depict/geometry/types.h"
#include "depict/shading/camera.h"
#include "depict/shading/stroke.h"
#include "depict/shading/stroke_constraints.h"
#include "depict/solver/system_factorizations.h"

namespace depict::shading {

inline constexpr double kConstraintWeight = 1e7;  // w_lsq of §2.6.2

struct RegionOptions {
  // Automatic ROI: vertices whose image projection lies within this many
  // pixels of the base curve. Infinity: no distance limit.
  double radius = 1e300;
  // Back-facing components smaller than this fraction of the front-facing
  // ROI area stay in the ROI (§2.6.2: small cavities such as nostrils).
  double back_facing_area_fraction = 0.1;
};

// The ROI of a stroke, ascending vertex indices (§2.6.2):
//   1. vertices within options.radius pixels of `curve` in the image, in
//      front of a perspective camera, and not frozen (frozen: #V booleans,
//      or empty for none);
//   2. minus the vertices of back-facing faces, except faces in connected
//      back-facing components whose area is under back_facing_area_fraction
//      of the front-facing area of step 1's faces;
//   3. plus every non-frozen vertex in `seeds` (the constrained vertices);
//   4. restricted to the vertices connected through ROI edges to a seed.
// Returns an empty vector if no seed survives. topology: MeshTopology(#V, F).
std::vector<int> region_of_interest(const Eigen::Ref<const geometry::Vertices>& V,
                                    const Eigen::Ref<const geometry::Faces>& F,
                                    const geometry::MeshTopology& topology, const Camera& camera,
                                    const Eigen::Ref<const Curve2>& curve, const std::vector<int>& seeds,
                                    const std::vector<bool>& frozen, const RegionOptions& options = {});

// Unsigned image distance from P(x0_i) to the polyline, for each vertex;
// +infinity where it exceeds cutoff or the vertex is behind a perspective
// camera.
Eigen::VectorXd image_distances(const Eigen::Ref<const geometry::Vertices>& V, const Camera& camera,
                                const Eigen::Ref<const Curve2>& curve,
                                double cutoff = std::numeric_limits<double>::infinity());

// The weights g_i of eq. 2.3 for each vertex: the smallest value of h over
// vertex i's region, sampled at the vertex and at the midpoints of its
// edges (distances interpolated linearly along the edge), and 1 - c if the
// stroke boundary r = w/2 passes through that region. Taking the minimum
// rather than h at the vertex is what gives the band of low weight a closed
// chain of vertices around the stroke on any mesh (§2.5.3: "a closed chain
// of mesh edges entirely within d of the stroke boundary"), so a hard stroke
// can crease. distances: image_distances (infinite entries count as far);
// topology: the mesh's, for the one-rings. Returns #V values in (0, 1].
Eigen::VectorXd stroke_weights(const Eigen::Ref<const Eigen::VectorXd>& distances,
                               const geometry::MeshTopology& topology, const WeightProfile& profile);

// The linear constraints of one stroke, split into structure (which
// vertices, with which coefficients: fixed at precompute) and targets
// (right-hand sides: given to solve).
struct ConstraintStructure {
  // Crossed edges: tangent constraint x_v0 - x_v1 = e^trg and midpoint
  // constraint through (a, 1 - a), anchored at p and the view direction
  // there.
  std::vector<EdgeCrossing> edges;
  std::vector<Eigen::Vector3d> view_directions;  // v_e, one per edge
  // Point constraints sum_k b_k x_{F(face, k)} = target.
  std::vector<SurfacePoint> points;
  // Tangent constraints only, x_v0 - x_v1 = target (StrokeTargets::end_edges).
  std::vector<Eigen::Vector2i> end_edges;
};

struct ConstraintTargets {
  std::vector<Eigen::Vector3d> edges;      // e^trg, one per structure edge
  std::vector<Eigen::Vector3d> points;     // x^trg, one per structure point
  std::vector<Eigen::Vector3d> end_edges;  // one per structure end edge
};

// Timing of the last precompute / solve, seconds.
struct SolverTimings {
  double build = 0.0;    // Laplacian, weights, system matrices
  double analyze = 0.0;  // symbolic factorization (0 when reused)
  double factor = 0.0;   // numeric factorization
  double solve = 0.0;    // right-hand sides and triangular solves
};

enum class SolveMode {
  kExact,    // the stroke as applied
  kPreview,  // one factorization for the ortho decoupling (see above)
};

class StrokeSolver {
 public:
  // scheme: how the systems are factored; every scheme gives the same
  // positions up to rounding (kPerSystem is the tests' reference).
  explicit StrokeSolver(SolveMode mode = SolveMode::kExact,
                        solver::FactorizationScheme scheme = solver::FactorizationScheme::kSharedAnalysis);
  ~StrokeSolver();
  StrokeSolver(StrokeSolver&&) noexcept;
  StrokeSolver& operator=(StrokeSolver&&) noexcept;

  // Builds and factors the system.
  //   V, F      the undeformed mesh (x0); copied
  //   topology  MeshTopology(#V, F), for the ring of fixed rows around the ROI
  //   camera    frame for the decoupling, and the projection kind
  //   roi       ascending vertex indices that may move (region_of_interest)
  //   weights   g: #V values in (0, 1] (only ROI and adjacent rows are read)
  //   structure constrained edges and points; vertices outside the ROI in
  //             them are constants
  // Throws StrokeError kEmptyRegion if roi is empty or no constraint
  // touches it, kSolverFailure if the factorization fails, and
  // std::invalid_argument on inconsistent sizes.
  void precompute(const Eigen::Ref<const geometry::Vertices>& V, const Eigen::Ref<const geometry::Faces>& F,
                  const geometry::MeshTopology& topology, const Camera& camera, const std::vector<int>& roi,
                  const Eigen::Ref<const Eigen::VectorXd>& weights, const ConstraintStructure& structure);

  // The new positions (#V by 3): rows outside the ROI are copied from V
  // bit for bit. Throws std::logic_error before precompute, and
  // std::invalid_argument if targets do not match the structure's sizes.
  geometry::Vertices solve(const ConstraintTargets& targets);

  bool ready() const;
  const std::vector<int>& roi() const;
  // True if the last precompute reused the previous symbolic analysis.
  bool reused_analysis() const;
  const SolverTimings& timings() const;

 private:
  struct Data;
  std::unique_ptr<Data> data_;
};

// The surface of a stroke: solver.solve(constraints) after
// solver.precompute on (V0, F). A silhouette stroke must not fold a face
// over (turn a face of the ROI by more than a right angle from its normal in
// V0): its normals rotate by about a right angle at the base curve, more
// where the one direction of the stroke is the long way round, and where
// the crossed edges' rotations disagree (a noisy scan) the least-squares
// compromise tips faces of the strip over. So the rotations are capped at
// kMaxFaceTurn degrees, and while a face still turns further the cap is
// lowered by that excess plus one degree and the stroke solved again (at
// most kMaxSilhouetteRepeats times; each is a triangular solve, only
// right-hand sides change). targets and constraints are updated to what was
// solved (angles, target normals and intensities, target edges).
// before: the face normals before the edit, one per face of F (on a refined
// mesh: parent_normals, so that refinement and solve together fold no
// face), or empty for those of V0.
inline constexpr double kMaxFaceTurn = 88.0;
inline constexpr int kMaxSilhouetteRepeats = 40;
geometry::Vertices solve_stroke(StrokeSolver& solver, const Eigen::Ref<const geometry::Vertices>& V0,
                                const Eigen::Ref<const geometry::Faces>& F, const Camera& camera,
                                const ShadingModel& shading, StrokeKind kind, StrokeTargets& targets,
                                ConstraintTargets& constraints, const std::vector<Eigen::Vector3d>& before = {});

// The normal of each refined face's parent face (RefinementResult::face_parent) in (V, F).
std::vector<Eigen::Vector3d> parent_normals(const Eigen::Ref<const geometry::Vertices>& V,
                                            const Eigen::Ref<const geometry::Faces>& F,
                                            const Eigen::Ref<const Eigen::VectorXi>& face_parent);

}  // namespace depict::shading
