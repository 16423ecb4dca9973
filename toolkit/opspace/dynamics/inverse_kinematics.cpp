#include <opspace/dynamics/inverse_kinematics.hpp>
#include <opspace/errors.hpp>

#include <Simbody.h>

#include <Eigen/Cholesky>
#include <stdexcept>
#include <string>

#include <opspace/dynamics/orientation_representation.hpp>
#include <opspace/dynamics/task_jacobian.hpp>

namespace opspace {

InverseKinematicsResult solveInverseKinematics(const RobotModel& model, const OperationalPoint& point,
                                               const Eigen::Vector3d& p_d, const Eigen::Matrix3d& R_d,
                                               const Eigen::VectorXd& q_guess, double tolerance, int max_iterations,
                                               double damping) {
  if (q_guess.size() != model.nq() || model.nq() != model.nv())
    throw BadInput("inverse kinematics: the guess must have nq entries (and nq == nv)");
  SimTK::State s = model.defaultState();
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(model.nv());
  TaskKinematics tk;
  auto error = [&](const Eigen::VectorXd& q) {
    model.setState(s, q, zero);
    computeTaskKinematics(model, s, point, tk);
    Eigen::Matrix<double, 6, 1> e6;
    e6.head<3>() = p_d - tk.p_BP;
    e6.tail<3>() = rotationVectorError(R_d, tk.R_BL);
    Eigen::VectorXd e(point.task.size());
    for (int i = 0; i < point.task.size(); ++i) e(i) = e6(point.task.rows[static_cast<size_t>(i)]);
    return e;
  };
  InverseKinematicsResult r;
  r.q = q_guess;
  Eigen::VectorXd e = error(r.q);
  for (; r.iterations < max_iterations && e.norm() > tolerance; ++r.iterations) {
    const Eigen::MatrixXd J = tk.J;
    const Eigen::MatrixXd JJt = J * J.transpose() + damping * damping * Eigen::MatrixXd::Identity(J.rows(), J.rows());
    const Eigen::VectorXd dq = J.transpose() * JJt.ldlt().solve(e);
    double step = 1.0;
    Eigen::VectorXd q_try = r.q + dq, e_try = error(q_try);
    while (e_try.norm() >= e.norm() && step > 1e-6) {
      step *= 0.5;
      q_try = r.q + step * dq;
      e_try = error(q_try);
    }
    if (e_try.norm() >= e.norm()) break;  // no progress
    r.q = q_try;
    e = e_try;
  }
  r.residual = e.norm();
  if (!(r.residual <= tolerance))
    throw std::runtime_error("inverse kinematics for " + point.link + " did not converge: residual " +
                             std::to_string(r.residual) + " after " + std::to_string(r.iterations) + " iterations");
  return r;
}

}  // namespace opspace
