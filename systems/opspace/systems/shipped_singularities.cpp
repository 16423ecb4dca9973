#include <opspace/systems/shipped_singularities.hpp>

#include <Simbody.h>

#include <cmath>
#include <functional>
#include <initializer_list>
#include <map>
#include <mutex>
#include <optional>
#include <utility>

#include <opspace/dynamics/task_jacobian.hpp>
#include <opspace/errors.hpp>
#include <opspace/systems/shipped_robots.hpp>

namespace opspace {
namespace {

Eigen::VectorXd unit(Eigen::Index n, std::initializer_list<std::pair<Eigen::Index, double>> entries) {
  Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
  for (const auto& [i, v] : entries) g(i) = v;
  return g;
}

// One closed form: the formulas of a shipped robot, with the lengths of its shipped URDF.
class ClosedForm final : public AnalyticSingularityModel {
 public:
  using Evaluate = std::function<void(const Eigen::VectorXd&, double, AnalyticSingularities&)>;
  ClosedForm(std::string robot, int nq, std::string task, std::vector<std::string> names,
             std::function<bool(const OperationalPoint&)> applies, Evaluate evaluate)
      : robot_(std::move(robot)), nq_(nq), task_(std::move(task)), names_(std::move(names)),
        applies_(std::move(applies)), evaluate_(std::move(evaluate)) {}
  std::string robot() const override { return robot_; }
  bool appliesTo(const OperationalPoint& point) const override { return applies_(point); }
  std::string task() const override { return task_; }
  std::vector<std::string> factorNames() const override { return names_; }
  AnalyticSingularities evaluate(const Eigen::VectorXd& q, double eta) const override {
    if (q.size() != nq_)
      throw BadInput("analytic singularities: " + robot_ + " has " + std::to_string(nq_) + " coordinates, got " +
                     std::to_string(q.size()));
    AnalyticSingularities a;
    a.task = task_;
    evaluate_(q, eta, a);
    return a;
  }

