#pragma once
// The lean operational-space kernel (issue #10): the full update of one operational point,
//   A, b, g, J_o, Jdot_o qdot, Lambda^-1, Lambda, Jbar, N^T, mu, p      (eqs. 17, 21-26)
// in one fused pass over a chain compiled once from a RobotModel, with no heap allocation and
// no Simbody call per update.
//
//   * Compiled from the Simbody system itself (KinematicTree::compile reads its mobilizers and
//     mass properties), so it is the same model; welded bodies are folded into the moving body
//     that carries them. Simbody stays the system of record: test_opspace
//     OperationalSpaceKernel.* checks every output against computeOperationalSpaceModel on
//     every shipped robot and on random generated chains.
//   * One forward pass (poses, joint axes, spatial velocities and velocity-product
//     accelerations, world-frame spatial inertias, Newton-Euler body forces) and the backward
//     passes (composite inertias -> A by CRBA, accumulated forces -> b, composite mass moments ->
//     g). Spatial vectors are Plucker coordinates about the base origin, [w; v_O].
//   * The algebra (detail/kernel_dense_algebra) factors A = L L^T once: X = L^-1 J^T,
//     Lambda^-1 = X^T X, Lambda from the Cholesky factor of Lambda^-1, Jbar = L^-T X Lambda.
//     A^-1 is never formed.
//   * All storage is inline, sized by the template bound MaxDof (Eigen types with fixed
//     maximum sizes), so a workspace is one block: make one per thread. The kernel object is
//     immutable after compile() and may be shared by any number of threads.
//
// The two-rate split of §4 (Fig. 4) is `ServoCoefficients`: the slow layer evaluates the
// configuration-only coefficients (J, Lambda, N^T, p and the coefficients Pi of the
// velocity products, mu = Pi [qdot_i qdot_j]); the fast layer (`servo`) applies them.

#include <Eigen/Core>
#include <opspace/errors.hpp>
#include <array>
#include <stdexcept>
#include <string>
#include <vector>

#include <opspace/model/robot_model.hpp>
#include <opspace/dynamics/operational_point.hpp>
#include <opspace/dynamics/operational_space_model.hpp>

namespace opspace {

/// One moving joint of the compiled chain. Frames: F is the joint's fixed frame in the
/// parent's moving frame (or the base), M the moving frame (revolute: about F's z by q;
/// prismatic: along F's x by q, as Simbody's Pin and Slider). Mass properties are those of
/// every body rigidly attached to M, expressed in M.
struct KernelJoint {
  int parent = -1;        ///< kernel joint index; -1 for the base
  bool revolute = true;   ///< else prismatic
  int q = -1;             ///< coordinate index in the model's q
  Eigen::Matrix3d R_PF = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_PF = Eigen::Vector3d::Zero();
  double mass = 0;
  Eigen::Vector3d mass_moment = Eigen::Vector3d::Zero();  ///< mass * mass centre, in M
  Eigen::Matrix3d I_M = Eigen::Matrix3d::Zero();           ///< rotational inertia about M's origin
};

/// A spatial inertia about the base origin, in base axes: [[I, [h]x], [-[h]x, m 1]] with m
/// the mass, h the first mass moment (m times the mass centre) and I the rotational inertia
/// about the origin. Ten numbers instead of 36: composite sums and products are cheap.
struct SpatialInertia {
  double m = 0;
  Eigen::Vector3d h = Eigen::Vector3d::Zero();
  Eigen::Matrix3d I = Eigen::Matrix3d::Zero();
};

template <int MaxDof>
struct KernelWorkspace {
  static_assert(MaxDof >= 1, "MaxDof must be positive");
  template <int R, int C>
  using Mat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, R, C>;
  template <int R>
  using Vec = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, R, 1>;
  using Vector6 = Eigen::Matrix<double, 6, 1>;
  using Matrix6 = Eigen::Matrix<double, 6, 6>;

