#include <limits>
#include <opspace/model/robot_model.hpp>
#include <opspace/io/detail/enum_names.hpp>
#include <opspace/errors.hpp>

#include <Simbody.h>
#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <functional>
#include <fstream>
#include <map>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include <opspace/model/detail/simbody_eigen.hpp>
#include <opspace/model/detail/urdf_outline.hpp>

namespace opspace {

namespace {
constexpr detail::EnumName<JointType> kJointTypeNames[] = {
    {JointType::Revolute, "revolute"}, {JointType::Continuous, "continuous"}, {JointType::Prismatic, "prismatic"},
    {JointType::Fixed, "fixed"},       {JointType::Floating, "floating"},     {JointType::Planar, "planar"}};
}  // namespace

const char* toString(JointType t) { return detail::nameOf(kJointTypeNames, t); }

namespace detail {
/// A URDF description as parsed once: rebuilding a model with edited masses starts here.
struct ParsedUrdf {
  std::string source;
  UrdfOutline outline;
  urdf::ModelInterfaceSharedPtr urdf;
  std::vector<ModelWarning> warnings;
};
}  // namespace detail

bool InertialEdit::isIdentity() const {
  if (scale != 1.0) return false;
  for (const auto& ls : link_scales)
    if (ls.second != 1.0) return false;
  for (const auto& pm : point_masses)
    if (pm.mass != 0.0) return false;
  return true;
}

namespace {

/// Collects urdfdom's console messages so that a rejection can be explained in our error.
class CapturingHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR) last_error = text;
  }
  std::string last_error;
};

struct HandlerScope {
  explicit HandlerScope(console_bridge::OutputHandler* h) { console_bridge::useOutputHandler(h); }
  ~HandlerScope() { console_bridge::restorePreviousOutputHandler(); }
  HandlerScope(const HandlerScope&) = delete;
  HandlerScope& operator=(const HandlerScope&) = delete;
};

JointType jointType(int urdf_type) {
  switch (urdf_type) {
    case urdf::Joint::REVOLUTE: return JointType::Revolute;
    case urdf::Joint::CONTINUOUS: return JointType::Continuous;
    case urdf::Joint::PRISMATIC: return JointType::Prismatic;
    case urdf::Joint::FLOATING: return JointType::Floating;
    case urdf::Joint::PLANAR: return JointType::Planar;
    default: return JointType::Fixed;
  }
}

Eigen::Isometry3d toIsometry(const urdf::Pose& p) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z)
                   .normalized()
                   .toRotationMatrix();
  X.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  return X;
}

SimTK::Transform toSimTK(const Eigen::Isometry3d& X) {
  return SimTK::Transform(SimTK::Rotation(opspace::toSimTK(Eigen::Matrix3d(X.linear())), true),
                          opspace::toSimTK(Eigen::Vector3d(X.translation())));
}

/// Mass properties accumulated in one body frame: mass, first moment, inertia about the origin.
struct MassSum {
  double m = 0;
  Eigen::Vector3d mc = Eigen::Vector3d::Zero();
  Eigen::Matrix3d I_o = Eigen::Matrix3d::Zero();

  void add(const urdf::Inertial& in, const Eigen::Isometry3d& X_BL) {
    const Eigen::Isometry3d X_LI = toIsometry(in.origin);
    const Eigen::Matrix3d R_BI = X_BL.linear() * X_LI.linear();
    const Eigen::Vector3d c = X_BL * X_LI.translation();
    Eigen::Matrix3d I_I;
    I_I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
    I_I = nearestPhysicalInertia(I_I);  // the outline warned if this changes anything
    // Re-express the central inertia from the <inertial><origin> frame into the body frame,
    // then shift it from the COM to the body origin (parallel-axis theorem).
    const Eigen::Matrix3d I_c = R_BI * I_I * R_BI.transpose();
    I_o += I_c + in.mass * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
    mc += in.mass * c;
    m += in.mass;
  }
};

/// The joint stops of ModelOptions::joint_stops: one entry per limited coordinate, filled once
/// the system's indices are known (after realizeTopology, before any force is asked for).
struct StopTable {
  struct Entry {
    int q_sim, u_sim;
    double lower, upper, k, c;
  };
  std::vector<Entry> entries;
};

class JointStopElement final : public SimTK::Force::Custom::Implementation {
 public:
  explicit JointStopElement(std::shared_ptr<const StopTable> table) : table_(std::move(table)) {}
  void calcForce(const SimTK::State& state, SimTK::Vector_<SimTK::SpatialVec>&, SimTK::Vector_<SimTK::Vec3>&,
                 SimTK::Vector& mobility_forces) const override {
    const SimTK::Vector& q = state.getQ();
    const SimTK::Vector& u = state.getU();
    for (const auto& e : table_->entries) {
      const double x = q[e.q_sim], v = u[e.u_sim];
      if (x < e.lower) {
        const double d = e.lower - x;
        mobility_forces[e.u_sim] += std::max(0.0, e.k * d * (1.0 - e.c * v));
      } else if (x > e.upper) {
        const double d = x - e.upper;
        mobility_forces[e.u_sim] -= std::max(0.0, e.k * d * (1.0 + e.c * v));
      }
    }
  }
  SimTK::Real calcPotentialEnergy(const SimTK::State& state) const override {
    double energy = 0;
    for (const auto& e : table_->entries) {
      const double x = state.getQ()[e.q_sim];
      const double d = x < e.lower ? e.lower - x : x > e.upper ? x - e.upper : 0.0;
      energy += 0.5 * e.k * d * d;
    }
    return energy;
  }
  bool dependsOnlyOnPositions() const override { return false; }

