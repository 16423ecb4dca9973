#include <opspace/dynamics/augmented_object_model.hpp>
#include <opspace/errors.hpp>

#include <Simbody.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <stdexcept>

#include <opspace/dynamics/joint_space_dynamics.hpp>
#include <opspace/dynamics/task_jacobian.hpp>

namespace opspace {

namespace {
Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v(2), v(1), v(2), 0, -v(0), -v(1), v(0), 0;
  return S;
}
}  // namespace

OperationalTerms rigidObjectTerms(const HeldObject& o, const Eigen::Matrix3d& R, const Eigen::Vector3d& w,
                                  const Eigen::Vector3d& gravity, const TaskSelection& task) {
  const Eigen::Vector3d rc = -R * o.point;  // from P to the centre of mass
  const double M = o.mass, a = o.size(0), b = o.size(1), c = o.size(2);
  const Eigen::Matrix3d Ic =
      R * Eigen::Vector3d(M * (b * b + c * c) / 12, M * (a * a + c * c) / 12, M * (a * a + b * b) / 12).asDiagonal() *
      R.transpose();
  Eigen::Matrix<double, 6, 6> L6;
  L6 << M * Eigen::Matrix3d::Identity(), -M * skew(rc), M * skew(rc), Ic - M * skew(rc) * skew(rc);
  Eigen::Matrix<double, 6, 1> mu6, p6;
  const Eigen::Vector3d centripetal = w.cross(w.cross(rc));
  mu6 << M * centripetal, w.cross(Ic * w) + M * rc.cross(centripetal);
  p6 << -M * gravity, rc.cross(-M * gravity);
  const Eigen::Index m = task.size();
  OperationalTerms t{Eigen::MatrixXd(m, m), Eigen::VectorXd(m), Eigen::VectorXd(m)};
  for (Eigen::Index i = 0; i < m; ++i) {
    const int ri = task.rows[static_cast<size_t>(i)];
    t.mu(i) = mu6(ri);
    t.p(i) = p6(ri);
    for (Eigen::Index j = 0; j < m; ++j) t.Lambda(i, j) = L6(ri, task.rows[static_cast<size_t>(j)]);
  }
  return t;
}

AugmentedObjectModel computeAugmentedObjectModel(const RobotModel& model, const SimTK::State& state,
                                                 const MultiArmSpec& spec, const MultiArmSystem& sys,
                                                 const TaskSelection& task) {
  if (sys.tip_links.size() != spec.arms.size()) throw BadInput("augmented object: system and spec differ");
  AugmentedObjectModel out;
  JointSpaceDynamics d;
  computeJointSpaceDynamics(model, state, d);
  const Eigen::VectorXd qdot = model.qdot(state);
  OperationalPoint P;
  P.link = sys.object_link;
  P.p_L = spec.object.point;
  P.task = task;
  TaskKinematics tp;
  computeTaskKinematics(model, state, P, tp);
  out.p_P = tp.p_BP;
  out.R_O = tp.R_BL;
  out.xdot = tp.J * qdot;
  const Eigen::Vector3d w = (tp.J_o * qdot).tail<3>();
  out.object = rigidObjectTerms(spec.object, tp.R_BL, w, model.options().gravity, task);
  out.total = out.object;
  const Eigen::Index m = task.size();
  for (size_t k = 0; k < spec.arms.size(); ++k) {
    const std::vector<int> idx = armCoordinates(model, sys, k);
    const Eigen::Index n = static_cast<Eigen::Index>(idx.size());
    OperationalPoint pk;
    pk.link = sys.tip_links[k];
    pk.p_L = spec.arms[k].R_grasp.transpose() * (spec.object.point - spec.arms[k].p_grasp);  // P in the tip frame
    pk.task = task;
    TaskKinematics tk;
    computeTaskKinematics(model, state, pk, tk);
    Eigen::MatrixXd J(m, n), A(n, n);
    Eigen::VectorXd b(n), g(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      J.col(i) = tk.J.col(idx[static_cast<size_t>(i)]);
      b(i) = d.b(idx[static_cast<size_t>(i)]);
      g(i) = d.g(idx[static_cast<size_t>(i)]);
      for (Eigen::Index j = 0; j < n; ++j) A(i, j) = d.A(idx[static_cast<size_t>(i)], idx[static_cast<size_t>(j)]);
    }
    const auto llt = A.llt();
    const Eigen::MatrixXd AinvJt = llt.solve(J.transpose());
    const Eigen::MatrixXd Linv = J * AinvJt;
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (Linv + Linv.transpose()));
    const Eigen::VectorXd ev = eig.eigenvalues();
    Eigen::VectorXd inv(m);
    for (Eigen::Index i = 0; i < m; ++i) {
      const bool zero = ev(i) <= 1e-10 * ev(m - 1);
      out.singular_arm = out.singular_arm || zero;
      inv(i) = zero ? 0.0 : 1.0 / ev(i);  // truncated at a singular grasp, flagged
    }
    const Eigen::MatrixXd Lambda = eig.eigenvectors() * inv.asDiagonal() * eig.eigenvectors().transpose();
    Eigen::VectorXd Jdq(m);
    for (Eigen::Index i = 0; i < m; ++i) Jdq(i) = tk.Jdot_qdot(i);
    OperationalTerms t{Lambda, Lambda * (AinvJt.transpose() * b - Jdq), Lambda * (AinvJt.transpose() * g)};
    out.total.Lambda += t.Lambda;
    out.total.mu += t.mu;
    out.total.p += t.p;
    out.arms.push_back(t);
    out.J.push_back(J);
    out.A.push_back(A);
    out.coordinates.push_back(idx);
    OperationalPoint tip;
    tip.link = sys.tip_links[k];
    TaskKinematics tt;
    computeTaskKinematics(model, state, tip, tt);
    out.grasp_points.push_back(tt.p_BP);
  }
  return out;
}

}  // namespace opspace
