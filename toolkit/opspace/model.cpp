#include <opspace/model.hpp>
#include <opspace/io/detail/enum_names.hpp>

#include <optional>

#include <opspace/dynamics/operational_space_kernel.hpp>
#include <opspace/errors.hpp>

namespace opspace {

namespace {
constexpr detail::EnumName<ModelRoute> kRouteNames[] = {{ModelRoute::Kernel, "kernel"}, {ModelRoute::Simbody, "simbody"}};
}  // namespace

const char* toString(ModelRoute route) { return detail::nameOf(kRouteNames, route); }

ModelRoute parseModelRoute(const std::string& text) { return detail::parseName(kRouteNames, text, "model route"); }

struct Model::Impl {
  std::shared_ptr<const RobotModel> robot;
  std::vector<OperationalPoint> points;
  ModelRoute requested = ModelRoute::Kernel;
  std::vector<OperationalSpaceKernel> kernels;  ///< one per point; empty on the Simbody route
  std::string reason;
};

namespace {
std::shared_ptr<const Model::Impl> build(std::shared_ptr<const RobotModel> robot, std::vector<OperationalPoint> points,
                                         ModelRoute route);
}

Model::Model(std::shared_ptr<const Impl> impl) : impl_(std::move(impl)) {}

Model::Model(std::shared_ptr<const RobotModel> robot, std::vector<OperationalPoint> points, ModelRoute route)
    : impl_(build(std::move(robot), std::move(points), route)) {}

Model Model::fromUrdfFile(const std::string& path, std::vector<OperationalPoint> points, const ModelOptions& options,
                          ModelRoute route) {
  return Model(std::make_shared<const RobotModel>(RobotModel::fromUrdfFile(path, options)), std::move(points), route);
}

Model Model::fromUrdfString(const std::string& xml, const std::string& source, std::vector<OperationalPoint> points,
                            const ModelOptions& options, ModelRoute route) {
  return Model(std::make_shared<const RobotModel>(RobotModel::fromUrdfString(xml, source, options)), std::move(points),
               route);
}

Model Model::referencing(const RobotModel& robot, std::vector<OperationalPoint> points, ModelRoute route) {
  // An aliasing pointer with no owner: it never deletes the robot.
  return Model(std::shared_ptr<const RobotModel>(std::shared_ptr<const RobotModel>(), &robot), std::move(points), route);
}

Model Model::withRoute(ModelRoute route) const { return Model(impl_->robot, impl_->points, route); }
Model Model::withPoints(std::vector<OperationalPoint> points) const {
  return Model(impl_->robot, std::move(points), impl_->requested);
}

Model Model::withInertialEdit(const InertialEdit& edit) const {
  return Model(std::make_shared<const RobotModel>(impl_->robot->withInertialEdit(edit)), impl_->points, impl_->requested);
}

const RobotModel& Model::robot() const { return *impl_->robot; }
const std::shared_ptr<const RobotModel>& Model::sharedRobot() const { return impl_->robot; }
const std::string& Model::name() const { return impl_->robot->name(); }
int Model::nq() const { return impl_->robot->nq(); }
int Model::nv() const { return impl_->robot->nv(); }
int Model::pointCount() const { return static_cast<int>(impl_->points.size()); }
const std::vector<OperationalPoint>& Model::points() const { return impl_->points; }

const OperationalPoint& Model::point(int i) const {
  if (i < 0 || i >= pointCount())
    throw BadInput("model '" + name() + "': operational point " + std::to_string(i) + " does not exist (it has " +
                   std::to_string(pointCount()) + ")");
  return impl_->points[static_cast<size_t>(i)];
}

ModelRoute Model::requestedRoute() const { return impl_->requested; }
ModelRoute Model::route() const { return impl_->kernels.empty() ? ModelRoute::Simbody : ModelRoute::Kernel; }
const std::string& Model::fallbackReason() const { return impl_->reason; }

std::string Model::describeRoute() const {
  if (route() == ModelRoute::Kernel) return "kernel";
  return impl_->requested == ModelRoute::Simbody ? "simbody" : "simbody (" + impl_->reason + ")";
}

const OperationalSpaceKernel& Model::kernel(int i) const {
  if (impl_->kernels.empty()) throw Unsupported("model '" + name() + "' uses the Simbody route: " + impl_->reason);
  point(i);  // the index check
  return impl_->kernels[static_cast<size_t>(i)];
}

namespace {
std::shared_ptr<const Model::Impl> build(std::shared_ptr<const RobotModel> robot, std::vector<OperationalPoint> points,
                                         ModelRoute route) {
  if (!robot) throw BadInput("opspace::Model: no robot model given");
  if (points.empty()) throw BadInput("opspace::Model '" + robot->name() + "': at least one operational point is needed");
  auto impl = std::make_shared<Model::Impl>();
  for (const OperationalPoint& p : points) {
    if (!robot->hasLink(p.link))
      throw BadInput("opspace::Model '" + robot->name() + "': operational point on unknown link '" + p.link + "'");
    TaskSelection::fromRows(p.task.rows);  // throws BadInput on an empty, repeated or out-of-range selection
  }
  impl->robot = std::move(robot);
  impl->points = std::move(points);
  impl->requested = route;
  if (route == ModelRoute::Simbody) {
    impl->reason = "the Simbody route was asked for";
    return impl;
  }
  try {
    for (const OperationalPoint& p : impl->points) {
      OperationalSpaceKernel k = OperationalSpaceKernel::compile(*impl->robot, p);
      if (k.dof() > kKernelMaxDof)
        throw Unsupported("operational-space kernel: " + impl->robot->name() + " has " + std::to_string(k.dof()) +
                          " joints, more than the kernel's bound " + std::to_string(kKernelMaxDof));
      impl->kernels.push_back(std::move(k));
    }
  } catch (const Unsupported& e) {
    impl->kernels.clear();
    impl->reason = e.what();
  }
  return impl;
}
}  // namespace

}  // namespace opspace