 private:
  std::shared_ptr<const StopTable> table_;
};

}  // namespace

struct RobotModel::Impl {
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter{system};
  SimTK::GeneralForceSubsystem forces{system};
  std::unique_ptr<SimTK::Force::Gravity> gravity;
  std::unique_ptr<SimTK::Force::DiscreteForces> applied;

  std::string name, source;
  ModelOptions options;
  std::vector<ModelWarning> warnings;
  std::vector<JointInfo> joints;
  std::map<std::string, int> joint_index;
  std::map<std::string, LinkFrame> links;
  std::vector<std::string> link_order;
  std::vector<std::string> speed_names, coord_names;

  int nq = 0, nv = 0;
  // Independent coordinate k lives at Simbody q index q_sim[k]; likewise for speeds.
  std::vector<int> q_sim, u_sim;
  struct Mimic {
    int q_sim, u_sim;  // the mimic joint's Simbody indices
    int q_ref, u_ref;  // the reference joint's independent q and speed indices
    double k, c;
  };
  std::vector<Mimic> mimics;
  std::vector<std::pair<int, int>> quaternions;  // (independent q index of qw, 4) per free joint
  Eigen::MatrixXd S;
  SimTK::State default_state;
  int loop_welds = 0;
  std::shared_ptr<const detail::ParsedUrdf> parsed;  // shared by every edit of one description
  std::vector<InertialEdit> edits;
};

RobotModel::RobotModel(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RobotModel::RobotModel(RobotModel&&) noexcept = default;
RobotModel& RobotModel::operator=(RobotModel&&) noexcept = default;
RobotModel::~RobotModel() = default;

RobotModel RobotModel::fromUrdfFile(const std::string& path, const ModelOptions& options) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ModelError(path, 0, "", "cannot open the file");
  // Read at most 256 MiB: a robot description is far smaller, and a device such as /dev/zero
  // would otherwise be read until memory runs out.
  constexpr std::size_t kMaxBytes = std::size_t{256} << 20;
  std::string xml;
  char buffer[1 << 16];
  while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
    if (xml.size() + static_cast<std::size_t>(in.gcount()) > kMaxBytes)
      throw ModelError(path, 0, "", "the file is larger than 256 MiB; is it a robot description?");
    xml.append(buffer, static_cast<std::size_t>(in.gcount()));
  }
  return fromUrdfString(xml, path, options);
}

RobotModel RobotModel::fromUrdfString(const std::string& xml, const std::string& source,
                                      const ModelOptions& options) {
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(options.gravity(i)))
      throw ModelError(source, 0, "options", "gravity is not finite");
  auto parsed = std::make_shared<detail::ParsedUrdf>();
  parsed->source = source;
  parsed->outline = outlineUrdf(xml, source, &parsed->warnings);
  CapturingHandler handler;
  {
    HandlerScope scope(&handler);
    parsed->urdf = urdf::parseURDF(xml);
  }
  if (!parsed->urdf)
    throw ModelError(source, 0, "", "urdfdom rejected the document: " + handler.last_error);
  // The outline (tinyxml2) and urdfdom (TinyXML) must read every name alike; they do not for a
  // raw '&' or an unknown entity, and a name one of them cannot find would be a null element.
  const char* const differently =
      "urdfdom reads this name differently from the XML parser (a raw '&' or an unknown entity?); write '&amp;' for '&'";
  for (const auto& jn : parsed->outline.joint_order)
    if (!parsed->urdf->getJoint(jn))
      throw ModelError(source, parsed->outline.joint_line.at(jn), "<joint name=\"" + jn + "\">", differently);
  for (const auto& [ln, line] : parsed->outline.link_line)
    if (!parsed->urdf->getLink(ln)) throw ModelError(source, line, "<link name=\"" + ln + "\">", differently);
  for (const auto& jn : parsed->outline.joint_order)  // a <mimic> on a fixed joint: warned about, ignored
    if (const auto& j = parsed->urdf->joints_.at(jn); j->type == urdf::Joint::FIXED) j->mimic.reset();
  for (const auto& jn : parsed->outline.joint_order) {  // and the links each joint names
    const auto j = parsed->urdf->getJoint(jn);
    for (const std::string& l : {j->parent_link_name, j->child_link_name})
      if (!parsed->urdf->getLink(l) || !parsed->outline.link_line.count(l))
        throw ModelError(source, parsed->outline.joint_line.at(jn), "<joint name=\"" + jn + "\">",
                         "link '" + l + "': " + differently);
    if (j->mimic && !parsed->urdf->getJoint(j->mimic->joint_name))
      throw ModelError(source, parsed->outline.joint_line.at(jn), "<joint name=\"" + jn + "\">",
                       "mimic joint '" + j->mimic->joint_name + "': " + differently);
  }
  return build(std::move(parsed), options, {});
}

