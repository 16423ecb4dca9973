// Inertia near a singularity (analysis/singularity_analysis): approaching the PUMA's wrist
// singularity (q5 -> 0) and its elbow singularity (arm stretched, d4 c3 + a3 s3 -> 0), the
// effective mass along the singular direction grows like 1 / sigma_min^2, while the inertia
// orthogonal to it converges to finite values; exactly at the singularity it is computed too.

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include <opspace/systems/shipped_robots.hpp>
#include <opspace/analysis/singularity_analysis.hpp>
#include "support/model_state.hpp"

namespace opspace::test {
namespace {

void approach(const std::string& name, const std::string& tip, int joint, double at) {
  const opspace::ShippedRobot robot = findShippedRobot(name);
  const RobotModel model = RobotModel::fromUrdfFile(robot.urdf_path);
  const OperationalPoint point = pointOn(tip);
  OperationalSpaceOptions options;
  options.inverse = RegularizedInverse::damp(1e-3);
  Eigen::VectorXd q = robot.nominal_q;
  std::vector<SingularInertia> seq;
  const std::vector<double> dist = {1e-1, 1e-2, 1e-3, 1e-4};
  for (double d : dist) {
    q(joint) = at + d;
    seq.push_back(singularInertia(osmAt(model, stateAt(model, q), point, options)));
  }
  for (size_t k = 1; k < seq.size(); ++k) {
    EXPECT_GT(seq[k].m_singular, 50 * seq[k - 1].m_singular) << name;  // ~100x per decade
    EXPECT_TRUE(seq[k].lambda_perp_eigenvalues.allFinite());
    if (k >= 2) {
      // m_singular sigma_min^2 tends to a constant (u^T Lambda^-1 u ~ sigma_min^2 v^T A^-1 v).
      const double c0 = seq[k - 1].m_singular * std::pow(seq[k - 1].sigma_min, 2);
      const double c1 = seq[k].m_singular * std::pow(seq[k].sigma_min, 2);
      EXPECT_NEAR(c1 / c0, 1.0, 0.05) << name << " step " << k;
    }
  }
  // The orthogonal inertia converges: its successive changes shrink geometrically.
  std::vector<double> change;
  for (size_t k = 1; k < seq.size(); ++k)
    change.push_back((seq[k].lambda_perp_eigenvalues - seq[k - 1].lambda_perp_eigenvalues).cwiseAbs().maxCoeff());
  for (size_t k = 1; k < change.size(); ++k) EXPECT_LT(change[k], 0.3 * change[k - 1]) << name << " step " << k;
  // Exactly at the singularity: Lambda^-1 is still fine, m_singular is huge or infinite, the
  // orthogonal inertia is finite.
  q(joint) = at;
  const SingularInertia s = singularInertia(osmAt(model, stateAt(model, q), point, options));
  EXPECT_LT(s.rank, static_cast<int>(s.singular_direction.size()));
  EXPECT_TRUE(s.lambda_perp_eigenvalues.allFinite());
  EXPECT_TRUE(s.m_singular > 1e12 || std::isinf(s.m_singular)) << s.m_singular;
  std::cout << "[ " << name << " joint " << joint + 1 << ": m_singular " << seq.front().m_singular << " .. "
            << seq.back().m_singular << " (distance 1e-1 .. 1e-4); Lambda_perp eigenvalues at the singularity "
            << s.lambda_perp_eigenvalues.transpose() << " ]\n";
}

TEST(SingularInertia, PumaWrist) { approach("puma560", "link6", 4, 0.0); }
TEST(SingularInertia, PumaElbow) { approach("puma560", "link6", 2, std::atan2(-0.4331, 0.0203) + M_PI); }

}  // namespace
}  // namespace opspace::test
