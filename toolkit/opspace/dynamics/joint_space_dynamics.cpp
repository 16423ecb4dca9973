#include <opspace/dynamics/joint_space_dynamics.hpp>

#include <Simbody.h>

#include <opspace/model/detail/simbody_eigen.hpp>
#include <opspace/dynamics/detail/stage_check.hpp>

namespace opspace {

Eigen::VectorXd computeGravityForces(const RobotModel& model, const SimTK::State& s) {
  requireStage(s, SimTK::Stage::Position, "computeGravityForces");
  const SimTK::SimbodyMatterSubsystem& matter = model.matter();
  const SimTK::Vec3 gravity = toSimTK(model.options().gravity);
  // Weight of every body, applied at its mass centre, as a spatial force about the body origin
  // expressed in Ground.
  SimTK::Vector_<SimTK::SpatialVec> body_forces(matter.getNumBodies(), SimTK::SpatialVec(0));
  for (SimTK::MobilizedBodyIndex b(1); b < matter.getNumBodies(); ++b) {
    const SimTK::MobilizedBody& mob = matter.getMobilizedBody(b);
    const SimTK::MassProperties& mp = mob.getBodyMassProperties(s);
    const SimTK::Vec3 r_com_G = mob.getBodyRotation(s) * mp.getMassCenter();
    const SimTK::Vec3 weight = mp.getMass() * gravity;
    body_forces[b] = SimTK::SpatialVec(r_com_G % weight, weight);
  }
  SimTK::Vector tau_applied;
  matter.multiplyBySystemJacobianTranspose(s, body_forces, tau_applied);
  Eigen::VectorXd tau;
  copyTo(tau_applied, tau);
  // Simbody returns the applied generalized force (M udot + c = tau_applied + tau); the paper's
  // g is on the left-hand side of eq. (1), hence the sign.
  return 0.0 - (model.speedMap().transpose() * tau).array();
}

void computeJointSpaceDynamics(const RobotModel& model, const SimTK::State& s,
                               JointSpaceDynamics& out) {
  requireStage(s, SimTK::Stage::Velocity, "computeJointSpaceDynamics");
  const SimTK::SimbodyMatterSubsystem& matter = model.matter();
  const Eigen::MatrixXd& S = model.speedMap();

  SimTK::Matrix M;
  matter.calcM(s, M);
  Eigen::MatrixXd M_full;
  copyTo(M, M_full);
  out.A = S.transpose() * M_full * S;

  // c(q, u): residual of M udot + c - f_applied with udot = 0 and nothing applied.
  const int nu = s.getNU();
  SimTK::Vector zero_u(nu, 0.0), residual;
  SimTK::Vector_<SimTK::SpatialVec> no_body_forces(matter.getNumBodies(), SimTK::SpatialVec(0));
  matter.calcResidualForceIgnoringConstraints(s, zero_u, no_body_forces, zero_u, residual);
  Eigen::VectorXd c;
  copyTo(residual, c);
  out.b = S.transpose() * c;

  out.g = computeGravityForces(model, s);
}

}  // namespace opspace