RobotModel RobotModel::withInertialEdit(const InertialEdit& edit) const {
  const detail::ParsedUrdf& P = *impl_->parsed;
  auto known = [&](const std::string& link) {
    const auto it = impl_->links.find(link);
    if (it == impl_->links.end()) {
      std::string links;
      for (const auto& l : impl_->link_order) links += (links.empty() ? "" : ", ") + l;
      throw BadInput(P.source + ": inertial edit: link '" + link + "' does not exist (links: " + links + ")");
    }
    if (it->second.body == 0)  // the root, or welded to it: its mass never moves, an edit would do nothing
      throw BadInput(P.source + ": inertial edit: link '" + link + "' is fixed to the base; its mass does not enter the dynamics");
  };
  auto positive = [&](double f, const std::string& what) {
    if (!(f > 0) || !std::isfinite(f))
      throw BadInput(P.source + ": inertial edit: " + what + " must be positive and finite, got " + std::to_string(f));
  };
  positive(edit.scale, "the mass scale");
  for (const auto& [link, f] : edit.link_scales) {
    known(link);
    positive(f, "the mass scale of link '" + link + "'");
  }
  for (const auto& pm : edit.point_masses) {
    known(pm.link);
    if (!(pm.mass >= 0) || !std::isfinite(pm.mass))
      throw BadInput(P.source + ": inertial edit: the point mass on link '" + pm.link + "' must be >= 0 and finite, got " +
                     std::to_string(pm.mass));
    if (!pm.p_L.allFinite())
      throw BadInput(P.source + ": inertial edit: the point of the mass on link '" + pm.link + "' is not finite");
  }
  std::vector<InertialEdit> edits = impl_->edits;
  edits.push_back(edit);
  return build(impl_->parsed, impl_->options, std::move(edits));
}

const std::vector<InertialEdit>& RobotModel::inertialEdits() const { return impl_->edits; }

