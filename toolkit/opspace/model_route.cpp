#include "opspace/model_route.hpp"

#include <Simbody.h>

namespace opspace {

RoutedOperationalSpaceModel::RoutedOperationalSpaceModel(ModelRoute route) : route_(route) {}
RoutedOperationalSpaceModel::~RoutedOperationalSpaceModel() = default;
RoutedOperationalSpaceModel::RoutedOperationalSpaceModel(RoutedOperationalSpaceModel&&) noexcept = default;
RoutedOperationalSpaceModel& RoutedOperationalSpaceModel::operator=(RoutedOperationalSpaceModel&&) noexcept = default;

void RoutedOperationalSpaceModel::setRoute(ModelRoute route) {
  if (route != route_) {
    route_ = route;
    tried_ = false;
    kernel_.reset();
    workspace_.reset();
    reason_.clear();
  }
}

void RoutedOperationalSpaceModel::compute(const RobotModel& model, const OperationalPoint& point, const Eigen::VectorXd& q,
                                          const Eigen::VectorXd& qdot, const SimTK::State* state,
                                          const OperationalSpaceOptions& options, OperationalSpaceModel& out) {
  if (!tried_) {
    tried_ = true;
    if (route_ == ModelRoute::Kernel) {
      try {
        OperationalSpaceKernel k = OperationalSpaceKernel::compile(model, point);
        auto ws = std::make_unique<KernelWorkspace<kKernelLargeDof>>();
        k.prepare(*ws, options.relative_tolerance);
        kernel_ = std::move(k);
        workspace_ = std::move(ws);
      } catch (const std::invalid_argument& e) {
        reason_ = e.what();
      }
    } else {
      reason_ = "the Simbody route was asked for";
    }
  }
  if (kernel_) {
    computeOperationalSpaceModel(*kernel_, q, qdot, options, *workspace_, out);
    return;
  }
  if (!state) {
    if (!state_) state_ = std::make_unique<SimTK::State>(model.defaultState());
    model.setState(*state_, q, qdot);
    state = state_.get();
  }
  computeOperationalSpaceModel(model, *state, point, options, out);
}

std::string RoutedOperationalSpaceModel::inUse() const {
  if (!tried_) return route_ == ModelRoute::Kernel ? "kernel" : "simbody";
  return kernel_ ? "kernel" : "simbody";
}

}  // namespace opspace
