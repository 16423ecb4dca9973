#include <opspace/analysis/consistency_checks.hpp>

#include <Simbody.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <stdexcept>

namespace opspace {

IdentityResiduals checkIdentities(const OperationalSpaceModel& osm) {
  if (!osm.Lambda || !osm.Jbar || !osm.N_T)
    throw std::logic_error("checkIdentities: the model is singular (no Lambda)");
  const Eigen::MatrixXd& J = osm.task.J;
  const Eigen::MatrixXd& Jbar = *osm.Jbar;
  const Eigen::MatrixXd& NT = *osm.N_T;
  const Eigen::MatrixXd& L = *osm.Lambda;
  const auto m = J.rows();
  IdentityResiduals r;
  r.J_Jbar_minus_I = (J * Jbar - Eigen::MatrixXd::Identity(m, m)).cwiseAbs().maxCoeff();
  r.NT_squared_minus_NT = (NT * NT - NT).cwiseAbs().maxCoeff();
  const Eigen::MatrixXd Ainv_NT = osm.joint.A.llt().solve(NT);
  r.J_Ainv_N = (J * Ainv_NT).cwiseAbs().maxCoeff();
  r.Lambda_asymmetry = (L - L.transpose()).cwiseAbs().maxCoeff();
  r.Lambda_min_eigenvalue =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(L, Eigen::EigenvaluesOnly).eigenvalues()(0);
  return r;
}

double checkTaskDynamics(const RobotModel& model, const SimTK::State& state,
                         const OperationalSpaceModel& osm, const Eigen::VectorXd& F) {
  if (!osm.Lambda || !osm.mu || !osm.p)
    throw std::logic_error("checkTaskDynamics: the model is singular (no Lambda)");
  SimTK::State s = state;
  model.setJointForces(s, osm.task.J.transpose() * F);  // eq. (18)
  model.system().realize(s, SimTK::Stage::Acceleration);
  const Eigen::VectorXd qddot = model.qddot(s);
  const Eigen::VectorXd xddot = osm.task.J * qddot + osm.task.Jdot_qdot;
  const Eigen::VectorXd residual = *osm.Lambda * xddot + *osm.mu + *osm.p - F;
  return residual.cwiseAbs().maxCoeff() / std::max(1.0, F.cwiseAbs().maxCoeff());
}

}  // namespace opspace