RobotModel RobotModel::build(std::shared_ptr<const detail::ParsedUrdf> parsed, const ModelOptions& options,
                             std::vector<InertialEdit> edits) {
  auto impl = std::make_unique<Impl>();
  Impl& M = *impl;
  M.parsed = parsed;
  M.edits = std::move(edits);
  M.source = parsed->source;
  M.options = options;
  M.warnings = parsed->warnings;
  const std::string& source = parsed->source;
  const UrdfOutline& outline = parsed->outline;
  const urdf::ModelInterfaceSharedPtr& urdf = parsed->urdf;
  M.name = urdf->getName();

  // Child joints of each link, in document order.
  std::map<std::string, std::vector<urdf::JointConstSharedPtr>> children;
  for (const auto& jn : outline.joint_order) {
    auto j = urdf->getJoint(jn);
    children[j->parent_link_name].push_back(j);
  }
  const bool merge = options.fixed_joints == FixedJointPolicy::Merge;

  // A link's own <inertial> after the edits: each factor applied in turn, as a rewrite of the
  // URDF numbers would (the product of the factors could round differently).
  auto edited = [&M](const std::string& link, urdf::Inertial in) {
    auto times = [&in](double f) {
      in.mass *= f;
      in.ixx *= f;
      in.iyy *= f;
      in.izz *= f;
      in.ixy *= f;
      in.ixz *= f;
      in.iyz *= f;
    };
    for (const InertialEdit& e : M.edits) {
      times(e.scale);
      for (const auto& [l, f] : e.link_scales)
        if (l == link) times(f);
    }
    return in;
  };
  // Mass of a link plus (when merging) everything welded to it, in the link's frame; then the
  // point masses the edits weld to the link.
  std::function<void(const std::string&, const Eigen::Isometry3d&, MassSum&)> collect =
      [&](const std::string& link, const Eigen::Isometry3d& X_BL, MassSum& sum) {
        auto l = urdf->getLink(link);
        if (l->inertial) sum.add(edited(link, *l->inertial), X_BL);
        if (merge)
          for (const auto& j : children[link])
            if (j->type == urdf::Joint::FIXED)
              collect(j->child_link_name, X_BL * toIsometry(j->parent_to_joint_origin_transform), sum);
        for (const InertialEdit& e : M.edits)
          for (const auto& pm : e.point_masses) {
            if (pm.link != link || !(pm.mass > 0)) continue;
            urdf::Inertial sphere;  // a solid sphere: I = 2/5 m r^2 about its centre
            sphere.origin.position = urdf::Vector3(pm.p_L.x(), pm.p_L.y(), pm.p_L.z());
            sphere.mass = pm.mass;
            sphere.ixx = sphere.iyy = sphere.izz = 0.4 * pm.mass * kPointMassRadius * kPointMassRadius;
            sphere.ixy = sphere.ixz = sphere.iyz = 0.0;
            sum.add(sphere, X_BL);
          }
      };

  std::map<std::string, SimTK::MobilizedBody> joint_mobod;
  std::function<void(const std::string&, SimTK::MobilizedBody&, const Eigen::Isometry3d&)> build =
      [&](const std::string& link, SimTK::MobilizedBody& body, const Eigen::Isometry3d& X_BL) {
        LinkFrame lf;
        lf.body = static_cast<int>(body.getMobilizedBodyIndex());
        lf.R_BL = X_BL.linear();
        lf.p_BL = X_BL.translation();
        M.links[link] = lf;
        for (const auto& j : children[link]) {
          const Eigen::Isometry3d X_BJ = X_BL * toIsometry(j->parent_to_joint_origin_transform);
          const JointType type = jointType(j->type);
          if (type == JointType::Fixed && merge) {
            build(j->child_link_name, body, X_BJ);
            continue;
          }
          MassSum sum;
          collect(j->child_link_name, Eigen::Isometry3d::Identity(), sum);
          const SimTK::Vec3 com =
              sum.m > 0 ? opspace::toSimTK(Eigen::Vector3d(sum.mc / sum.m)) : SimTK::Vec3(0);
          SimTK::Body::Rigid rigid;
          try {
            const Eigen::Matrix3d& I = sum.I_o;
            const SimTK::MassProperties mp(sum.m, com,
                                           SimTK::Inertia(I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2)));
            // Simbody shifts the inertia back to the centre of mass when it builds the system;
            // a mass so far from its body's origin that the shift m |c|^2 dwarfs the central
            // moments loses them to round-off there, as a raw exception with no file or line.
            if (sum.m > 0) (void)mp.calcCentralInertia();
            rigid = SimTK::Body::Rigid(mp);
          } catch (const std::exception& e) {
            const std::string& child = j->child_link_name;
            throw ModelError(source, outline.link_line.at(child), "<link name=\"" + child + "\">",
                             "Simbody cannot represent this body's inertia about its origin: " +
                                 std::string(e.what()));
          }
          Eigen::Vector3d axis(j->axis.x, j->axis.y, j->axis.z);
          axis.normalize();
          const SimTK::UnitVec3 a(opspace::toSimTK(axis));
          const SimTK::Transform X_PJ = toSimTK(X_BJ);
          SimTK::MobilizedBody mob;
          switch (type) {
            case JointType::Revolute:
            case JointType::Continuous: {
              const SimTK::Transform R(SimTK::Rotation(a, SimTK::ZAxis));
              mob = SimTK::MobilizedBody::Pin(body, X_PJ * R, rigid, R);
              break;
            }
            case JointType::Prismatic: {
              const SimTK::Transform R(SimTK::Rotation(a, SimTK::XAxis));
              mob = SimTK::MobilizedBody::Slider(body, X_PJ * R, rigid, R);
              break;
            }
            case JointType::Planar: {
              // z along the axis and x as close as possible to the joint frame's x (its y when the
              // axis is x), so that for the usual axis = z the coordinates x, y are the joint
              // frame's own x and y.
              const bool along_x = std::abs(axis.x()) > 1.0 - 1e-9;
              const SimTK::Transform R(along_x ? SimTK::Rotation(a, SimTK::ZAxis, SimTK::Vec3(0, 1, 0), SimTK::XAxis)
                                               : SimTK::Rotation(a, SimTK::ZAxis, SimTK::Vec3(1, 0, 0), SimTK::XAxis));
              mob = SimTK::MobilizedBody::Planar(body, X_PJ * R, rigid, R);
              break;
            }
            case JointType::Floating:
              mob = SimTK::MobilizedBody::Free(body, X_PJ, rigid, SimTK::Transform());
              break;
            case JointType::Fixed:
              mob = SimTK::MobilizedBody::Weld(body, X_PJ, rigid, SimTK::Transform());
              break;
          }
          joint_mobod[j->name] = mob;
          build(j->child_link_name, mob, Eigen::Isometry3d::Identity());
        }
      };
  SimTK::MobilizedBody& ground = M.matter.updGround();
  build(outline.root_link, ground, Eigen::Isometry3d::Identity());

  // Link order = document order of <link> elements.
  {
    std::vector<std::pair<int, std::string>> order;
    for (const auto& [name, line] : outline.link_line) order.emplace_back(line, name);
    std::sort(order.begin(), order.end());
    for (const auto& o : order) M.link_order.push_back(o.second);
  }

  M.gravity = std::make_unique<SimTK::Force::Gravity>(M.forces, M.matter,
                                                      opspace::toSimTK(options.gravity));
  M.applied = std::make_unique<SimTK::Force::DiscreteForces>(M.forces, M.matter);

  // Mimic joints: f(q_ref, q_mimic) = k q_ref - q_mimic + c = 0.
  for (const auto& jn : outline.joint_order) {
    auto j = urdf->getJoint(jn);
    if (!j->mimic) continue;
    SimTK::Vector coef(3);
    coef[0] = j->mimic->multiplier;
    coef[1] = -1.0;
    coef[2] = j->mimic->offset;
    std::vector<SimTK::MobilizedBodyIndex> bodies = {
        joint_mobod.at(j->mimic->joint_name).getMobilizedBodyIndex(),
        joint_mobod.at(jn).getMobilizedBodyIndex()};
    std::vector<SimTK::MobilizerQIndex> coords = {SimTK::MobilizerQIndex(0),
                                                  SimTK::MobilizerQIndex(0)};
    SimTK::Constraint::CoordinateCoupler(M.matter, new SimTK::Function::Linear(coef), bodies,
                                         coords);
  }

  // Loop closures and extensions (force elements) need the link frames, which exist now.
  auto link_frame = [&M](const std::string& link) {
    auto it = M.links.find(link);
    if (it == M.links.end()) throw BadInput("unknown link '" + link + "'");
    return it->second;
  };
  for (const auto& w : options.loop_welds) {
    LinkFrame a, b;
    try {
      a = link_frame(w.link_a);
      b = link_frame(w.link_b);
    } catch (const std::invalid_argument& e) {
      throw ModelError(source, 0, "loop weld '" + w.name + "'", e.what());
    }
    if (a.body == b.body)
      throw ModelError(source, 0, "loop weld '" + w.name + "'", "both frames are on one rigid body");
    const SimTK::Transform X_BA(SimTK::Rotation(toSimTK(Eigen::Matrix3d(a.R_BL * w.R_a)), true),
                                toSimTK(Eigen::Vector3d(a.p_BL + a.R_BL * w.p_a)));
    const SimTK::Transform X_BB(SimTK::Rotation(toSimTK(Eigen::Matrix3d(b.R_BL * w.R_b)), true),
                                toSimTK(Eigen::Vector3d(b.p_BL + b.R_BL * w.p_b)));
    SimTK::Constraint::Weld(M.matter.updMobilizedBody(SimTK::MobilizedBodyIndex(a.body)), X_BA,
                            M.matter.updMobilizedBody(SimTK::MobilizedBodyIndex(b.body)), X_BB);
  }
  M.loop_welds = static_cast<int>(options.loop_welds.size());
  for (const auto& extend : options.extensions) extend(ModelBuild{M.matter, M.forces, link_frame});
  std::shared_ptr<StopTable> stops;
  if (options.joint_stops.enabled) {
    const JointStops& js = options.joint_stops;
    if (!(js.frequency > 0) || !std::isfinite(js.frequency) || !(js.dissipation >= 0) || !std::isfinite(js.dissipation))
      throw BadInput(source + ": joint stops: frequency must be finite and > 0, dissipation finite and >= 0");
    stops = std::make_shared<StopTable>();
    SimTK::Force::Custom(M.forces, new JointStopElement(stops));
  }

  M.system.realizeTopology();
  M.default_state = M.system.getDefaultState();
  M.system.realizeModel(M.default_state);

  // Joint table and the independent-coordinate maps, in document order.
  for (const auto& jn : outline.joint_order) {
    auto j = urdf->getJoint(jn);
    JointInfo info;
    info.name = jn;
    info.type = jointType(j->type);
    info.parent_link = j->parent_link_name;
    info.child_link = j->child_link_name;
    info.axis = Eigen::Vector3d(j->axis.x, j->axis.y, j->axis.z);
    if (info.axis.norm() > 0) info.axis.normalize();
    if (j->limits && (info.type == JointType::Revolute || info.type == JointType::Prismatic)) {
      info.lower = j->limits->lower;
      info.upper = j->limits->upper;
    }
    if (j->limits && j->limits->effort > 0) info.effort = j->limits->effort;
    if (j->limits && j->limits->velocity > 0) info.velocity = j->limits->velocity;
    if (j->mimic) {
      info.mimic_of = j->mimic->joint_name;
      info.mimic_multiplier = j->mimic->multiplier;
      info.mimic_offset = j->mimic->offset;
    }
    const bool movable = info.type != JointType::Fixed;
    if (movable && !info.mimic_of) {
      const SimTK::MobilizedBody& mob = joint_mobod.at(jn);
      const int q0 = mob.getFirstQIndex(M.default_state);
      const int u0 = mob.getFirstUIndex(M.default_state);
      info.nq = mob.getNumQ(M.default_state);
      info.nu = mob.getNumU(M.default_state);
      info.q_index = M.nq;
      info.u_index = M.nv;
      for (int k = 0; k < info.nq; ++k) M.q_sim.push_back(q0 + k);
      for (int k = 0; k < info.nu; ++k) M.u_sim.push_back(u0 + k);
      if (info.type == JointType::Floating) {
        M.quaternions.emplace_back(M.nq, 4);
        for (const char* s : {"qw", "qx", "qy", "qz", "x", "y", "z"}) M.coord_names.push_back(jn + "/" + s);
        for (const char* s : {"wx", "wy", "wz", "vx", "vy", "vz"}) M.speed_names.push_back(jn + "/" + s);
      } else if (info.type == JointType::Planar) {
        for (const char* s : {"theta", "x", "y"}) {
          M.coord_names.push_back(jn + "/" + s);
          M.speed_names.push_back(jn + "/" + s);
        }
      } else {
        M.coord_names.push_back(jn);
        M.speed_names.push_back(jn);
      }
      M.nq += info.nq;
      M.nv += info.nu;
    }
    M.joint_index[jn] = static_cast<int>(M.joints.size());
    M.joints.push_back(info);
  }
  for (const auto& info : M.joints) {
    if (!info.mimic_of) continue;
    const SimTK::MobilizedBody& mob = joint_mobod.at(info.name);
    const JointInfo& ref = M.joints[M.joint_index.at(*info.mimic_of)];
    M.mimics.push_back({mob.getFirstQIndex(M.default_state), mob.getFirstUIndex(M.default_state),
                        ref.q_index, ref.u_index, info.mimic_multiplier, info.mimic_offset});
  }
  M.S = Eigen::MatrixXd::Zero(M.system.getMatterSubsystem().getNumMobilities(), M.nv);
  for (int k = 0; k < M.nv; ++k) M.S(M.u_sim[k], k) = 1.0;
  for (const auto& mm : M.mimics) M.S(mm.u_sim, mm.u_ref) = mm.k;
  if (stops) {  // the stops' stiffness from each joint's own inertia at q = 0
    SimTK::State s0 = M.default_state;
    M.system.realize(s0, SimTK::Stage::Position);
    SimTK::Matrix Msim;
    M.matter.calcM(s0, Msim);
    const double w2 = options.joint_stops.frequency * options.joint_stops.frequency;
    for (const auto& info : M.joints) {
      if (info.mimic_of || info.nq != 1 || info.nu != 1) continue;
      if (!std::isfinite(info.lower) && !std::isfinite(info.upper)) continue;
      const int qs = M.q_sim[static_cast<size_t>(info.q_index)], us = M.u_sim[static_cast<size_t>(info.u_index)];
      stops->entries.push_back({qs, us, info.lower, info.upper, w2 * Msim(us, us), options.joint_stops.dissipation});
    }
  }
  RobotModel model(std::move(impl));
  model.describeInertiaRepairs();
  return model;
}

