// libFuzzer target: the URDF loader and the model (docs/reliability.md "Fuzzing").
// Input: URDF text. A description that loads is computed at its default configuration and at
// a perturbed one, on the kernel route when it applies and on the Simbody route, at its last
// link; every result must be finite.

#include <Simbody.h>

#include <Eigen/Core>
#include <cmath>
#include <optional>

#include <opspace/compute.hpp>
#include <opspace/model.hpp>
#include <opspace/model/robot_model.hpp>

#include "fuzz_support.hpp"

namespace {

void checkFinite(const opspace::OperationalSpaceModel& r) {
  auto finite = [](const auto& m) { return m.allFinite(); };
  if (!finite(r.joint.A) || !finite(r.joint.b) || !finite(r.joint.g) || !finite(r.task.J) || !finite(r.Lambda_inv) ||
      !finite(r.Lambda_inv_eigenvalues) || (r.Lambda && !finite(*r.Lambda)) || (r.Jbar && !finite(*r.Jbar)) ||
      (r.mu && !finite(*r.mu)) || (r.p && !finite(*r.p)))
    opspace::fuzz::finding("compute returned a non-finite result");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > 1 << 16) return 0;
  const std::string xml(reinterpret_cast<const char*>(data), size);
  std::optional<opspace::RobotModel> robot;
  opspace::fuzz::expectOnlyOpspaceErrors("urdf", [&] { robot.emplace(opspace::RobotModel::fromUrdfString(xml, "fuzz.urdf")); });
  if (!robot || robot->nv() == 0 || robot->nv() > 32) return 0;
  opspace::OperationalPoint point;
  point.link = robot->linkNames().back();
  const Eigen::VectorXd q0 = robot->q(robot->defaultState());
  // Each route and configuration on its own: a Singular refusal on one must not hide the others.
  for (opspace::ModelRoute route : {opspace::ModelRoute::Kernel, opspace::ModelRoute::Simbody}) {
    for (double shift : {0.0, 0.3}) {
      opspace::fuzz::expectOnlyOpspaceErrors("model", [&] {
        const opspace::Model model = opspace::Model::referencing(*robot, {point}, route);
        opspace::Data d(model);
        const Eigen::VectorXd q = q0.array() + shift;
        const Eigen::VectorXd qdot = Eigen::VectorXd::Constant(robot->nv(), 0.5);
        opspace::compute(model, d, q, qdot);
        checkFinite(d.result());
      });
    }
  }
  return 0;
}