  // ---- outputs of OperationalSpaceKernel::update (toolkit conventions: task rows [v; w] in
  //      the task frame, as TaskKinematics and OperationalSpaceModel) ----
  Eigen::Vector3d p_BP = Eigen::Vector3d::Zero();      ///< the operational point, base frame
  Eigen::Matrix3d R_BL = Eigen::Matrix3d::Identity();  ///< the link's orientation
  Mat<MaxDof, MaxDof> A;
  Vec<MaxDof> b, g;
  Mat<6, MaxDof> J_o;
  Vector6 Jdot_qdot_o = Vector6::Zero();
  Mat<6, MaxDof> J;         ///< selected rows (m x n)
  Vec<6> Jdot_qdot;
  Mat<6, 6> Lambda_inv, Lambda;
  Mat<MaxDof, 6> Jbar;
  Mat<MaxDof, MaxDof> N_T;
  Vec<6> mu, p;
  /// Cholesky of Lambda^-1 failed, or a pivot fell to relative_tolerance * max diag(Lambda^-1)
  /// or below. Then Lambda, Jbar, N^T, mu and p are not computed (the Simbody route's eigen
  /// policies, through computeOperationalSpaceModel(kernel, ...), handle that case).
  bool singular = false;
  double relative_tolerance = 1e-8;

  // ---- scratch, per body ----
  std::array<Eigen::Matrix3d, MaxDof> R;
  std::array<Eigen::Vector3d, MaxDof> origin;
  std::array<Vector6, MaxDof> S, V, a, f;
  std::array<SpatialInertia, MaxDof> Ib, Ic;  ///< body and composite inertias
  std::array<Matrix6, MaxDof> Omega;           ///< the articulated-body route's scratch
  Mat<MaxDof, MaxDof> L;       ///< A = L L^T (lower part)
  Mat<6, 6> L_Lambda_inv;      ///< Lambda^-1 = L_Lambda_inv L_Lambda_inv^T (lower part)
  Mat<MaxDof, 6> JT, X;        ///< J^T, and X = L^-1 J^T
  std::array<double, MaxDof> inv_diag_L{};
  std::array<double, 6> inv_diag_L_Lambda_inv{};
};

/// The configuration-only coefficients of the two-rate split (paper §4, Fig. 4):
///   Gamma = J^T (Lambda F* + mu + p) + N^T Gamma_0,   mu = Pi [qdot qdot]
/// where [qdot qdot] lists the products qdot_i qdot_j, i <= j, column by column of the upper
/// triangle. Pi (m x n(n+1)/2) is found by polarization of the quadratic form mu(q, qdot).
template <int MaxDof>
struct ServoCoefficients {
  static constexpr int kMaxPairs = MaxDof * (MaxDof + 1) / 2;
  typename KernelWorkspace<MaxDof>::template Mat<6, MaxDof> J;
  typename KernelWorkspace<MaxDof>::template Mat<6, 6> Lambda;
  typename KernelWorkspace<MaxDof>::template Mat<MaxDof, MaxDof> N_T;
  typename KernelWorkspace<MaxDof>::template Vec<6> p;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, 6, kMaxPairs> Pi;
  Eigen::Vector3d p_BP = Eigen::Vector3d::Zero();
  bool singular = false;
};

/// The servo layer's inputs and output, sized by the caller once.
template <int MaxDof>
struct ServoIO {
  typename KernelWorkspace<MaxDof>::template Vec<6> x_error;      ///< x - x_d
  typename KernelWorkspace<MaxDof>::template Vec<6> xdot_d, xddot_d;
  typename KernelWorkspace<MaxDof>::template Vec<MaxDof> Gamma_0;  ///< null-space torque
  double kp = 100, kv = 20;
  typename KernelWorkspace<MaxDof>::template Vec<MaxDof> Gamma;   ///< output
  // scratch
  typename KernelWorkspace<MaxDof>::template Vec<6> F;
  Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, ServoCoefficients<MaxDof>::kMaxPairs, 1> qq;
};

class OperationalSpaceKernel {
 public:
  /// Compiles the chain of `model` for the operational point `point`. Throws
  /// std::invalid_argument naming the model for a closed chain (constraints), mimic joints,
  /// joints other than revolute, continuous, prismatic and fixed, and an unknown link.
  static OperationalSpaceKernel compile(const RobotModel& model, const OperationalPoint& point);