// An inertia repair (nearestPhysicalInertia) changes a body's central inertia by dI and nothing
// else, so it changes A by dA = S^T J_w^T (R dI R^T) J_w S (J_w: the body's angular-velocity
// Jacobian). Each repair warning gets |dA|_F / |A|_F at q = 0 moved into the joint limits.
void RobotModel::describeInertiaRepairs() {
  Impl& M = *impl_;
  bool any = false;
  for (const auto& w : M.warnings) any = any || !w.link.empty();
  if (!any) return;
  Eigen::VectorXd q = Eigen::VectorXd::Zero(M.nq);
  const Eigen::VectorXd lo = lowerLimits(), hi = upperLimits();
  for (Eigen::Index i = 0; i < q.size(); ++i) q(i) = std::min(std::max(q(i), lo(i)), hi(i));
  for (const auto& [k, n] : M.quaternions) q(k) = 1.0;  // the identity orientation
  SimTK::State s = M.default_state;
  setState(s, q, Eigen::VectorXd::Zero(M.nv));
  M.system.realize(s, SimTK::Stage::Position);
  SimTK::Matrix Msim;
  M.matter.calcM(s, Msim);
  Eigen::MatrixXd Mfull(Msim.nrow(), Msim.ncol());
  for (int i = 0; i < Msim.nrow(); ++i)
    for (int j = 0; j < Msim.ncol(); ++j) Mfull(i, j) = Msim(i, j);
  const Eigen::MatrixXd A = M.S.transpose() * Mfull * M.S;
  for (auto& w : M.warnings) {
    if (w.link.empty() || !hasLink(w.link)) continue;
    const auto in = M.parsed->urdf->getLink(w.link)->inertial;
    if (!in) continue;
    Eigen::Matrix3d I_I;
    I_I << in->ixx, in->ixy, in->ixz, in->ixy, in->iyy, in->iyz, in->ixz, in->iyz, in->izz;
    for (const InertialEdit& e : M.edits) {  // the tensor as the model's body has it (build's `edited`)
      I_I *= e.scale;
      for (const auto& [l, f] : e.link_scales)
        if (l == w.link) I_I *= f;
    }
    const Eigen::Matrix3d dI_I = I_I - nearestPhysicalInertia(I_I);
    const LinkFrame f = linkFrame(w.link);
    const Eigen::Matrix3d R_BI = f.R_BL * toIsometry(in->origin).linear();
    const SimTK::MobilizedBody& body = M.matter.getMobilizedBody(SimTK::MobilizedBodyIndex(f.body));
    const Eigen::Matrix3d R_GB = toEigen(body.getBodyRotation(s));
    const Eigen::Matrix3d dI_G = R_GB * R_BI * dI_I * R_BI.transpose() * R_GB.transpose();
    SimTK::Matrix Jf;
    M.matter.calcFrameJacobian(s, body.getMobilizedBodyIndex(), SimTK::Vec3(0), Jf);  // rows [w; v], per Simbody speed
    Eigen::MatrixXd Jw(3, Jf.ncol());
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < Jf.ncol(); ++j) Jw(i, j) = Jf(i, j);
    const Eigen::MatrixXd Jws = Jw * M.S;
    const Eigen::MatrixXd dA = Jws.transpose() * dI_G * Jws;
    std::ostringstream os;
    os << "; at q = 0 (within the limits) this changes A by " << std::setprecision(3)
       << 100.0 * dA.norm() / std::max(A.norm(), 1e-300) << " % (|dA|_F / |A|_F)";
    w.problem += os.str();
  }
}

