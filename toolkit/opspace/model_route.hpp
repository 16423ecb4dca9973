#pragma once
// The operational-space model of one point by the route a caller asks for (ModelRoute): the
// lean kernel (compiled once, at the first call, from the model it is given), or Simbody's
// operators. Where the kernel does not apply (a closed chain, mimic joints, more than
// kKernelLargeDof joints) it falls back to Simbody and says why. Used by the study engine, the
// operational-space controller and the dextrous-coordination controller, so that every caller
// chooses and reports its route the same way.

#include <memory>
#include <optional>
#include <string>

#include "model/robot_model.hpp"
#include "opspace/operational_space_kernel.hpp"
#include "opspace/operational_space_model.hpp"

namespace opspace {

/// Where a caller that can use either takes its operational-space model from: the kernel
/// (where it applies: open chains of up to kKernelLargeDof joints; else Simbody) or Simbody's
/// own operators. The studies and the controllers default to Kernel.
enum class ModelRoute { Kernel, Simbody };

class RoutedOperationalSpaceModel {
 public:
  explicit RoutedOperationalSpaceModel(ModelRoute route = ModelRoute::Kernel);
  ~RoutedOperationalSpaceModel();
  RoutedOperationalSpaceModel(RoutedOperationalSpaceModel&&) noexcept;
  RoutedOperationalSpaceModel& operator=(RoutedOperationalSpaceModel&&) noexcept;

  /// Takes effect at the next compute().
  void setRoute(ModelRoute route);
  ModelRoute route() const { return route_; }

  /// `out` at (q, qdot) of `model` (the same model, point and coordinates at every call). The
  /// Simbody route uses `state` when given (realized to Velocity at q, qdot), else a state of
  /// its own set from q and qdot.
  void compute(const RobotModel& model, const OperationalPoint& point, const Eigen::VectorXd& q, const Eigen::VectorXd& qdot,
               const SimTK::State* state, const OperationalSpaceOptions& options, OperationalSpaceModel& out);

  /// "kernel" or "simbody": the route of the last compute() (before any: the one asked for).
  std::string inUse() const;
  /// Why the Simbody route is used ("" when the kernel is).
  const std::string& fallbackReason() const { return reason_; }

 private:
  ModelRoute route_ = ModelRoute::Kernel;
  bool tried_ = false;
  std::optional<OperationalSpaceKernel> kernel_;
  std::unique_ptr<KernelWorkspace<kKernelLargeDof>> workspace_;
  std::unique_ptr<SimTK::State> state_;
  std::string reason_;
};

}  // namespace opspace
