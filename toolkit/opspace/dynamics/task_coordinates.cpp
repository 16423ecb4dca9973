#include <opspace/dynamics/task_coordinates.hpp>
#include <opspace/errors.hpp>

#include <stdexcept>

namespace opspace {
int rotationBlock(const TaskSelection& task) {
  const auto& r = task.rows;
  for (size_t k = 0; k + 2 < r.size(); ++k)
    if (r[k] == 3 && r[k + 1] == 4 && r[k + 2] == 5) return static_cast<int>(k);
  return -1;
}

void computeTaskCoordinates(const OperationalSpaceModel& basic, const OperationalPoint& point,
                            const Eigen::VectorXd& qdot, const OrientationRepresentation& rep,
                            TaskCoordinates& out, const Eigen::VectorXd* reference, double singular_margin) {
  const TaskSelection& task = point.task;
  const int k = rotationBlock(task);
  if (k < 0)
    throw BadInput("orientation coordinates need the task's rotation rows wx,wy,wz together and in order "
                                "(task 'full' or 'orientation'); this task has " + task.describe());
  const int m = task.size(), mr = rep.size(), mx = m - 3 + mr;
  if (qdot.size() != basic.task.J.cols())
    throw BadInput("computeTaskCoordinates: qdot has " + std::to_string(qdot.size()) +
                                " entries, J has " + std::to_string(basic.task.J.cols()) + " columns");
  static const char* kLinearNames[] = {"x", "y", "z"};

  out = TaskCoordinates{};
  out.representation = rep.name();
  const Eigen::Vector3d p_T = point.R_BT.transpose() * basic.task.p_BP;
  const Eigen::Matrix3d R_TL = point.R_BT.transpose() * basic.task.R_BL;
  const Eigen::VectorXd theta = basic.task.J * qdot;  // selected rows of [v; w]

  if (reference && reference->size() != mx)
    throw BadInput("computeTaskCoordinates: the reference has " + std::to_string(reference->size()) +
                                " coordinates, this task has " + std::to_string(mx));
  const Eigen::VectorXd ref_r = reference ? Eigen::VectorXd(reference->segment(k, mr)) : Eigen::VectorXd();
  const Eigen::VectorXd xr = rep.fromRotation(R_TL, reference ? &ref_r : nullptr);
  out.x.resize(mx);
  out.names.clear();
  for (int i = 0, j = 0; i < m; ++i) {
    if (i == k) {
      out.x.segment(j, mr) = xr;
      for (const auto& n : rep.coordinateNames()) out.names.push_back(n);
      j += mr;
      i += 2;
    } else {
      out.x(j++) = p_T(task.rows[i]);
      out.names.emplace_back(kLinearNames[task.rows[i]]);
    }
  }
  // Row/column offsets of the orientation block in x and in the task rows.
  const int jx = k;  // linear rows before the block map one-to-one
  out.margin = rep.margin(xr);
  out.E_plus = Eigen::MatrixXd::Zero(m, mx);
  for (int i = 0; i < m; ++i)
    if (i < k) out.E_plus(i, i) = 1.0;
    else if (i > k + 2) out.E_plus(i, i - 3 + mr) = 1.0;
  out.E_plus.block(k, jx, 3, mr) = rep.Eplus(xr);

  out.representation_singular = out.margin <= singular_margin;
  if (out.representation_singular) {
    out.xdot.resize(0);  // x_dot = E theta needs E, which does not exist here
    return;
  }
  Eigen::MatrixXd E = Eigen::MatrixXd::Zero(mx, m);
  for (int i = 0; i < m; ++i)
    if (i < k) E(i, i) = 1.0;
    else if (i > k + 2) E(i - 3 + mr, i) = 1.0;
  const Eigen::MatrixXd Er = rep.E(xr, singular_margin);
  E.block(jx, k, mr, 3) = Er;
  out.xdot = E * theta;
  Eigen::MatrixXd Ed = Eigen::MatrixXd::Zero(mx, m);
  Ed.block(jx, k, mr, 3) = rep.Edot(xr, out.xdot.segment(jx, mr), singular_margin);
  out.J = E * basic.task.J;
  out.Jdot_qdot = Ed * theta + E * basic.task.Jdot_qdot;
  out.E = E;
  out.E_dot = Ed;
  if (basic.Lambda && basic.mu && basic.p) {
    const Eigen::MatrixXd& Ep = out.E_plus;
    out.Lambda = Ep.transpose() * *basic.Lambda * Ep;  // eq. (7)
    out.mu = Ep.transpose() * *basic.mu - *out.Lambda * (Ed * theta);
    out.p = Ep.transpose() * *basic.p;
  }
}

Eigen::VectorXd basicForceFromCoordinateForce(const Eigen::MatrixXd& E, const Eigen::VectorXd& F) {
  if (F.size() != E.rows()) throw BadInput("F has " + std::to_string(F.size()) + " entries, E has " +
                                                        std::to_string(E.rows()) + " rows");
  return E.transpose() * F;
}

Eigen::VectorXd coordinateForceFromBasicForce(const Eigen::MatrixXd& E_plus, const Eigen::VectorXd& F_o) {
  if (F_o.size() != E_plus.rows()) throw BadInput("F_o has " + std::to_string(F_o.size()) +
                                                               " entries, E^+ has " + std::to_string(E_plus.rows()) + " rows");
  return E_plus.transpose() * F_o;
}

}  // namespace opspace