const std::string& RobotModel::name() const { return impl_->name; }
const std::string& RobotModel::source() const { return impl_->source; }
const std::vector<ModelWarning>& RobotModel::warnings() const { return impl_->warnings; }
const ModelOptions& RobotModel::options() const { return impl_->options; }
int RobotModel::nq() const { return impl_->nq; }
int RobotModel::nv() const { return impl_->nv; }
int RobotModel::nqSimbody() const { return impl_->default_state.getNQ(); }
int RobotModel::nuSimbody() const { return impl_->default_state.getNU(); }
const std::vector<JointInfo>& RobotModel::joints() const { return impl_->joints; }
const JointInfo& RobotModel::joint(const std::string& name) const {
  return impl_->joints.at(impl_->joint_index.at(name));
}
const std::vector<std::string>& RobotModel::speedNames() const { return impl_->speed_names; }
const std::vector<std::string>& RobotModel::coordinateNames() const { return impl_->coord_names; }

Eigen::VectorXd RobotModel::lowerLimits() const {
  Eigen::VectorXd lo = Eigen::VectorXd::Constant(nq(), -std::numeric_limits<double>::infinity());
  for (const auto& j : impl_->joints)
    if (j.nq == 1) lo(j.q_index) = j.lower;
  return lo;
}
Eigen::VectorXd RobotModel::upperLimits() const {
  Eigen::VectorXd hi = Eigen::VectorXd::Constant(nq(), std::numeric_limits<double>::infinity());
  for (const auto& j : impl_->joints)
    if (j.nq == 1) hi(j.q_index) = j.upper;
  return hi;
}

