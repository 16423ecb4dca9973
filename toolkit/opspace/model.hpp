#pragma once
// opspace::Model: what a robot and its tasks *are*, immutable and shared by any number of
// threads (Pinocchio's Model/Data split). Its partner is opspace::Data (<opspace/data.hpp>), one
// per thread, and the algorithms are free functions (<opspace/compute.hpp>):
//
//   const opspace::Model model = opspace::Model::fromUrdfFile("arm.urdf", {point});
//   opspace::Data data(model);
//   opspace::compute(model, data, q, qdot);          // Lambda, mu, p, Jbar, N^T of each point
//   const opspace::OperationalSpaceModel& r = data.result(0);
//
// A Model holds the Simbody system of record (RobotModel) and, where it applies, the lean kernel
// compiled once per operational point (open chains of revolute, continuous, prismatic and fixed
// joints, up to kKernelLargeDof joints). Where it does not apply (a closed chain, mimic joints,
// floating or planar joints, more joints), it uses Simbody's operators and records why. Both
// routes give the same numbers to round-off (tests/opspace/test_model_api.cpp).

#include <memory>
#include <string>
#include <vector>

#include <opspace/dynamics/operational_point.hpp>
#include <opspace/model/robot_model.hpp>

namespace opspace {

class OperationalSpaceKernel;

/// Where the operational-space quantities come from: the lean kernel (where it applies; else
/// Simbody, with the reason recorded) or Simbody's own operators.
enum class ModelRoute { Kernel, Simbody };
const char* toString(ModelRoute route);
/// "kernel" | "simbody"; throws BadInput naming the text.
ModelRoute parseModelRoute(const std::string& text);

class Model {
 public:
  /// A model of `robot` with one task per operational point (at least one). `route` is the one
  /// asked for; route() says which is used. Throws BadInput for an unknown link or an empty list.
  Model(std::shared_ptr<const RobotModel> robot, std::vector<OperationalPoint> points,
        ModelRoute route = ModelRoute::Kernel);
  /// Loads a URDF file (throws ModelError naming the file, the line and the element).
  static Model fromUrdfFile(const std::string& path, std::vector<OperationalPoint> points,
                            const ModelOptions& options = {}, ModelRoute route = ModelRoute::Kernel);
  /// Loads URDF text; `source` names it in messages.
  static Model fromUrdfString(const std::string& xml, const std::string& source, std::vector<OperationalPoint> points,
                              const ModelOptions& options = {}, ModelRoute route = ModelRoute::Kernel);

  /// A Model of a robot the caller owns and keeps alive longer than the Model (and its Datas):
  /// nothing is copied. For a robot owned elsewhere (a simulation's, a controller's estimate).
  static Model referencing(const RobotModel& robot, std::vector<OperationalPoint> points,
                           ModelRoute route = ModelRoute::Kernel);

  /// The same robot and points by another route (cheap: the robot is shared).
  Model withRoute(ModelRoute route) const;
  /// The same robot with other operational points.
  Model withPoints(std::vector<OperationalPoint> points) const;
  /// The same points and requested route on the robot with its mass properties edited in memory
  /// (RobotModel::withInertialEdit: no URDF text is written or parsed). The kernel, where it
  /// applies, is compiled again from the edited robot.
  Model withInertialEdit(const InertialEdit& edit) const;

  const RobotModel& robot() const;
  const std::shared_ptr<const RobotModel>& sharedRobot() const;
  const std::string& name() const;
  int nq() const;
  int nv() const;

  int pointCount() const;
  const OperationalPoint& point(int i) const;  ///< throws BadInput for a bad index
  const std::vector<OperationalPoint>& points() const;

  ModelRoute requestedRoute() const;
  /// The route in use: Kernel only when the kernel compiled for every point.
  ModelRoute route() const;
  /// Why the Simbody route is used ("" on the kernel).
  const std::string& fallbackReason() const;
  /// "kernel" or "simbody" (with the reason when it is a fallback), as manifests record it.
  std::string describeRoute() const;
  /// The compiled kernel of point i; throws Unsupported on the Simbody route.
  const OperationalSpaceKernel& kernel(int i) const;

  /// True when both share one compiled model (the Data check).
  bool sameAs(const Model& other) const { return impl_ == other.impl_; }

  struct Impl;  ///< opaque

 private:
  explicit Model(std::shared_ptr<const Impl> impl);
  std::shared_ptr<const Impl> impl_;
  friend class Data;
};

}  // namespace opspace
