// Force distribution among the arms of the augmented object (toolkit/control/force_distribution,
// eq. 37): the minimum-effort split against a brute-force constrained least-squares (KKT) solve,
// the sum property, and the virtual linkage (zero net wrench, tensions read back, none in a
// rigid-body distribution, the closed form for two grasps, the tension-constrained minimum effort
// against its own KKT solve) on the shipped planar and Panda closed chains.

#include <Simbody.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <opspace/analysis/augmented_object.hpp>
#include <opspace/control/force_distribution.hpp>
#include <opspace/systems/multi_arm_systems.hpp>
#include <opspace/dynamics/task_jacobian.hpp>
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

// Stacks per-arm wrenches [F_1; ...; F_N].
Eigen::VectorXd stack(const std::vector<Eigen::VectorXd>& F) {
  Eigen::VectorXd x(static_cast<Eigen::Index>(F.size()) * F[0].size());
  for (size_t k = 0; k < F.size(); ++k) x.segment(static_cast<Eigen::Index>(k) * F[0].size(), F[0].size()) = F[k];
  return x;
}

double effort(const Grasped& g, const std::vector<Eigen::VectorXd>& F) {
  double e = 0;
  for (size_t k = 0; k < F.size(); ++k) e += (g.J[k].transpose() * F[k]).squaredNorm();
  return e;
}

// The rigid-body part of grasp forces, f_i = a + w x (g_i - c), plus arbitrary grasp moments:
// it carries a resultant and no tension.
std::vector<Eigen::VectorXd> rigidDistribution(const Grasped& g, RandomConfigurations& rnd) {
  Eigen::Vector3d a, w, c;
  for (int i = 0; i < 3; ++i) a(i) = rnd.uniform(-10, 10), w(i) = rnd.uniform(-10, 10), c(i) = rnd.uniform(-0.5, 0.5);
  std::vector<Eigen::VectorXd> F;
  for (const auto& gi : g.grasps) {
    Eigen::Matrix<double, 6, 1> wr;
    const Eigen::Vector3d f = a + w.cross(gi - c);
    Eigen::Vector3d m_grasp;
    for (int i = 0; i < 3; ++i) m_grasp(i) = rnd.uniform(-3, 3);
    wr << f, (gi - g.P).cross(f) + m_grasp;
    Eigen::VectorXd x(g.task.size());
    for (int r = 0; r < g.task.size(); ++r) x(r) = wr(g.task.rows[static_cast<size_t>(r)]);
    F.push_back(x);
  }
  return F;
}

TEST(VirtualLinkage, TensionsAreReadBackAndRigidForcesCarryNone) {
  RandomConfigurations rnd;
  for (const auto& s : loadShippedMultiArm()) {
    const Grasped g = at(s);
    const Eigen::Index m = g.task.size();
    const VirtualLinkage vl(g.grasps, g.P, g.task);
    const size_t N = g.grasps.size();
    ASSERT_EQ(vl.members(), N * (N - 1) / 2);
    for (int trial = 0; trial < 10; ++trial) {
      // Commanded tensions on every member, read back.
      std::vector<SqueezePair> pairs;
      Eigen::VectorXd t(static_cast<Eigen::Index>(vl.members()));
      for (size_t k = 0; k < vl.members(); ++k) {
        pairs.push_back(vl.memberPair(k));
        pairs.back().tension = t(static_cast<Eigen::Index>(k)) = rnd.uniform(-20, 20);
      }
      const auto w = internalWrenches(g.grasps, g.P, pairs, g.task);
      Eigen::VectorXd net = Eigen::VectorXd::Zero(m);
      for (const auto& x : w) net += x;
      EXPECT_LT(net.norm(), 1e-12) << s.name;
      const auto rigid = rigidDistribution(g, rnd);
      EXPECT_LT(vl.tensions(rigid).norm(), 1e-10) << s.name;
      std::vector<Eigen::VectorXd> both = rigid;
      for (size_t k = 0; k < N; ++k) both[k] += w[k];
      EXPECT_TRUE(matricesNear(vl.tensions(both), t, 1e-10, 1e-10)) << s.name << ": " << vl.tensions(both).transpose() << " vs " << t.transpose();
      if (N == 2) {  // the closed form: t = e_12 . (f_1 - f_2) / 2 on the force rows
        const Eigen::Vector3d e = (g.grasps[1] - g.grasps[0]).normalized();
        double closed = 0;
        for (int r = 0; r < m; ++r) {
          const int row = g.task.rows[static_cast<size_t>(r)];
          if (row < 3) closed += e(row) * (both[0](r) - both[1](r)) / 2;
        }
        EXPECT_NEAR(vl.tensions(both)(0), closed, 1e-10) << s.name;
      }
    }
  }
}

