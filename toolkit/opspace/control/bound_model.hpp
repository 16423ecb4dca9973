#pragma once
// BoundModel: the opspace::Model (and its Data) of the robot a controller is asked to use at a
// tick; the controllers of toolkit/control hold one. The Model is rebuilt whenever the robot, the operational point or the
// route changes (an estimate model set after the first tick takes effect at the next one), so no
// stale kernel survives. The route in use and the reason of a fallback come from the Model.

#include <memory>
#include <optional>
#include <string>

#include <opspace/compute.hpp>

namespace opspace {

class BoundModel {
 public:
  void setRoute(ModelRoute route) {
    if (route != route_) model_.reset(), data_.reset();
    route_ = route;
  }
  ModelRoute requestedRoute() const { return route_; }

  /// The Model of `robot` (not owned: it must outlive the binding, as a simulated robot and a
  /// controller's estimate model do) with the one point `point`.
  const Model& bind(const RobotModel& robot, const OperationalPoint& point) {
    if (!model_ || &model_->robot() != &robot || !samePoint(model_->point(0), point)) {
      model_.emplace(Model::referencing(robot, {point}, route_));
      data_.emplace(*model_);
    }
    return *model_;
  }
  Data& data() { return *data_; }

  /// "kernel" or "simbody": the route of the bound model (before any: the one asked for).
  std::string inUse() const { return toString(model_ ? model_->route() : route_); }
  std::string fallbackReason() const { return model_ ? model_->fallbackReason() : std::string(); }

 private:
  static bool samePoint(const OperationalPoint& a, const OperationalPoint& b) {
    return a.link == b.link && a.p_L == b.p_L && a.R_BT == b.R_BT && a.task.rows == b.task.rows;
  }
  ModelRoute route_ = ModelRoute::Kernel;
  std::optional<Model> model_;
  std::optional<Data> data_;
};

}  // namespace opspace
