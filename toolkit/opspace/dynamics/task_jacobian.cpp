#include <opspace/dynamics/task_jacobian.hpp>

#include <Simbody.h>

#include <opspace/model/detail/simbody_eigen.hpp>
#include <opspace/dynamics/detail/stage_check.hpp>

namespace opspace {

void computeTaskKinematics(const RobotModel& model, const SimTK::State& s,
                           const OperationalPoint& point, TaskKinematics& out) {
  requireStage(s, SimTK::Stage::Velocity, "computeTaskKinematics");
  const LinkFrame lf = model.linkFrame(point.link);
  const SimTK::MobilizedBodyIndex body(lf.body);
  const Eigen::Vector3d p_B = lf.p_BL + lf.R_BL * point.p_L;  // the point in its body frame
  const SimTK::Vec3 station = toSimTK(p_B);
  const SimTK::MobilizedBody& mob = model.matter().getMobilizedBody(body);

  out.R_BL = toEigen(mob.getBodyRotation(s).asMat33()) * lf.R_BL;
  out.p_BP = toEigen(mob.findStationLocationInGround(s, station));

  // Simbody orders spatial vectors [w; v] (platform notes); the paper's J_o is [v; w].
  SimTK::Matrix JF;
  model.matter().calcFrameJacobian(s, body, station, JF);
  Eigen::MatrixXd JF_e;
  copyTo(JF, JF_e);
  const Eigen::Matrix3d R_TB = point.R_BT.transpose();
  Eigen::MatrixXd J_full(6, JF_e.cols());
  J_full.topRows<3>() = R_TB * JF_e.bottomRows<3>();
  J_full.bottomRows<3>() = R_TB * JF_e.topRows<3>();
  out.J_o = J_full * model.speedMap();

  const SimTK::SpatialVec bias = model.matter().calcBiasForFrameJacobian(s, body, station);
  out.Jdot_qdot_o.resize(6);
  out.Jdot_qdot_o.head<3>() = R_TB * toEigen(bias[1]);
  out.Jdot_qdot_o.tail<3>() = R_TB * toEigen(bias[0]);

  const int m = point.task.size();
  out.J.resize(m, out.J_o.cols());
  out.Jdot_qdot.resize(m);
  for (int i = 0; i < m; ++i) {
    out.J.row(i) = out.J_o.row(point.task.rows[i]);
    out.Jdot_qdot(i) = out.Jdot_qdot_o(point.task.rows[i]);
  }
}

}  // namespace opspace