bool RobotModel::hasLink(const std::string& link) const { return impl_->links.count(link) > 0; }
LinkFrame RobotModel::linkFrame(const std::string& link) const {
  auto it = impl_->links.find(link);
  if (it == impl_->links.end()) {
    std::string known;
    for (const auto& l : impl_->link_order) known += (known.empty() ? "" : ", ") + l;
    throw BadInput("unknown link '" + link + "' (links: " + known + ")");
  }
  return it->second;
}
std::vector<std::string> RobotModel::linkNames() const { return impl_->link_order; }
const Eigen::MatrixXd& RobotModel::speedMap() const { return impl_->S; }
bool RobotModel::hasMimicJoints() const { return !impl_->mimics.empty(); }
const SimTK::MultibodySystem& RobotModel::system() const { return impl_->system; }
const SimTK::SimbodyMatterSubsystem& RobotModel::matter() const { return impl_->matter; }
int RobotModel::loopWeldCount() const { return impl_->loop_welds; }
SimTK::State RobotModel::defaultState() const { return impl_->default_state; }

Eigen::VectorXd RobotModel::normalizedQ(const Eigen::VectorXd& q) const {
  const Impl& M = *impl_;
  if (q.size() != M.nq)
    throw BadInput("q has " + std::to_string(q.size()) + " values; the model needs " + std::to_string(M.nq));
  if (!q.allFinite()) throw BadInput("q contains a non-finite value");
  Eigen::VectorXd qq = q;
  for (const auto& [k, n] : M.quaternions) {
    const double norm = qq.segment(k, n).norm();
    if (norm < 1e-12) throw BadInput("floating-joint quaternion is zero");
    qq.segment(k, n) /= norm;
  }
  return qq;
}

void RobotModel::setState(SimTK::State& s, const Eigen::VectorXd& q,
                          const Eigen::VectorXd& qdot) const {
  const Impl& M = *impl_;
  if (q.size() != M.nq)
    throw BadInput("q has " + std::to_string(q.size()) + " values; the model needs " +
                                std::to_string(M.nq));
  if (qdot.size() != M.nv)
    throw BadInput("qdot has " + std::to_string(qdot.size()) +
                                " values; the model needs " + std::to_string(M.nv));
  if (!qdot.allFinite()) throw BadInput("qdot contains a non-finite value");
  const Eigen::VectorXd qq = normalizedQ(q);
  SimTK::Vector& Q = s.updQ();
  SimTK::Vector& U = s.updU();
  Q = 0;
  U = 0;
  for (int k = 0; k < M.nq; ++k) Q[M.q_sim[k]] = qq(k);
  for (int k = 0; k < M.nv; ++k) U[M.u_sim[k]] = qdot(k);
  for (const auto& mm : M.mimics) {
    Q[mm.q_sim] = mm.k * qq(mm.q_ref) + mm.c;
  }
  const Eigen::VectorXd u_full = M.S * qdot;
  for (const auto& mm : M.mimics) U[mm.u_sim] = u_full(mm.u_sim);
  M.system.realize(s, SimTK::Stage::Velocity);
}

Eigen::VectorXd RobotModel::q(const SimTK::State& s) const {
  Eigen::VectorXd q(impl_->nq);
  for (int k = 0; k < impl_->nq; ++k) q(k) = s.getQ()[impl_->q_sim[k]];
  return q;
}
Eigen::VectorXd RobotModel::qdot(const SimTK::State& s) const {
  Eigen::VectorXd u(impl_->nv);
  for (int k = 0; k < impl_->nv; ++k) u(k) = s.getU()[impl_->u_sim[k]];
  return u;
}

Eigen::VectorXd RobotModel::qddot(const SimTK::State& s) const {
  Eigen::VectorXd a(impl_->nv);
  for (int k = 0; k < impl_->nv; ++k) a(k) = s.getUDot()[impl_->u_sim[k]];
  return a;
}

void RobotModel::setJointForces(SimTK::State& s, const Eigen::VectorXd& tau) const {
  if (tau.size() != impl_->nv)
    throw BadInput("tau has " + std::to_string(tau.size()) +
                                " values; the model needs " + std::to_string(impl_->nv));
  SimTK::Vector f(s.getNU(), 0.0);
  for (int k = 0; k < impl_->nv; ++k) f[impl_->u_sim[k]] = tau(k);
  impl_->applied->setAllMobilityForces(s, f);
}

