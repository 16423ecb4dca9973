// Singularity measures (issue #6, first part): the analytic factors of det J for the shipped
// robots against det J from the model's Jacobian at seeded random configurations, the SVD
// route's rank drop exactly at each analytic singularity, and the neighbourhoods (eq. 28).
// The closed forms live in systems/ and are found by the model's structure (#17): a renamed
// copy of a shipped URDF gets them, an edited one does not.

#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <regex>
#include <sstream>

#include <opspace/dynamics/singularity_measures.hpp>
#include <opspace/dynamics/task_jacobian.hpp>
#include <opspace/systems/shipped_robots.hpp>
#include <opspace/systems/shipped_singularities.hpp>
#include "support/matrix_compare.hpp"
#include "support/model_state.hpp"
#include "support/random_configurations.hpp"

namespace opspace::test {
namespace {

// A shipped robot's closed form, found as user code finds it: by the structure of the model
// loaded from its URDF (nullptr for a robot without one).
std::shared_ptr<const AnalyticSingularityModel> closedFormOf(const std::string& robot) {
  static std::map<std::string, std::shared_ptr<const AnalyticSingularityModel>> cache;
  auto it = cache.find(robot);
  if (it == cache.end())
    it = cache.emplace(robot, findAnalyticSingularities(RobotModel::fromUrdfFile(findShippedRobot(robot).urdf_path))).first;
  return it->second;
}
std::optional<AnalyticSingularities> analyticSingularities(const std::string& robot, const Eigen::VectorXd& q) {
  const auto m = closedFormOf(robot);
  if (!m) return std::nullopt;
  return m->evaluate(q);
}
SingularityFactor analyticFactor(const std::string& robot, const std::string& factor, const Eigen::VectorXd& q) {
  const auto m = closedFormOf(robot);
  if (!m) throw BadInput("no closed form for " + robot);
  return m->factor(factor, q);
}
bool analyticFactorsApply(const std::string& robot, const OperationalPoint& point) {
  const auto m = closedFormOf(robot);
  return m && m->appliesTo(point);
}

std::string readText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(Singularities, ClosedFormsAreFoundByStructureNotByName) {
  for (const std::string& name : shippedAnalyticSingularityNames()) EXPECT_NE(closedFormOf(name), nullptr) << name;
  EXPECT_EQ(closedFormOf("planar_3r"), nullptr);
  const std::string puma = readText(findShippedRobot("puma560").urdf_path);
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("opspace_structure_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  // A renamed copy (another file name and robot name) is the same arm: it gets the factors.
  const std::string renamed = std::regex_replace(puma, std::regex("<robot name=\"puma560\">"), "<robot name=\"my_arm\">");
  ASSERT_NE(renamed, puma);
  std::ofstream((dir / "my_arm.urdf").string()) << renamed;
  const auto found = findAnalyticSingularities(RobotModel::fromUrdfFile((dir / "my_arm.urdf").string()));
  ASSERT_NE(found, nullptr);
  EXPECT_EQ(found->robot(), "PUMA 560");
  // An edited copy under the shipped file name (a2 = 0.4318 -> 0.45) is another arm: the PUMA's
  // closed form would be wrong for it, and it is not given.
  const std::string edited = std::regex_replace(puma, std::regex("xyz=\"0.4318 0 -0.0934\""), "xyz=\"0.45 0 -0.0934\"");
  ASSERT_NE(edited, puma);
  std::filesystem::create_directories(dir / "edited");
  std::ofstream((dir / "edited" / "puma560.urdf").string()) << edited;
  EXPECT_EQ(findAnalyticSingularities(RobotModel::fromUrdfFile((dir / "edited" / "puma560.urdf").string())), nullptr);
  // A renamed joint is another description too.
  const std::string joint = std::regex_replace(puma, std::regex("name=\"joint3\""), "name=\"elbow_joint\"");
  ASSERT_NE(joint, puma);
  std::ofstream((dir / "joint.urdf").string()) << joint;
  EXPECT_EQ(findAnalyticSingularities(RobotModel::fromUrdfFile((dir / "joint.urdf").string())), nullptr);
  std::filesystem::remove_all(dir);
  EXPECT_THROW(shippedAnalyticSingularities("r2d2"), BadInput);
}

struct Case {
  const char* robot;
  const char* tip;
  const char* task;
  Eigen::Vector3d point;  // a 6-D det J does not depend on the point; a 2-D one does
};
void PrintTo(const Case& c, std::ostream* os) { *os << c.robot; }

class AnalyticFactors : public ::testing::TestWithParam<Case> {};

TEST_P(AnalyticFactors, ProductMatchesDetJ) {
  const Case c = GetParam();
  const opspace::ShippedRobot robot = findShippedRobot(c.robot);
  const RobotModel model = RobotModel::fromUrdfFile(robot.urdf_path);
  const OperationalPoint point = pointOn(c.tip, c.point, TaskSelection::parse(c.task));
  RandomConfigurations rnd;
  for (const Eigen::VectorXd& q : rnd.sweep(model, 30)) {
    const OperationalSpaceModel osm = osmAt(model, stateAt(model, q), point);
    const JacobianSvd svd = analyzeJacobian(osm.task.J);
    const auto a = analyticSingularities(c.robot, q);
    ASSERT_TRUE(a.has_value());
    double product = a->constant;
    for (const auto& f : a->factors) product *= f.value;
    const double scale = svd.sigma.prod();  // |det J| = product of the singular values
    EXPECT_NEAR(product, svd.measure, 1e-12 * std::max(1.0, scale)) << "q = " << q.transpose();
    EXPECT_NEAR(std::abs(product), scale, 1e-12 * std::max(1.0, scale));
  }
}

INSTANTIATE_TEST_SUITE_P(Shipped, AnalyticFactors,
                         ::testing::Values(Case{"puma560", "link6", "full", Eigen::Vector3d(0.01, -0.02, 0.05)},
                                           Case{"stanford_arm", "tool", "full", Eigen::Vector3d(0.01, -0.02, 0.05)},
                                           Case{"planar_2r", "tip", "vx,vy", Eigen::Vector3d::Zero()}),
                         [](const auto& p) { return std::string(p.param.robot); });

TEST(Singularities, EachPumaFactorDropsTheRankByOneAndIsDetectedByItsNeighbourhood) {
  const opspace::ShippedRobot robot = findShippedRobot("puma560");
  const RobotModel model = RobotModel::fromUrdfFile(robot.urdf_path);
  const OperationalPoint point = pointOn("link6");
  const Eigen::VectorXd nominal = robot.nominal_q;
  // Wrist: q5 = 0. Elbow: tan q3 = -d4 / a3. Shoulder: solve the factor for q2 by bisection.
  Eigen::VectorXd wrist = nominal, elbow = nominal, shoulder = nominal;
  wrist(4) = 0.0;
  elbow(2) = std::atan2(-0.4331, 0.0203) + M_PI;  // d4 c3 + a3 s3 = 0
  auto shoulder_factor = [&](double q2) {
    Eigen::VectorXd q = shoulder;
    q(1) = q2;
    return analyticSingularities("puma560", q)->factors[1].value;
  };
  double lo = -3.0, hi = 0.0;
  ASSERT_LT(shoulder_factor(lo) * shoulder_factor(hi), 0.0);
  for (int i = 0; i < 200; ++i) (shoulder_factor(lo) * shoulder_factor(0.5 * (lo + hi)) <= 0 ? hi : lo) = 0.5 * (lo + hi);
  shoulder(1) = 0.5 * (lo + hi);
  std::vector<std::string> names{"wrist", "elbow", "shoulder"};
  std::vector<Eigen::VectorXd> configurations{wrist, elbow, shoulder};
  for (size_t k = 0; k < names.size(); ++k) {
    const std::string& name = names[k];
    const Eigen::VectorXd& q = configurations[k];
    const auto a = analyticSingularities("puma560", q);
    for (const auto& f : a->factors) EXPECT_EQ(f.inside(), f.name == name) << name << " / " << f.name;
    const JacobianSvd svd = analyzeJacobian(osmAt(model, stateAt(model, q), point).task.J);
    EXPECT_EQ(svd.rank, 5) << name << " sigma " << svd.sigma.transpose();
  }
  const JacobianSvd regular = analyzeJacobian(osmAt(model, stateAt(model, nominal), point).task.J);
  EXPECT_EQ(regular.rank, 6);
  const auto at_nominal = analyticSingularities("puma560", nominal);
  for (const auto& f : at_nominal->factors) EXPECT_FALSE(f.inside()) << f.name;
  EXPECT_FALSE(analyticSingularities("planar_3r", Eigen::VectorXd::Zero(3)).has_value());
  EXPECT_THROW(analyticSingularities("puma560", Eigen::VectorXd::Zero(5)), std::invalid_argument);
  EXPECT_THROW(analyzeJacobian(Eigen::MatrixXd::Zero(7, 6)), std::invalid_argument);
}

TEST(Singularities, AnalyticGradientsMatchCentralDifferences) {
  for (const char* name : {"puma560", "stanford_arm", "planar_2r", "panda"}) {
    const RobotModel model = RobotModel::fromUrdfFile(findShippedRobot(name).urdf_path);
    RandomConfigurations rnd;
    for (const Eigen::VectorXd& q : rnd.sweep(model, 20)) {
      const auto a = analyticSingularities(name, q);
      ASSERT_TRUE(a.has_value());
      for (size_t i = 0; i < a->factors.size(); ++i) {
        const SingularityFactor& f = a->factors[i];
        ASSERT_EQ(f.gradient.size(), q.size());
        EXPECT_EQ(analyticFactor(name, f.name, q).value, f.value);
        for (Eigen::Index j = 0; j < q.size(); ++j) {
          const double h = 1e-6;
          Eigen::VectorXd qp = q, qm = q;
          qp(j) += h;
          qm(j) -= h;
          const double fd = (analyticSingularities(name, qp)->factors[i].value - analyticSingularities(name, qm)->factors[i].value) / (2 * h);
          EXPECT_NEAR(f.gradient(j), fd, 1e-8) << name << " " << f.name << " joint " << j;
        }
      }
    }
  }
  EXPECT_THROW(analyticFactor("puma560", "knee", Eigen::VectorXd::Zero(6)), std::invalid_argument);
  EXPECT_THROW(analyticFactor("planar_3r", "elbow", Eigen::VectorXd::Zero(3)), std::invalid_argument);
}

// The Panda's elbow factor against the SVD of the wrist point's 3-D Jacobian: the rank drops
// exactly where the factor vanishes (random other joints), and over a grid of q4 the smallest
// singular value is smallest there.
TEST(Singularities, PandaElbowFactorIsWhereTheWristPointJacobianLosesRank) {
  const RobotModel model = RobotModel::fromUrdfFile(findShippedRobot("panda").urdf_path);
  const OperationalPoint wrist = pointOn("panda_link5", Eigen::Vector3d::Zero(), TaskSelection::position());
  EXPECT_TRUE(analyticFactorsApply("panda", wrist));
  EXPECT_FALSE(analyticFactorsApply("panda", pointOn("panda_link8")));
  const double q4_star = std::atan2(-0.0825 * 0.7, 0.316 * 0.384 - 0.0825 * 0.0825);
  RandomConfigurations rnd;
  for (Eigen::VectorXd q : rnd.sweep(model, 20)) {
    const JacobianSvd regular = analyzeJacobian(osmAt(model, stateAt(model, q), wrist).task.J);
    const double s = analyticFactor("panda", "elbow", q).value;
    if (std::abs(s) > 0.02) {
      EXPECT_EQ(regular.rank, 3) << q.transpose();
    }
    q(3) = q4_star;
    EXPECT_NEAR(analyticFactor("panda", "elbow", q).value, 0.0, 1e-15);
    const JacobianSvd singular = analyzeJacobian(osmAt(model, stateAt(model, q), wrist).task.J);
    EXPECT_LT(singular.sigma(2), 1e-12 * singular.sigma(0)) << q.transpose();
    // The singular direction is along SW (S: the shoulder at (0, 0, 0.333) in the base).
    TaskKinematics tk;
    computeTaskKinematics(model, stateAt(model, q), wrist, tk);
    const Eigen::Vector3d sw = (tk.p_BP - Eigen::Vector3d(0, 0, 0.333)).normalized();
    EXPECT_NEAR(std::abs(singular.U.col(2).dot(sw)), 1.0, 1e-10);
  }
  Eigen::VectorXd q = findShippedRobot("panda").nominal_q;
  double best = 1e9, best_q4 = 0;
  for (int k = -200; k <= 200; ++k) {
    q(3) = q4_star + 1e-3 * k;
    const double smin = analyzeJacobian(osmAt(model, stateAt(model, q), wrist).task.J).sigma(2);
    if (smin < best) {
      best = smin;
      best_q4 = q(3);
    }
  }
  EXPECT_NEAR(best_q4, q4_star, 1e-3);
}

}  // namespace
}  // namespace opspace::test
