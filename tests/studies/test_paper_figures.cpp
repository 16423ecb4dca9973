// The data of the paper report's reviewer figures (studies/opspace/studies/paper/figure_data.hpp)
// against routes of their own where there is one: the inertias against (J A^-1 J^T)^-1 formed
// here from Simbody's mass matrix and frame Jacobian, the drawn arm against the operational point,
// and Lambda_L against the closed form of the box. The sum of the parts is compared with the
// closed chain's Lambda_+, the analysis's second route (Simbody's constrained dynamics), as the
// figure draws them.

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Simbody.h>
#include <nlohmann/json.hpp>
#include <algorithm>
#include <vector>

#include <opspace/dynamics/joint_space_dynamics.hpp>
#include <opspace/dynamics/task_jacobian.hpp>
#include <opspace/studies/paper/figure_data.hpp>
#include <opspace/systems/multi_arm_systems.hpp>
#include <opspace/systems/shipped_robots.hpp>

namespace opspace::studies::paper {
namespace {

Eigen::MatrixXd matrix(const nlohmann::json& rows) {
  Eigen::MatrixXd M(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(rows[0].size()));
  for (Eigen::Index i = 0; i < M.rows(); ++i)
    for (Eigen::Index j = 0; j < M.cols(); ++j) M(i, j) = rows[static_cast<size_t>(i)][static_cast<size_t>(j)].get<double>();
  return M;
}

Eigen::Vector3d vec(const nlohmann::json& v) { return {v[0].get<double>(), v[1].get<double>(), v[2].get<double>()}; }

TEST(PaperFigures, EllipseDataIsTheInverseOfTheBlocksOfJAinvJT) {
  const nlohmann::json d = nlohmann::json::parse(ellipseFigureJson());
  ASSERT_EQ(d["robots"].size(), 2u);
  for (const auto& robot : d["robots"]) {
    const std::string name = robot["name"];
    SCOPED_TRACE(name);
    const RobotModel model = RobotModel::fromUrdfFile(findShippedRobot(name).urdf_path);
    OperationalPoint point;
    point.link = robot["point_link"];
    const bool planar = robot["plane"] == "xy";
    ASSERT_EQ(robot["configurations"].size(), 5u);
    std::vector<double> largest;
    for (const auto& c : robot["configurations"]) {
      Eigen::VectorXd q(model.nq());
      for (Eigen::Index i = 0; i < q.size(); ++i) q(i) = c["q"][static_cast<size_t>(i)].get<double>();
      SimTK::State s = model.defaultState();
      model.setState(s, q, Eigen::VectorXd::Zero(model.nv()));
      JointSpaceDynamics jd;
      computeJointSpaceDynamics(model, s, jd);
      TaskKinematics tk;
      computeTaskKinematics(model, s, point, tk);  // full 6-D J_o: rows [v; w]
      const Eigen::MatrixXd Li = tk.J_o * jd.A.partialPivLu().solve(tk.J_o.transpose());
      const Eigen::Index nv = planar ? 2 : 3;
      const Eigen::MatrixXd Lv = Li.topLeftCorner(nv, nv).inverse();
      const Eigen::MatrixXd given_v = matrix(c["Lambda_v"]);
      EXPECT_LT((given_v.topLeftCorner(nv, nv) - Lv).cwiseAbs().maxCoeff(), 1e-8 * Lv.cwiseAbs().maxCoeff());
      if (planar) {
        EXPECT_TRUE(c["Lambda_w"].is_null());
        EXPECT_EQ(given_v.row(2).cwiseAbs().maxCoeff() + given_v.col(2).cwiseAbs().maxCoeff(), 0.0);
      } else {
        const Eigen::MatrixXd Lw = Li.bottomRightCorner(3, 3).inverse();
        EXPECT_LT((matrix(c["Lambda_w"]) - Lw).cwiseAbs().maxCoeff(), 1e-8 * Lw.cwiseAbs().maxCoeff());
      }
      // The drawn arm ends where the ellipse is: some segment ends at the operational point.
      const Eigen::Vector3d p = vec(c["point"]);
      EXPECT_LT((p - tk.p_BP).norm(), 1e-12);
      double nearest = 1e9;
      for (const auto& seg : c["segments"]) nearest = std::min(nearest, (vec(seg[1]) - p).norm());
      EXPECT_LT(nearest, 1e-12);
      // sigma_min / sigma_max of the translational Jacobian.
      const Eigen::VectorXd sv = Eigen::JacobiSVD<Eigen::MatrixXd>(tk.J_o.topRows(nv)).singularValues();
      EXPECT_NEAR(c["sigma_ratio"].get<double>(), sv(sv.size() - 1) / sv(0), 1e-12);
      largest.push_back(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(Lv).eigenvalues().maxCoeff());
    }
    // The last configuration is the nearest to the stretched singularity: the largest mass of all.
    EXPECT_EQ(std::max_element(largest.begin(), largest.end()) - largest.begin(), 4);
    EXPECT_GT(largest.back(), 10.0);
  }
}

TEST(PaperFigures, Theorem3DataIsTheBoxsClosedFormAndSumsToTheClosedChain) {
  const nlohmann::json d = nlohmann::json::parse(theorem3FigureJson());
  const ShippedMultiArm shipped = findShippedMultiArm(d["system"]);
  const HeldObject& box = shipped.spec.object;
  // A uniform box at its centre in (x, y, theta): diag(m, m, m (a^2 + b^2) / 12).
  Eigen::Matrix3d L_box = Eigen::Matrix3d::Zero();
  L_box.diagonal() << box.mass, box.mass, box.mass * (box.size.x() * box.size.x() + box.size.y() * box.size.y()) / 12.0;
  ASSERT_EQ(box.point.norm(), 0.0) << "the closed form above is at the centre";
  EXPECT_LT((matrix(d["Lambda_L"]) - L_box).cwiseAbs().maxCoeff(), 1e-12 * box.mass);
  Eigen::MatrixXd sum = matrix(d["Lambda_L"]);
  ASSERT_EQ(d["Lambda_arms"].size(), shipped.spec.arms.size());
  for (const auto& L : d["Lambda_arms"]) {
    const Eigen::MatrixXd Li = matrix(L);
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(Li).eigenvalues().minCoeff(), 0.0);
    sum += Li;
  }
  const Eigen::MatrixXd plus = matrix(d["Lambda_plus"]);
  EXPECT_LT((sum - plus).cwiseAbs().maxCoeff(), 1e-9 * plus.cwiseAbs().maxCoeff());
  EXPECT_LT((matrix(d["Lambda_sum"]) - sum).cwiseAbs().maxCoeff(), 1e-12 * plus.cwiseAbs().maxCoeff());
  EXPECT_LT(d["relative_difference"].get<double>(), 1e-9);
  // Without an arm the sum is not the closed chain's: the comparison can fail.
  EXPECT_GT((sum - matrix(d["Lambda_arms"][0]) - plus).cwiseAbs().maxCoeff(), 0.1 * plus.cwiseAbs().maxCoeff());
  // The box outline is centred on the operational point (the object's centre here).
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (size_t k = 0; k < 4; ++k) centre += 0.25 * vec(d["object_outline"][k]);
  EXPECT_LT((centre - vec(d["point"])).norm(), 1e-12);
}

}  // namespace
}  // namespace opspace::studies::paper