void RobotModel::setLinkWrench(SimTK::State& s, const std::string& link, const Eigen::Vector3d& p_L,
                               const Eigen::Matrix<double, 6, 1>& wrench) const {
  if (!wrench.allFinite() || !p_L.allFinite()) throw BadInput("setLinkWrench: non-finite wrench or point");
  const LinkFrame f = linkFrame(link);
  if (f.body == 0) throw BadInput("setLinkWrench: link '" + link + "' is the base");
  const SimTK::MobilizedBody& body = impl_->matter.getMobilizedBody(SimTK::MobilizedBodyIndex(f.body));
  const Eigen::Vector3d p_B = f.R_BL * p_L + f.p_BL;  // the point in the body frame
  const SimTK::Rotation& R_GB = body.getBodyRotation(s);
  const SimTK::Vec3 r_G = R_GB * SimTK::Vec3(p_B(0), p_B(1), p_B(2));  // body origin to the point, in G
  const SimTK::Vec3 force(wrench(0), wrench(1), wrench(2)), moment(wrench(3), wrench(4), wrench(5));
  impl_->applied->setOneBodyForce(s, body, SimTK::SpatialVec(moment + r_G % force, force));
}

void RobotModel::clearLinkWrenches(SimTK::State& s) const { impl_->applied->clearAllBodyForces(s); }

}  // namespace opspace

namespace opspace {

std::vector<LinkVisual> RobotModel::visuals() const {
  std::vector<LinkVisual> out;
  const urdf::ModelInterface& U = *impl_->parsed->urdf;
  for (const std::string& name : impl_->link_order) {
    const urdf::LinkConstSharedPtr link = U.getLink(name);
    if (!link) continue;
    for (const urdf::VisualSharedPtr& v : link->visual_array) {
      if (!v || !v->geometry) continue;
      LinkVisual lv;
      lv.link = name;
      const Eigen::Isometry3d X = toIsometry(v->origin);
      lv.R_LV = X.linear();
      lv.p_LV = X.translation();
      switch (v->geometry->type) {
        case urdf::Geometry::BOX: {
          const auto& b = static_cast<const urdf::Box&>(*v->geometry);
          lv.shape = LinkVisual::Shape::Box;
          lv.size = Eigen::Vector3d(b.dim.x, b.dim.y, b.dim.z);
          break;
        }
        case urdf::Geometry::CYLINDER: {
          const auto& c = static_cast<const urdf::Cylinder&>(*v->geometry);
          lv.shape = LinkVisual::Shape::Cylinder;
          lv.size = Eigen::Vector3d(c.radius, c.length, 0);
          break;
        }
        case urdf::Geometry::SPHERE: {
          const auto& sp = static_cast<const urdf::Sphere&>(*v->geometry);
          lv.shape = LinkVisual::Shape::Sphere;
          lv.size = Eigen::Vector3d(sp.radius, 0, 0);
          break;
        }
        case urdf::Geometry::MESH: {
          const auto& m = static_cast<const urdf::Mesh&>(*v->geometry);
          lv.shape = LinkVisual::Shape::Mesh;
          lv.mesh = m.filename;
          lv.scale = Eigen::Vector3d(m.scale.x, m.scale.y, m.scale.z);
          break;
        }
        default: continue;
      }
      if (v->material) {
        const urdf::Color& c = v->material->color;
        lv.rgba = Eigen::Vector4d(static_cast<double>(c.r), static_cast<double>(c.g), static_cast<double>(c.b), static_cast<double>(c.a));
      }
      out.push_back(std::move(lv));
    }
  }
  return out;
}

std::vector<Eigen::Vector3d> RobotModel::jointOrigins() const {
  std::vector<Eigen::Vector3d> out;
  const urdf::ModelInterface& U = *impl_->parsed->urdf;
  for (const JointInfo& j : impl_->joints) {
    const urdf::JointConstSharedPtr uj = U.getJoint(j.name);
    out.push_back(uj ? Eigen::Vector3d(toIsometry(uj->parent_to_joint_origin_transform).translation()) : Eigen::Vector3d::Zero());
  }
  return out;
}

std::vector<std::pair<Eigen::Matrix3d, Eigen::Vector3d>> RobotModel::linkPoses(const Eigen::VectorXd& q) const {
  const Eigen::VectorXd qn = normalizedQ(q);  // throws BadInput for a wrong size or a non-finite value
  SimTK::State s = defaultState();
  setState(s, qn, Eigen::VectorXd::Zero(nv()));
  impl_->system.realize(s, SimTK::Stage::Position);
  std::vector<std::pair<Eigen::Matrix3d, Eigen::Vector3d>> out;
  out.reserve(impl_->link_order.size());
  for (const std::string& name : impl_->link_order) {
    const LinkFrame& f = impl_->links.at(name);
    const SimTK::Transform& X_GB = impl_->matter.getMobilizedBody(SimTK::MobilizedBodyIndex(f.body)).getBodyTransform(s);
    Eigen::Matrix3d R_GB;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) R_GB(r, c) = X_GB.R()[r][c];
    const Eigen::Vector3d p_GB(X_GB.p()[0], X_GB.p()[1], X_GB.p()[2]);
    out.emplace_back(R_GB * f.R_BL, p_GB + R_GB * f.p_BL);
  }
  return out;
}

}  // namespace opspace