  const std::string& name() const { return name_; }
  int dof() const { return n_; }
  int taskSize() const { return static_cast<int>(rows_.size()); }
  const std::vector<KernelJoint>& joints() const { return joints_; }

  /// Sizes a workspace for this kernel. Throws std::invalid_argument when dof() > MaxDof.
  template <int MaxDof>
  void prepare(KernelWorkspace<MaxDof>& ws, double relative_tolerance = 1e-8) const;

  /// The full update at (q, qdot), into `ws` (prepared by prepare()). No heap allocation.
  template <int MaxDof>
  void update(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qdot,
              KernelWorkspace<MaxDof>& ws) const;

  /// Another operational point of the same chain: `primary` was just updated by
  /// `primary_kernel` (compiled from the same model) at the state of interest. Reuses its
  /// joint-space pass (poses, axes, velocities, A = L L^T, b, g) and computes only this point's
  /// J, Jdot qdot and algebra into `ws` (prepared by prepare()). No heap allocation.
  template <int MaxDof>
  void updateFrom(const OperationalSpaceKernel& primary_kernel, const KernelWorkspace<MaxDof>& primary,
                  KernelWorkspace<MaxDof>& ws) const;

  /// The algebra alone: from ws.A, ws.J, ws.b, ws.g and ws.Jdot_qdot, Lambda^-1 (eq. 17),
  /// Lambda, Jbar (eq. 21), N^T (eq. 26), mu (eq. 23) and p (eq. 24), with A = L L^T factored
  /// once and A^-1 never formed. update() ends with it; the benchmark gives the peers' A, J,
  /// b, g to it so that every route shares one algebra. Throws Singular.
  template <int MaxDof>
  void algebra(KernelWorkspace<MaxDof>& ws) const;

  /// Lambda^-1 = J A^-1 J^T alone, by the route of update(): kinematics, CRBA, Cholesky, into
  /// ws.Lambda_inv (also ws.A, ws.g, ws.J). For sweeps that need only the inertia ellipsoid.
  template <int MaxDof>
  void lambdaInverse(const Eigen::Ref<const Eigen::VectorXd>& q, KernelWorkspace<MaxDof>& ws) const;

  /// Lambda^-1 by the articulated-body recursion (Featherstone's articulated inertias; the
  /// inverse operational-space inertia recursion of Wensing, Featherstone and Orin, ICRA 2012,
  /// for one end-effector): articulated inertias tip to base, then the inverse
  /// operational-space inertia of each body base to tip, O(n), never forming A or A^-1.
  /// Selected rows, task frame, as ws.Lambda_inv. Uses ws's pose scratch (runs the kinematic
  /// part of update() first). An alternative route, kept for the measurement that chose the
  /// CRBA + Cholesky route of update() (docs/kernel.md) and as a second route in the tests.
  template <int MaxDof>
  void inverseInertiaRecursive(const Eigen::Ref<const Eigen::VectorXd>& q, KernelWorkspace<MaxDof>& ws,
                               Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, 6, 6>& Lambda_inv) const;

  /// The slow layer: the configuration-only coefficients at q. No heap allocation.
  template <int MaxDof>
  void updateCoefficients(const Eigen::Ref<const Eigen::VectorXd>& q, KernelWorkspace<MaxDof>& ws,
                          ServoCoefficients<MaxDof>& c) const;
  /// Sizes the servo inputs (zeros) and output.
  template <int MaxDof>
  void prepare(ServoIO<MaxDof>& io) const;

