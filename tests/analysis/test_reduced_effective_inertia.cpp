// Theorem 2 (analysis/reduced_effective_inertia) on every shipped macro/mini system:
//   eq. 29 and the Loewner order at seeded random configurations, including minis at and near
//   their singularities;
//   the closed form of the difference against the direct difference, and the mini-alone
//   matrix against a separate model of the mini welded at the mount pose (two routes);
//   the equality case: exact (to round-off) for the purely prismatic system, strict otherwise,
//   and along a single direction exactly when u^T Jt_M = 0;
//   the general statement (smallest distal spanning set).

#include <Simbody.h>
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/Cholesky>
#include <iostream>

#include <opspace/systems/macro_mini_systems.hpp>
#include <opspace/analysis/reduced_effective_inertia.hpp>
#include <opspace/systems/shipped_robots.hpp>
#include <opspace/dynamics/task_jacobian.hpp>
#include "support/matrix_compare.hpp"
#include "support/model_state.hpp"
#include "support/random_configurations.hpp"

namespace opspace::test {
namespace {

ReducedInertiaCheck checkAt(const MacroMiniModel& mm, const Eigen::VectorXd& q) {
  const OperationalSpaceModel osm = osmAt(*mm.model, stateAt(*mm.model, q), mm.shipped.operationalPoint());
  return checkReducedInertia(osm.joint.A, osm.task.J, mm.partition.macro, mm.partition.mini);
}

TEST(Theorem2, HoldsAtRandomConfigurationsOfEveryShippedSystem) {
  for (const auto& shipped : loadShippedMacroMini()) {
    const MacroMiniModel mm = loadMacroMini(shipped);
    RandomConfigurations rnd;
    double worst = 1, worst_closed = 0;
    for (int k = 0; k < 300; ++k) {
      const ReducedInertiaCheck c = checkAt(mm, rnd.q(*mm.model));
      ASSERT_TRUE(c.holds) << shipped.name << " loewner " << c.loewner_min << " tol " << c.tolerance;
      EXPECT_LE(c.closed_form_residual, 1e3 * c.tolerance + 1e-12) << shipped.name;
      for (Eigen::Index i = 0; i < c.mu.size(); ++i) EXPECT_GE(c.mu(i), c.mu_mini(i) - c.tolerance);
      worst = std::min(worst, c.worst_margin);
      worst_closed = std::max(worst_closed, c.closed_form_residual);
    }
    std::cout << shipped.name << ": smallest relative margin " << worst << ", closed-form residual " << worst_closed << "\n";
  }
}

TEST(Theorem2, HoldsWhenTheMiniIsAtOrNearItsSingularity) {
  // The planar minis stretched (q_mini2 = q_mini3 = 0) or folded nearly so; the spatial mini
  // stretched (q_mini3 = 0). The inverse form stays defined; the mini's Lambda is infinite
  // along the lost direction, so the bound there is trivially strict.
  for (const char* name : {"planar_3r_on_3r", "planar_3r_on_xy", "spatial_3r_on_puma"}) {
    const MacroMiniModel mm = loadMacroMini(findShippedMacroMini(name));
    RandomConfigurations rnd;
    for (double offset : {0.0, 1e-8, 1e-5, 1e-3}) {
      for (int k = 0; k < 20; ++k) {
        Eigen::VectorXd q = rnd.q(*mm.model);
        const std::vector<int>& mini = mm.partition.mini;
        q(mini[mini.size() - 1]) = offset;
        if (std::string(name) != "spatial_3r_on_puma") q(mini[1]) = offset;
        const ReducedInertiaCheck c = checkAt(mm, q);
        EXPECT_TRUE(c.holds) << name << " offset " << offset;
        if (offset == 0.0) {
          EXPECT_TRUE(c.mini_singular) << name;
        }
      }
    }
  }
}

TEST(Theorem2, MiniAloneFromASeparateModelMatchesTheBlockFormula) {
  for (const auto& shipped : loadShippedMacroMini()) {
    const MacroMiniModel mm = loadMacroMini(shipped);
    RandomConfigurations rnd;
    for (int k = 0; k < 5; ++k) {
      const Eigen::VectorXd q = rnd.q(*mm.model);
      const MiniAlone alone = miniAloneAt(mm, q);
      const OperationalSpaceModel mini = osmAt(alone.model, stateAt(alone.model, alone.q), shipped.miniPoint());
      const ReducedInertiaCheck c = checkAt(mm, q);
      EXPECT_TRUE(matricesNear(c.Lambda_mini_inv, mini.Lambda_inv, 1e-11, 1e-13)) << shipped.name;
    }
  }
}

TEST(Theorem2, EqualityExactlyForThePrismaticSystemAndAlongDirectionsTheFreeMiniIsolates) {
  // Purely prismatic: Jt_M = 0 identically, so Lambda = Lambda_m to round-off.
  const MacroMiniModel xy = loadMacroMini(findShippedMacroMini("xy_on_xy"));
  RandomConfigurations rnd;
  for (int k = 0; k < 50; ++k) {
    const ReducedInertiaCheck c = checkAt(xy, rnd.q(*xy.model));
    EXPECT_LT(c.free_mini_jacobian_norm, 1e-14);
    EXPECT_TRUE(matricesNear(c.Lambda_inv, c.Lambda_mini_inv, 1e-14, 1e-15));
    EXPECT_LT(c.relative_margin.cwiseAbs().maxCoeff(), 1e-13);
  }
  // Closed form for the prismatic pair, a third route: with the mini's carriages (0.8, 0.5 kg)
  // the effective masses are 1.3 kg along x and 0.5 kg along y, whatever the macro's masses.
  const ReducedInertiaCheck c = checkAt(xy, xy.shipped.nominal_q);
  EXPECT_NEAR(effectiveMass(c.Lambda_inv, Eigen::Vector2d(1, 0)), 1.3, 1e-12);
  EXPECT_NEAR(effectiveMass(c.Lambda_inv, Eigen::Vector2d(0, 1)), 0.5, 1e-12);
  EXPECT_NEAR(effectiveMass(c.Lambda_macro_inv, Eigen::Vector2d(1, 0)), 40 + 25 + 1.3, 1e-10);  // mini locked
  // A revolute mini on the same prismatic macro: strict, and the margin vanishes along u
  // exactly when u^T Jt_M = 0 (checked through the closed form: u^T (Lambda^-1 - Lambda_m^-1) u).
  const MacroMiniModel r3 = loadMacroMini(findShippedMacroMini("planar_3r_on_xy"));
  for (int k = 0; k < 50; ++k) {
    const ReducedInertiaCheck s = checkAt(r3, rnd.q(*r3.model));
    EXPECT_GT(s.free_mini_jacobian_norm, 1e-6);
    EXPECT_GT(s.relative_margin.maxCoeff(), 1e-6);
    const Eigen::MatrixXd D = s.Lambda_inv - s.Lambda_mini_inv;
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(D);
    const Eigen::VectorXd u = eig.eigenvectors().col(0);  // the least-separated direction
    EXPECT_NEAR(effectiveMass(s.Lambda_inv, u), 1.0 / (1.0 / effectiveMass(s.Lambda_mini_inv, u) + eig.eigenvalues()(0)), 1e-9);
  }
}

// Equality along single directions: u^T Jt_M = 0. A planar mini whose first joint is revolute
// is isolated from any mount rotation about that joint (the free joint transmits no torque), so
// Jt_M has rank <= 2 and one direction has exactly the mini's effective mass; a 2-DOF macro
// under a 3-D task leaves one too. The spatial mini on the PUMA has none: strict everywhere.
TEST(Theorem2, EqualityAlongExactlyTheDirectionsTheFreeMiniIsolates) {
  RandomConfigurations rnd;
  for (const char* name : {"planar_3r_on_3r", "planar_3r_on_xy", "spatial_3r_on_puma"}) {
    const MacroMiniModel mm = loadMacroMini(findShippedMacroMini(name));
    for (int k = 0; k < 30; ++k) {
      const ReducedInertiaCheck c = checkAt(mm, rnd.q(*mm.model));
      const Eigen::MatrixXd D = c.Lambda_inv - c.Lambda_mini_inv;
      const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (D + D.transpose()));
      const double scale = c.mu.maxCoeff();
      const Eigen::VectorXd u = eig.eigenvectors().col(0);
      if (std::string(name) == "spatial_3r_on_puma") {
        EXPECT_GT(eig.eigenvalues()(0), 1e-9 * scale) << name;
        continue;
      }
      EXPECT_LT(std::abs(eig.eigenvalues()(0)), 1e-12 * scale) << name;
      EXPECT_GT(eig.eigenvalues()(1), 1e-9 * scale) << name;  // and only one direction
      const double m_combined = effectiveMass(c.Lambda_inv, u), m_mini = effectiveMass(c.Lambda_mini_inv, u);
      EXPECT_NEAR(m_combined / m_mini, 1.0, 1e-10) << name;
    }
  }
}

// The mechanism behind the planar direction of equality, checked directly: the macro velocity
// that turns the mount about the mini's first joint, with no translation, is in the kernel of
// Jt_M = J_M - J_m A_mm^-1 A_mM (a free first joint keeps the mini still).
TEST(Theorem2, MountRotationAboutTheMinisFirstJointIsIsolated) {
  const MacroMiniModel mm = loadMacroMini(findShippedMacroMini("planar_3r_on_3r"));
  OperationalPoint mount;
  mount.link = mm.system.mount_link;
  mount.task = TaskSelection::planar();
  RandomConfigurations rnd;
  int checked = 0;
  for (int k = 0; k < 20; ++k) {
    const SimTK::State s = stateAt(*mm.model, rnd.q(*mm.model));
    const OperationalSpaceModel osm = osmAt(*mm.model, s, mm.shipped.operationalPoint());
    TaskKinematics tk;
    computeTaskKinematics(*mm.model, s, mount, tk);
    const Eigen::MatrixXd& A = osm.joint.A;
    const Eigen::MatrixXd J_mount = tk.J.leftCols(3);  // the mount moves with the macro only
    if (std::abs(J_mount.determinant()) < 1e-3) continue;
    ++checked;
    const Eigen::Vector3d qdot_M = J_mount.lu().solve(Eigen::Vector3d(0, 0, 1));
    const Eigen::MatrixXd Jt_M = osm.task.J.leftCols(3) -
                                 osm.task.J.rightCols(3) * A.bottomRightCorner(3, 3).llt().solve(A.bottomLeftCorner(3, 3));
    EXPECT_LT((Jt_M * qdot_M).norm(), 1e-12 * (1 + qdot_M.norm())) << (Jt_M * qdot_M).transpose();
    EXPECT_GT((osm.task.J.leftCols(3) * qdot_M).norm(), 1e-3);  // with the mini locked it does move
  }
  EXPECT_GE(checked, 10);
}

TEST(Theorem2, BoundedByTheSmallestDistalSetThatSpansTheTask) {
  // The general statement on the planar 3R-on-3R: the smallest distal set spanning the planar
  // task is the mini (joints 3-5), and every split at or before it bounds the inertia.
  const MacroMiniModel planar = loadMacroMini(findShippedMacroMini("planar_3r_on_3r"));
  RandomConfigurations rnd;
  for (int k = 0; k < 20; ++k) {
    const Eigen::VectorXd q = rnd.q(*planar.model);
    const OperationalSpaceModel osm = osmAt(*planar.model, stateAt(*planar.model, q), planar.shipped.operationalPoint());
    EXPECT_EQ(smallestDistalSpanningSet(osm.task.J), 3);
    // Every split at or before the distal set satisfies the bound (each one is a macro/mini split).
    for (int split = 1; split <= 3; ++split) {
      std::vector<int> macro, mini;
      for (int j = 0; j < 6; ++j) (j < split ? macro : mini).push_back(j);
      EXPECT_TRUE(checkReducedInertia(osm.joint.A, osm.task.J, macro, mini).holds) << "split " << split;
    }
  }
  EXPECT_THROW(checkReducedInertia(Eigen::MatrixXd::Identity(3, 3), Eigen::MatrixXd::Identity(2, 3), {0}, {0, 1}),
               std::invalid_argument);
  EXPECT_THROW(checkReducedInertia(Eigen::MatrixXd::Identity(3, 3), Eigen::MatrixXd::Identity(2, 3), {0}, {1}),
               std::invalid_argument);
}

}  // namespace
}  // namespace opspace::test
