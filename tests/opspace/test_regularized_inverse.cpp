// The one vocabulary of regularised inverses (toolkit/opspace/dynamics/regularized_inverse):
// the text form, the errors, and each method's eigenvalue map against its definition; then the
// same choice drives the operational-space model and a hierarchy level to the same Lambda.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <opspace/control/task_hierarchy.hpp>
#include <opspace/dynamics/operational_space_model.hpp>
#include <opspace/dynamics/regularized_inverse.hpp>
#include <opspace/errors.hpp>

namespace opspace::test {
namespace {

TEST(RegularizedInverse, TextFormsAndErrors) {
  EXPECT_EQ(RegularizedInverse::parse("exact"), RegularizedInverse::exact());
  EXPECT_EQ(RegularizedInverse::parse("report"), RegularizedInverse::exact());
  EXPECT_EQ(RegularizedInverse::parse("truncate"), RegularizedInverse::truncate());
  EXPECT_EQ(RegularizedInverse::parse("truncate:1e-6"), RegularizedInverse::truncate(1e-6));
  EXPECT_EQ(RegularizedInverse::parse("damp"), RegularizedInverse::damp(1e-3));
  EXPECT_EQ(RegularizedInverse::parse("damp:0.02"), RegularizedInverse::damp(0.02));
  for (const auto& r : {RegularizedInverse::exact(), RegularizedInverse::truncate(), RegularizedInverse::truncate(1e-5),
                        RegularizedInverse::damp(0.25)})
    EXPECT_EQ(RegularizedInverse::parse(r.describe()), r) << r.describe();
  for (const char* bad : {"ignore", "damp:0", "damp:-1", "damp:x", "truncate:1e-3x", "exact:1", "damp:nan"})
    EXPECT_THROW(RegularizedInverse::parse(bad), BadInput) << bad;
}

TEST(RegularizedInverse, EachMethodIsItsDefinition) {
  const double l_max = 4.0, tol = 1e-8;
  for (const double l : {4.0, 1.0, 1e-3, 1e-9, 0.0}) {
    EXPECT_EQ(RegularizedInverse::exact().invert(l, l_max, tol), 1.0 / l);
    EXPECT_EQ(RegularizedInverse::truncate().invert(l, l_max, tol), l > tol * l_max ? 1.0 / l : 0.0);
    EXPECT_EQ(RegularizedInverse::truncate(1e-2).invert(l, l_max, tol), l > 1e-2 * l_max ? 1.0 / l : 0.0);
    const double rho = 0.1 * l_max;
    EXPECT_DOUBLE_EQ(RegularizedInverse::damp(0.1).invert(l, l_max, tol), l / (l * l + rho * rho));
  }
}

// The same choice gives the same Lambda in the operational-space model's singular branch and in a
// one-level hierarchy: both read it from the one vocabulary.
TEST(RegularizedInverse, ModelAndHierarchyAgree) {
  // A two-joint arm whose task Jacobian (3 x 2) has rank 2 < 3: Lambda^-1 is singular.
  JointSpaceDynamics d;
  d.A = (Eigen::Matrix2d() << 2.0, 0.3, 0.3, 1.0).finished();
  d.b = Eigen::Vector2d(0.1, -0.2);
  d.g = Eigen::Vector2d(1.0, 0.5);
  Eigen::MatrixXd J(3, 2);
  J << 1.0, 0.5, 0.2, 1.0, 0.7, 0.9;
  for (const auto& r : {RegularizedInverse::truncate(), RegularizedInverse::damp(0.05)}) {
    OperationalSpaceModel osm;
    osm.joint = d;
    osm.task.J = J;
    osm.task.Jdot_qdot = Eigen::Vector3d::Zero();
    OperationalSpaceOptions o;
    o.inverse = r;
    completeOperationalSpaceModel("two-joint", o, osm);
    ASSERT_TRUE(osm.singular);
    ASSERT_TRUE(osm.Lambda.has_value()) << r.describe();
    // The hierarchy's Lambda: its torque for a task force F* is J^T Lambda (F* - Jdot qdot - J A^-1 (0 - b - g)).
    HierarchyLevel level{"task", J, Eigen::Vector3d::Zero(), Eigen::Vector3d(0.3, -0.1, 0.2), r};
    const HierarchyResult h = composeHierarchy(d, {level});
    const Eigen::VectorXd qdd0 = d.A.llt().solve(-d.b - d.g);
    const Eigen::VectorXd expected = J.transpose() * *osm.Lambda * (level.xddot_star - J * qdd0);
    EXPECT_LT((h.tau - expected).cwiseAbs().maxCoeff(), 1e-12) << r.describe();
  }
}

}  // namespace
}  // namespace opspace::test