 private:
  template <int MaxDof>
  void kinematics(const Eigen::Ref<const Eigen::VectorXd>& q, KernelWorkspace<MaxDof>& ws) const;
  template <int MaxDof>
  void massMatrixAndGravity(KernelWorkspace<MaxDof>& ws) const;
  template <int MaxDof>
  void biasForces(KernelWorkspace<MaxDof>& ws) const;
  template <int MaxDof>
  void denseAlgebra(KernelWorkspace<MaxDof>& ws, bool lambda_inv_only, bool A_factored = false) const;
  template <int MaxDof>
  void pointKinematics(KernelWorkspace<MaxDof>& ws) const;
  template <int MaxDof>
  void pointVelocityTerms(KernelWorkspace<MaxDof>& ws) const;
  template <int MaxDof>
  void velocityTerms(const Eigen::Ref<const Eigen::VectorXd>& qdot, KernelWorkspace<MaxDof>& ws) const;

  std::string name_;
  std::vector<KernelJoint> joints_;
  int n_ = 0;
  int body_ = -1;                                   ///< kernel joint carrying the point (-1: base)
  Eigen::Vector3d p_M_ = Eigen::Vector3d::Zero();   ///< the point in that moving frame
  Eigen::Matrix3d R_ML_ = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d R_TB_ = Eigen::Matrix3d::Identity();
  std::vector<int> rows_;
  Eigen::Vector3d gravity_ = Eigen::Vector3d(0, 0, -9.81);
};

/// The fast layer: Gamma = J^T (Lambda F* + Pi [qdot qdot] + p) + N^T Gamma_0 with
/// F* = xddot_d - kv (J qdot - xdot_d) - kp x_error. No heap allocation.
template <int MaxDof>
void servo(const ServoCoefficients<MaxDof>& c, const Eigen::Ref<const Eigen::VectorXd>& qdot, ServoIO<MaxDof>& io);

/// The kernel's update, reported as the Simbody route reports it: update() then
/// reportKernelUpdate(). Allocates at the first call (the report's dynamic matrices).
/// The public entry point is opspace::compute(Model, Data, ...) (<opspace/compute.hpp>).
template <int MaxDof>
void computeOperationalSpaceModel(const OperationalSpaceKernel& kernel, const Eigen::Ref<const Eigen::VectorXd>& q,
                                  const Eigen::Ref<const Eigen::VectorXd>& qdot, const OperationalSpaceOptions& options,
                                  KernelWorkspace<MaxDof>& ws, OperationalSpaceModel& out);

/// The report of an update() (or updateFrom()) already in `ws`: out.joint (A, b, g), out.task,
/// Lambda^-1, and then, with the kernel's own factors (no second factorisation of A or
/// Lambda^-1), Lambda, Jbar, N^T, mu and p; the rank test is the eigen-based one of
/// `options`. At a singularity it applies `options`' policy through completeOperationalSpaceModel.
template <int MaxDof>
void reportKernelUpdate(const OperationalSpaceKernel& kernel, const KernelWorkspace<MaxDof>& ws,
                        const OperationalSpaceOptions& options, OperationalSpaceModel& out);

/// The workspace bounds compiled into the library: chains of up to 8 joints with MaxDof = 8,
/// up to 16 with MaxDof = 16, and up to 64 with MaxDof = 64 (#21: humanoids, dual-arm torsos,
/// macro/mini systems). A workspace's storage is inline and sized once (a KernelWorkspace<64>
/// is about 150 KB: allocate it once, with make_unique, at prepare time); an update makes no
/// allocation at any size. opspace::Data uses the 16 bound up to 16 joints, the 64 bound beyond.
inline constexpr int kKernelSmallDof = 8;
inline constexpr int kKernelLargeDof = 16;
inline constexpr int kKernelMaxDof = 64;

}  // namespace opspace
