// Force distribution among the arms of the augmented object (toolkit/control/force_distribution,
// eq. 37): the minimum-effort split against a brute-force constrained least-squares (KKT) solve,
// the sum property, and virtual-linkage internal forces (zero net wrench, the commanded tension
// read back) on the shipped planar and Panda closed chains.

#include <Simbody.h>
#include <gtest/gtest.h>

#include <Eigen/LU>

#include "augmented_object.hpp"
#include "control/force_distribution.hpp"
#include "multi_arm_systems.hpp"
#include "opspace/task_jacobian.hpp"
#include "support/matrix_compare.hpp"
#include "support/random_configurations.hpp"

namespace opspace::test {
namespace {

struct Grasped {
  std::vector<Eigen::MatrixXd> J;         // each arm's Jacobian at the object point (task rows)
  std::vector<Eigen::Vector3d> grasps;    // grasp points, base frame
  Eigen::Vector3d P;
  TaskSelection task;
};

Grasped at(const ShippedMultiArm& s) {
  const AugmentedObjectAnalysis a(s.spec, s.task, s.gravity);
  const RobotModel& model = a.model();
  const Eigen::VectorXd q = assembleMultiArm(model, a.system(), s.spec, s.R_WO, s.p_WO);
  SimTK::State st = model.defaultState();
  model.setState(st, q, Eigen::VectorXd::Zero(model.nv()));
  Grasped g;
  g.task = s.task;
  TaskKinematics to;
  computeTaskKinematics(model, st, a.objectPoint(), to);
  g.P = to.p_BP;
  for (size_t k = 0; k < s.spec.arms.size(); ++k) {
    OperationalPoint p;
    p.link = a.system().tip_links[k];
    p.p_L = s.spec.arms[k].R_grasp.transpose() * (s.spec.object.point - s.spec.arms[k].p_grasp);
    p.task = s.task;
    TaskKinematics tk;
    computeTaskKinematics(model, st, p, tk);
    const std::vector<int> idx = armCoordinates(model, a.system(), k);
    Eigen::MatrixXd Jk(tk.J.rows(), static_cast<Eigen::Index>(idx.size()));
    for (size_t i = 0; i < idx.size(); ++i) Jk.col(static_cast<Eigen::Index>(i)) = tk.J.col(idx[i]);
    g.J.push_back(Jk);
    OperationalPoint grasp;
    grasp.link = a.system().tip_links[k];
    TaskKinematics tg;
    computeTaskKinematics(model, st, grasp, tg);
    g.grasps.push_back(tg.p_BP);
  }
  return g;
}

TEST(ForceDistribution, MinimumEffortMatchesABruteForceKktSolveAndSums) {
  RandomConfigurations rnd;
  for (const auto& s : loadShippedMultiArm()) {
    const Grasped g = at(s);
    const Eigen::Index m = g.task.size(), N = static_cast<Eigen::Index>(g.J.size());
    Eigen::VectorXd F(m);
    for (Eigen::Index i = 0; i < m; ++i) F(i) = rnd.uniform(-20, 20);
    const auto split = minimumEffortDistribution(g.J, F);
    Eigen::VectorXd sum = Eigen::VectorXd::Zero(m);
    for (const auto& f : split) sum += f;
    EXPECT_TRUE(matricesNear(sum, F, 1e-12, 1e-12)) << s.name;
    // KKT of min |B x|^2 s.t. C x = F, x = [F_1; ...; F_N], B = blockdiag(J_i^T), C = [I ... I].
    Eigen::Index nJ = 0;
    for (const auto& J : g.J) nJ += J.cols();
    Eigen::MatrixXd B = Eigen::MatrixXd::Zero(nJ, N * m), C(m, N * m);
    Eigen::Index r = 0;
    for (Eigen::Index k = 0; k < N; ++k) {
      B.block(r, k * m, g.J[static_cast<size_t>(k)].cols(), m) = g.J[static_cast<size_t>(k)].transpose();
      r += g.J[static_cast<size_t>(k)].cols();
      C.block(0, k * m, m, m) = Eigen::MatrixXd::Identity(m, m);
    }
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(N * m + m, N * m + m);
    K.topLeftCorner(N * m, N * m) = 2 * B.transpose() * B;
    K.topRightCorner(N * m, m) = C.transpose();
    K.bottomLeftCorner(m, N * m) = C;
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(N * m + m);
    rhs.tail(m) = F;
    const Eigen::VectorXd x = K.fullPivLu().solve(rhs);
    for (Eigen::Index k = 0; k < N; ++k)
      EXPECT_TRUE(matricesNear(split[static_cast<size_t>(k)], x.segment(k * m, m), 1e-9, 1e-10)) << s.name << " arm " << k;
    // Optimality: any internal perturbation costs more effort.
    const auto squeeze = internalWrenches(g.grasps, g.P, {SqueezePair{0, 1, 5.0}}, g.task);
    double e_min = 0, e_pert = 0;
    for (size_t k = 0; k < split.size(); ++k) {
      e_min += (g.J[k].transpose() * split[k]).squaredNorm();
      e_pert += (g.J[k].transpose() * (split[k] + squeeze[k])).squaredNorm();
    }
    EXPECT_LT(e_min, e_pert) << s.name;
  }
}

TEST(ForceDistribution, InternalSqueezeHasZeroNetWrenchAndIsReadBack) {
  for (const auto& s : loadShippedMultiArm()) {
    const Grasped g = at(s);
    const Eigen::Index m = g.task.size();
    const auto w = internalWrenches(g.grasps, g.P, {SqueezePair{0, 1, 12.5}}, g.task);
    Eigen::VectorXd net = Eigen::VectorXd::Zero(m);
    for (const auto& x : w) net += x;
    EXPECT_LT(net.norm(), 1e-12) << s.name;
    EXPECT_GT(w[0].norm(), 12.0) << s.name;
    Eigen::VectorXd F = Eigen::VectorXd::Constant(m, 3.0);
    auto split = minimumEffortDistribution(g.J, F);
    for (size_t k = 0; k < split.size(); ++k) split[k] += w[k];
    if (g.J.size() == 2) {
      EXPECT_NEAR(measuredTension(g.J, split, g.grasps, g.P, {0, 1, 0}, g.task), 12.5, 1e-9) << s.name;
    }
  }
  const Grasped g = at(findShippedMultiArm("two_planar_3r"));
  EXPECT_THROW(internalWrenches(g.grasps, g.P, {SqueezePair{0, 0, 1.0}}, g.task), std::invalid_argument);
  EXPECT_THROW(internalWrenches(g.grasps, g.P, {SqueezePair{0, 5, 1.0}}, g.task), std::invalid_argument);
  EXPECT_THROW(minimumEffortDistribution({g.J[0]}, Eigen::VectorXd::Zero(3)), std::invalid_argument);
  EXPECT_THROW(minimumEffortDistribution(g.J, Eigen::VectorXd::Zero(4)), std::invalid_argument);
}

}  // namespace
}  // namespace opspace::test