TEST(VirtualLinkage, MinimumEffortWithCommandedTensionsMatchesAKktSolveAndIsOptimal) {
  RandomConfigurations rnd;
  for (const auto& s : loadShippedMultiArm()) {
    const Grasped g = at(s);
    const Eigen::Index m = g.task.size(), N = static_cast<Eigen::Index>(g.J.size());
    const VirtualLinkage vl(g.grasps, g.P, g.task);
    Eigen::VectorXd F(m);
    for (Eigen::Index i = 0; i < m; ++i) F(i) = rnd.uniform(-20, 20);
    const std::vector<SqueezePair> cmd = {SqueezePair{1, 0, 12.5}};  // either order names the member
    const auto split = minimumEffortDistribution(g.J, F, vl, cmd);
    Eigen::VectorXd sum = Eigen::VectorXd::Zero(m);
    for (const auto& f : split) sum += f;
    EXPECT_TRUE(matricesNear(sum, F, 1e-10, 1e-10)) << s.name;
    EXPECT_NEAR(vl.tensions(split)(static_cast<Eigen::Index>(vl.member(0, 1))), 12.5, 1e-9) << s.name;
    // Brute force: the stacked KKT system of min |B x|^2 s.t. [I ... I; R] x = [F; t].
    Eigen::Index nJ = 0;
    for (const auto& J : g.J) nJ += J.cols();
    Eigen::MatrixXd B = Eigen::MatrixXd::Zero(nJ, N * m), C = Eigen::MatrixXd::Zero(m + 1, N * m);
    Eigen::Index r = 0;
    for (Eigen::Index k = 0; k < N; ++k) {
      B.block(r, k * m, g.J[static_cast<size_t>(k)].cols(), m) = g.J[static_cast<size_t>(k)].transpose();
      r += g.J[static_cast<size_t>(k)].cols();
      C.block(0, k * m, m, m) = Eigen::MatrixXd::Identity(m, m);
    }
    C.bottomRows(1) = vl.tensionReader({vl.member(0, 1)});
    const Eigen::Index c = C.rows();
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(N * m + c, N * m + c);
    K.topLeftCorner(N * m, N * m) = 2 * B.transpose() * B;
    K.topRightCorner(N * m, c) = C.transpose();
    K.bottomLeftCorner(c, N * m) = C;
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(N * m + c);
    rhs.segment(N * m, m) = F;
    rhs(N * m + m) = 12.5;
    const Eigen::VectorXd x = K.fullPivLu().solve(rhs);
    EXPECT_TRUE(matricesNear(stack(split), x.head(N * m), 1e-8, 1e-9)) << s.name;
    // Optimal among the feasible: a rigid redistribution with zero net (it keeps every
    // tension) or a free member's tension (three arms) costs more.
    auto rigid = rigidDistribution(g, rnd);
    Eigen::VectorXd rnet = Eigen::VectorXd::Zero(m);
    for (const auto& f : rigid) rnet += f;
    for (auto& f : rigid) f -= rnet / static_cast<double>(N);  // zero net, still no tension
    std::vector<Eigen::VectorXd> moved = split;
    for (size_t k = 0; k < moved.size(); ++k) moved[k] += 1e-2 * rigid[k];
    EXPECT_NEAR(vl.tensions(moved)(static_cast<Eigen::Index>(vl.member(0, 1))), 12.5, 1e-9) << s.name;
    EXPECT_LT(effort(g, split), effort(g, moved)) << s.name;
    if (N == 3) {
      std::vector<Eigen::VectorXd> other = split;
      const auto w = internalWrenches(g.grasps, g.P, {SqueezePair{1, 2, 0.5}}, g.task);
      for (size_t k = 0; k < other.size(); ++k) other[k] += w[k];
      EXPECT_LT(effort(g, split), effort(g, other)) << s.name;
    }
    // The equal split with its tension set: same net, the commanded tension.
    std::vector<Eigen::VectorXd> equal(g.J.size(), F / static_cast<double>(N));
    vl.setTensions(equal, cmd);
    Eigen::VectorXd esum = Eigen::VectorXd::Zero(m);
    for (const auto& f : equal) esum += f;
    EXPECT_TRUE(matricesNear(esum, F, 1e-10, 1e-10)) << s.name;
    EXPECT_NEAR(vl.tensions(equal)(static_cast<Eigen::Index>(vl.member(0, 1))), 12.5, 1e-9) << s.name;
    EXPECT_LT(effort(g, split), effort(g, equal)) << s.name;
  }
}

TEST(VirtualLinkage, BadInputIsRejected) {
  const Grasped g = at(findShippedMultiArm("two_planar_3r"));
  EXPECT_THROW(internalWrenches(g.grasps, g.P, {SqueezePair{0, 0, 1.0}}, g.task), std::invalid_argument);
  EXPECT_THROW(internalWrenches(g.grasps, g.P, {SqueezePair{0, 5, 1.0}}, g.task), std::invalid_argument);
  EXPECT_THROW(minimumEffortDistribution({g.J[0]}, Eigen::VectorXd::Zero(3)), std::invalid_argument);
  EXPECT_THROW(minimumEffortDistribution(g.J, Eigen::VectorXd::Zero(4)), std::invalid_argument);
  EXPECT_THROW(VirtualLinkage({g.grasps[0]}, g.P, g.task), std::invalid_argument);
  EXPECT_THROW(VirtualLinkage({g.grasps[0], g.grasps[0]}, g.P, g.task), std::invalid_argument);
  EXPECT_THROW(VirtualLinkage(g.grasps, g.P, TaskSelection::orientation()), std::invalid_argument);
  const VirtualLinkage vl(g.grasps, g.P, g.task);
  EXPECT_THROW(vl.member(0, 2), std::invalid_argument);
  EXPECT_THROW(minimumEffortDistribution(g.J, Eigen::VectorXd::Ones(3), vl, {SqueezePair{0, 1, 1.0}, SqueezePair{1, 0, 2.0}}),
               std::invalid_argument);
  EXPECT_THROW(vl.tensions({Eigen::VectorXd::Zero(3)}), std::invalid_argument);
  // A singular arm at its grasp: W = J J^T is not invertible.
  std::vector<Eigen::MatrixXd> J = g.J;
  J[1].row(2) = J[1].row(0);
  EXPECT_THROW(minimumEffortDistribution(J, Eigen::VectorXd::Ones(3)), std::invalid_argument);
}

}  // namespace
}  // namespace opspace::test
