// Zero heap allocations per kernel update and per servo step (issue #10), counted by replacing
// the global operator new of this test binary. The counter is checked to count (a vector
// allocation registers), so a zero is a measurement, not an absence of one.

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <vector>

#include <opspace/model/random_chain.hpp>
#include <opspace/io/detail/allocation_counter.hpp>
#include <opspace/dynamics/operational_space_kernel.hpp>
#include <opspace/systems/shipped_robots.hpp>
#include <opspace/compute.hpp>
#include <opspace/model.hpp>
#include <opspace/data.hpp>
#include "support/random_configurations.hpp"


namespace opspace::test {
namespace {

long allocationsDuring(const std::function<void()>& f) {
  const long before = opspace::allocation_counter::count().load();
  f();
  return opspace::allocation_counter::count().load() - before;
}

TEST(KernelAllocations, TheCounterCounts) {
  EXPECT_GE(allocationsDuring([] {
              std::vector<double> v(100);
              v[3] = 1;
              EXPECT_EQ(v[3], 1.0);
            }),
            1);
}

// Eigen's dynamic matrices allocate through std::malloc, not operator new: the counter must see
// them too, or a zero below would be a blind spot (the report path was one before #21).
TEST(KernelAllocations, TheCounterCountsEigenHeapStorage) {
  if (!opspace::allocation_counter::kCountsMalloc) GTEST_SKIP() << "sanitizer build: only operator new is counted";
  EXPECT_GE(allocationsDuring([] {
              Eigen::MatrixXd M = Eigen::MatrixXd::Identity(7, 7);
              EXPECT_EQ(M(6, 6), 1.0);
            }),
            1);
}

template <int MaxDof>
void expectNoAllocation(const RobotModel& model, const OperationalPoint& P, const std::string& what) {
  const OperationalSpaceKernel kernel = OperationalSpaceKernel::compile(model, P);
  auto ws = std::make_unique<KernelWorkspace<MaxDof>>();
  auto c = std::make_unique<ServoCoefficients<MaxDof>>();
  auto io = std::make_unique<ServoIO<MaxDof>>();
  kernel.prepare(*ws);
  kernel.prepare(*io);
  RandomConfigurations rnd;
  std::vector<Eigen::VectorXd> qs, qdots;
  for (int i = 0; i < 50; ++i) qs.push_back(rnd.q(model)), qdots.push_back(rnd.qdot(model));
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, 6, 6> Linv;
  EXPECT_EQ(allocationsDuring([&] {
              for (size_t i = 0; i < qs.size(); ++i) kernel.update(qs[i], qdots[i], *ws);
            }),
            0)
      << what << ": update";
  EXPECT_EQ(allocationsDuring([&] {
              for (size_t i = 0; i < qs.size(); ++i) kernel.updateCoefficients(qs[i], *ws, *c);
            }),
            0)
      << what << ": slow layer";
  EXPECT_EQ(allocationsDuring([&] {
              for (size_t i = 0; i < qs.size(); ++i) servo(*c, qdots[i], *io);
            }),
            0)
      << what << ": servo step";
  EXPECT_EQ(allocationsDuring([&] {
              for (size_t i = 0; i < qs.size(); ++i) kernel.inverseInertiaRecursive(qs[i], *ws, Linv);
            }),
            0)
      << what << ": articulated-body Lambda^-1";
  EXPECT_EQ(allocationsDuring([&] {
              for (size_t i = 0; i < qs.size(); ++i) kernel.lambdaInverse(qs[i], *ws);
            }),
            0)
      << what << ": Lambda^-1 alone";
  EXPECT_TRUE(ws->mu.allFinite() && io->Gamma.allFinite()) << what;
}

// The shipped robot's own operational point and task.
OperationalPoint shippedPoint(const ShippedRobot& robot) {
  OperationalPoint P;
  P.link = robot.tip;
  P.p_L = robot.point;
  P.task = TaskSelection::parse(robot.task);
  return P;
}

TEST(KernelAllocations, NoneInTheUpdateTheSlowLayerOrTheServoStep) {
  for (const std::string name : {"panda", "puma560", "planar_3r"}) {
    const ShippedRobot robot = findShippedRobot(name);
    const OperationalPoint P = shippedPoint(robot);
    const RobotModel model = RobotModel::fromUrdfFile(robot.urdf_path);
    expectNoAllocation<kKernelSmallDof>(model, P, name);
    expectNoAllocation<kKernelLargeDof>(model, P, name + " (MaxDof 16)");
  }
  std::mt19937 rng(11);
  OperationalPoint tip;
  tip.link = "tip";
  expectNoAllocation<kKernelLargeDof>(RobotModel::fromUrdfString(randomChainUrdf(12, rng), "chain12"), tip, "12-joint chain");
  // Beyond 16 joints (#21): the 64-joint workspace, sized once, on a 48-joint tree.
  RandomChainOptions tree;
  tree.branch_chance = 0.4;
  expectNoAllocation<kKernelMaxDof>(RobotModel::fromUrdfString(randomChainUrdf(48, rng, tree), "tree48"), tip, "48-joint tree");
}

// The whole report (#21): compute(model, data, q, qdot) fills everything inspect --json gives,
// eigenvalues and det(J J^T) included, with no heap allocation once Data has its sizes (the
// first call sizes the report's matrices). The counter sees Eigen's storage (test above).
TEST(KernelAllocations, NoneInTheReportOnceSized) {
  // The report's storage is Eigen's, which only the C layer of the counter sees.
  if (!opspace::allocation_counter::kCountsMalloc) GTEST_SKIP() << "sanitizer build: only operator new is counted";
  for (const std::string name : {"panda", "puma560", "planar_3r"}) {
    const ShippedRobot robot = findShippedRobot(name);
    const OperationalPoint P = shippedPoint(robot);
    const RobotModel robot_model = RobotModel::fromUrdfFile(robot.urdf_path);
    const Model model = Model::referencing(robot_model, {P});
    ASSERT_EQ(model.route(), ModelRoute::Kernel) << name;
    Data data(model);
    RandomConfigurations rnd;
    std::vector<Eigen::VectorXd> qs, qdots;
    for (int i = 0; i < 50; ++i) qs.push_back(rnd.q(robot_model)), qdots.push_back(rnd.qdot(robot_model));
    compute(model, data, qs[0], qdots[0]);
    int regular = 0;
    EXPECT_EQ(allocationsDuring([&] {
                for (size_t i = 0; i < qs.size(); ++i) {
                  compute(model, data, qs[i], qdots[i]);
                  regular += data.result(0).singular ? 0 : 1;
                }
              }),
              0)
        << name << ": compute (the report)";
    // Every state regular: a singular one takes the policy path, which resets the optional
    // results, and the next regular state sizes them again (documented in data.hpp).
    EXPECT_EQ(regular, 50) << name;
    EXPECT_TRUE(data.result(0).Lambda_inv_eigenvalues.allFinite()) << name;
  }
}

}  // namespace
}  // namespace opspace::test
