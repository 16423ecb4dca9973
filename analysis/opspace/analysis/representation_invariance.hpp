#pragma once
// The representation-invariance check (paper §3.2): the inertial properties at the
// operational point must not depend on how its orientation is described. For each
// orientation representation it compares the eq. (7) route of toolkit/opspace/task_coordinates
// with a direct route built from J = E J_o (eq. 4) alone:
//   (a) eq7_vs_direct    Lambda = E^+T Lambda_o E^+  vs  (J A^-1 J^T)^-1 (LU), or for the
//                        non-minimal sets its Moore-Penrose pseudo-inverse (SVD, rank m);
//   (b) back_to_basic    E^T Lambda E  vs  Lambda_o;
//   (c) kinetic_energy   1/2 x_dot^T Lambda x_dot  vs  1/2 theta^T Lambda_o theta (and, for a
//                        non-redundant arm with a 6-D task, vs 1/2 qdot^T A qdot);
//       mu_vs_direct     E^+T mu_o - Lambda E_dot theta  vs  Jbar^T b - Lambda Jdot qdot, with
//                        Jbar = A^-1 J^T Lambda and Jdot qdot = E_dot theta + E J_o_dot qdot;
//       p_vs_direct      E^+T p_o  vs  Jbar^T g;
//       force_round_trip E^T (E^+T F_o) = F_o and the power F^T x_dot = F_o^T theta (eq. 8);
//   (d) at a representation singularity the row says `representation-singular` and none of
//       the above is computed; that is not a failure. A singular basic model (a kinematic
//       singularity) says `dynamics-singular`.
// Tolerances are derived: 64 m_x eps cond(Lambda_o^-1) / margin^2 for the comparisons with a
// route that inverts Lambda^-1 (eq7_vs_direct, mu_vs_direct, p_vs_direct), and 64 m_x eps /
// margin^2 for pure changes of coordinates (back_to_basic, kinetic_energy relative to
// 1/2 |theta|^2 lambda_max(Lambda_o), force_round_trip).

#include <functional>
#include <string>
#include <vector>

#include <opspace/model/robot_model.hpp>
#include <opspace/dynamics/operational_space_model.hpp>
#include <opspace/dynamics/orientation_representation.hpp>

namespace opspace {

struct InvarianceCheck {
  double residual = 0;   ///< relative to the size of the compared quantities
  double tolerance = 0;
  bool passed() const { return residual <= tolerance; }
};

struct RepresentationInvariance {
  std::string representation;
  double margin = 1.0;
  bool representation_singular = false;
  bool dynamics_singular = false;
  InvarianceCheck eq7_vs_direct, back_to_basic, kinetic_energy, mu_vs_direct, p_vs_direct, force_round_trip;
  /// "ok", "FAILED", "representation-singular" or "dynamics-singular".
  std::string status() const;
  bool passed() const;  ///< true unless a computed check failed
  std::vector<std::pair<std::string, InvarianceCheck>> checks() const;
};

struct InvarianceReport {
  std::vector<RepresentationInvariance> rows;
  double basic_kinetic_energy = 0;   ///< 1/2 theta^T Lambda_o theta
  double joint_kinetic_energy = 0;   ///< 1/2 qdot^T A qdot
  bool non_redundant = false;        ///< n == 6 and a 6-D task: the two energies must agree
  InvarianceCheck joint_vs_task_energy;
  bool passed() const;
};

/// `basic` must come from `point` at a state with velocities `qdot`.
InvarianceReport checkRepresentationInvariance(
    const OperationalSpaceModel& basic, const OperationalPoint& point, const Eigen::VectorXd& qdot,
    const std::vector<OrientationRepresentation>& representations = OrientationRepresentation::all());

/// Over a seeded sweep: the worst residual / tolerance per representation and check.
struct InvarianceSweep {
  struct Row {
    std::string representation;
    int evaluated = 0, representation_singular = 0, dynamics_singular = 0, failed = 0;
    std::vector<std::pair<std::string, double>> worst_ratio;  ///< residual / tolerance, per check
    std::vector<std::pair<std::string, double>> worst_residual;
  };
  std::vector<Row> rows;
  unsigned seed = 0;
  int samples = 0;       ///< configurations in total (random + limits + singular task frames)
  bool passed() const;
};

struct InvarianceSweepOptions {
  int random_samples = 50;
  unsigned seed = 20261213u;
  double qdot_scale = 1.0;
  /// Also evaluate, at the first configuration, task frames chosen so that the orientation
  /// is exactly at a representation singularity: R_TL = I (ZYZ gimbal lock), R_TL = Ry(pi/2)
  /// (ZYX gimbal lock), and a rotation by pi (quaternion w = 0, rotation-vector branch).
  bool include_singular_frames = true;
  std::function<void(int done, int total)> progress;
};

/// Random configurations inside the joint limits, plus every joint at its lower and at its
/// upper limit, with random velocities.
InvarianceSweep sweepRepresentationInvariance(const RobotModel& model, const OperationalPoint& point,
                                              const InvarianceSweepOptions& options = {});

}  // namespace opspace