 private:
  std::string robot_;
  int nq_;
  std::string task_;
  std::vector<std::string> names_;
  std::function<bool(const OperationalPoint&)> applies_;
  Evaluate evaluate_;
};

std::shared_ptr<const AnalyticSingularityModel> closedForm(const std::string& name) {
  if (name == "puma560")
    return std::make_shared<ClosedForm>(
        "PUMA 560", 6, "full 6-D task at any point of link6", std::vector<std::string>{"elbow", "shoulder", "wrist"},
        [](const OperationalPoint& p) { return p.task.size() == 6 && p.link == "link6"; },
        [](const Eigen::VectorXd& q, double eta, AnalyticSingularities& a) {
          // Armstrong, Khatib & Burdick (1986) lengths, as in systems/models/puma560.urdf:
          // det J = a2 (d4 c3 + a3 s3)(a2 c2 - a3 c23 + d4 s23) s5.
          const double a2 = 0.4318, a3 = 0.0203, d4 = 0.4331;
          const double c2 = std::cos(q(1)), s2 = std::sin(q(1)), s3 = std::sin(q(2)), c3 = std::cos(q(2));
          const double s23 = std::sin(q(1) + q(2)), c23 = std::cos(q(1) + q(2));
          a.constant = a2;
          a.factors = {{"elbow", "the forearm is stretched along the upper arm (d4 c3 + a3 s3 = 0)", d4 * c3 + a3 * s3, eta,
                        unit(6, {{2, -d4 * s3 + a3 * c3}})},
                       {"shoulder", "the wrist centre is on the axis of joint 1 (a2 c2 - a3 c23 + d4 s23 = 0)",
                        a2 * c2 - a3 * c23 + d4 * s23, eta,
                        unit(6, {{1, -a2 * s2 + a3 * s23 + d4 * c23}, {2, a3 * s23 + d4 * c23}})},
                       {"wrist", "the axes of joints 4 and 6 are aligned (sin q5 = 0)", std::sin(q(4)), eta,
                        unit(6, {{4, std::cos(q(4))}})}};
        });
  if (name == "stanford_arm")
    return std::make_shared<ClosedForm>(
        "Stanford arm", 6, "full 6-D task at any point of the tool link",
        std::vector<std::string>{"shoulder", "extension", "wrist"},
        [](const OperationalPoint& p) { return p.task.size() == 6 && p.link == "tool"; },
        [](const Eigen::VectorXd& q, double eta, AnalyticSingularities& a) {
          a.factors = {{"shoulder", "the arm is along the axis of joint 1 (sin q2 = 0)", std::sin(q(1)), eta,
                        unit(6, {{1, std::cos(q(1))}})},
                       {"extension", "the prismatic extension d3 is zero (d3^2 = 0)", q(2) * q(2), eta * eta,
                        unit(6, {{2, 2.0 * q(2)}})},
                       {"wrist", "the axes of joints 4 and 6 are aligned (sin q5 = 0)", std::sin(q(4)), eta,
                        unit(6, {{4, std::cos(q(4))}})}};
        });
  if (name == "planar_2r")
    return std::make_shared<ClosedForm>(
        "planar 2R", 2, "(x, y) of the tip point", std::vector<std::string>{"elbow"},
        [](const OperationalPoint& p) {
          return p.task.rows == std::vector<int>{0, 1} && p.link == "tip" && p.p_L.isZero(0.0) && p.R_BT.isIdentity(0.0);
        },
        [](const Eigen::VectorXd& q, double eta, AnalyticSingularities& a) {
          a.constant = 1.0 * 0.8;  // l1 l2 (systems/models/planar_2r.urdf)
          a.factors = {{"elbow", "the arm is straight or folded (sin q2 = 0)", std::sin(q(1)), eta,
                        unit(2, {{1, std::cos(q(1))}})}};
        });
  if (name == "panda")
    return std::make_shared<ClosedForm>(
        "Panda", 7, "3-D position of the wrist point (origin of panda_link5)", std::vector<std::string>{"elbow"},
        [](const OperationalPoint& p) {
          return p.task.rows == std::vector<int>{0, 1, 2} && p.link == "panda_link5" && p.p_L.isZero(0.0);
        },
        [](const Eigen::VectorXd& q, double eta, AnalyticSingularities& a) {
          // systems/models/panda.urdf: S-to-elbow 0.316 along axis 3, elbow offsets +-0.0825,
          // elbow-to-W 0.384. In link 3's frame, SW = (a (1 - c4) - d5 s4, 0, d3 + d5 c4 - a s4), so
          // |SW|^2 = const + 2 (d3 d5 - a^2) c4 - 2 a (d3 + d5) s4; joints 1-3 form a spherical
          // shoulder, so the elbow factor s = 1/2 d|SW|^2/dq4 is the only one, and det(J J^T)
          // vanishes with it (no product formula for a redundant J: constant 0).
          const double d3 = 0.316, d5 = 0.384, off = 0.0825;
          const double s4 = std::sin(q(3)), c4 = std::cos(q(3));
          a.constant = 0.0;
          a.factors = {{"elbow", "the shoulder-to-wrist distance is at its maximum (d|SW|/dq4 = 0)",
                        -(d3 * d5 - off * off) * s4 - off * (d3 + d5) * c4, eta,
                        unit(7, {{3, -(d3 * d5 - off * off) * c4 + off * (d3 + d5) * s4}})}};
        });
  return nullptr;
}

// The structure a closed form depends on: the movable joints (names, types, order), the links
// (names, order) and every link's pose at two probe configurations.
struct Structure {
  std::vector<std::string> joints, links;
  std::vector<JointType> types;
  std::vector<Eigen::Vector3d> positions;
  std::vector<Eigen::Matrix3d> rotations;
};

bool simpleChain(const RobotModel& m) {
  if (m.hasMimicJoints() || m.loopWeldCount() > 0 || m.nq() != m.nv()) return false;
  for (const JointInfo& j : m.joints())
    if (j.type == JointType::Floating || j.type == JointType::Planar) return false;
  return true;
}

Structure joints(const RobotModel& m) {
  Structure s;
  for (const JointInfo& j : m.joints())
    if (j.nq > 0) s.joints.push_back(j.name), s.types.push_back(j.type);
  s.links = m.linkNames();
  return s;
}

void addPoses(const RobotModel& m, Structure& s) {
  SimTK::State state = m.defaultState();
  const Eigen::VectorXd probes[2] = {Eigen::VectorXd::Zero(m.nq()),
                                     Eigen::VectorXd::LinSpaced(m.nq(), 0.31, 0.31 + 0.17 * (m.nq() - 1))};
  for (const Eigen::VectorXd& q : probes) {
    m.setState(state, q, Eigen::VectorXd::Zero(m.nv()));
    for (const std::string& link : s.links) {
      OperationalPoint p;
      p.link = link;
      TaskKinematics tk;
      computeTaskKinematics(m, state, p, tk);
      s.positions.push_back(tk.p_BP);
      s.rotations.push_back(tk.R_BL);
    }
  }
}

bool samePoses(const Structure& a, const Structure& b) {
  if (a.positions.size() != b.positions.size()) return false;
  constexpr double tol = 1e-9;
  for (size_t i = 0; i < a.positions.size(); ++i)
    if (!(a.positions[i] - b.positions[i]).isZero(tol) || !(a.rotations[i] - b.rotations[i]).isZero(tol)) return false;
  return true;
}

// The shipped robots' structures, loaded once per registry path.
const Structure& shippedStructure(const std::string& name) {
  static std::mutex mutex;
  static std::map<std::string, Structure> cache;
  const std::string path = findShippedRobot(name).urdf_path;
  std::lock_guard<std::mutex> lock(mutex);
  auto it = cache.find(path);
  if (it == cache.end()) {
    const RobotModel m = RobotModel::fromUrdfFile(path);
    Structure s = joints(m);
    addPoses(m, s);
    it = cache.emplace(path, std::move(s)).first;
  }
  return it->second;
}

}  // namespace

std::vector<std::string> shippedAnalyticSingularityNames() { return {"puma560", "stanford_arm", "planar_2r", "panda"}; }

std::shared_ptr<const AnalyticSingularityModel> shippedAnalyticSingularities(const std::string& name) {
  if (auto c = closedForm(name)) return c;
  std::string list;
  for (const auto& n : shippedAnalyticSingularityNames()) list += (list.empty() ? "" : ", ") + n;
  throw BadInput("no analytic singularity factors for '" + name + "' (shipped closed forms: " + list + ")");
}

std::shared_ptr<const AnalyticSingularityModel> findAnalyticSingularities(const RobotModel& robot) {
  if (!simpleChain(robot)) return nullptr;
  const Structure mine = joints(robot);
  std::optional<Structure> with_poses;
  for (const std::string& name : shippedAnalyticSingularityNames()) {
    const Structure& shipped = shippedStructure(name);
    if (shipped.joints != mine.joints || shipped.types != mine.types || shipped.links != mine.links) continue;
    if (!with_poses) {
      with_poses = mine;
      addPoses(robot, *with_poses);
    }
    if (samePoses(shipped, *with_poses)) return closedForm(name);
  }
  return nullptr;
}

std::shared_ptr<const SingularityModel> findSingularities(const RobotModel& robot, const OperationalPoint& point) {
  return singularityModelFor(robot, point, findAnalyticSingularities(robot));
}

}  // namespace opspace
