// The reviewer figures' data (issue #19): see figure_data.hpp.

#include <opspace/studies/paper/figure_data.hpp>

#include <Eigen/Dense>
#include <Simbody.h>
#include <nlohmann/json.hpp>

#include <opspace/analysis/augmented_object.hpp>
#include <opspace/compute.hpp>
#include <opspace/dynamics/task_jacobian.hpp>
#include <opspace/systems/multi_arm_systems.hpp>
#include <opspace/systems/shipped_robots.hpp>

namespace opspace::studies::paper {
namespace {

using nlohmann::json;

json vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

json rows(const Eigen::MatrixXd& M) {
  json out = json::array();
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    json row = json::array();
    for (Eigen::Index j = 0; j < M.cols(); ++j) row.push_back(M(i, j));
    out.push_back(row);
  }
  return out;
}

/// The origin of `link` in the base frame at the state's q.
Eigen::Vector3d linkOrigin(const RobotModel& model, const SimTK::State& state, const std::string& link) {
  OperationalPoint p;
  p.link = link;
  TaskKinematics tk;
  computeTaskKinematics(model, state, p, tk);
  return tk.p_BP;
}

/// One segment per joint of one coordinate or fixed, from its parent link's origin to its child's;
/// `keep` selects joints by name.
json segments(const RobotModel& model, const Eigen::VectorXd& q, const std::function<bool(const JointInfo&)>& keep) {
  SimTK::State state = model.defaultState();
  model.setState(state, q, Eigen::VectorXd::Zero(model.nv()));
  json out = json::array();
  for (const JointInfo& j : model.joints()) {
    const bool drawn = j.type == JointType::Fixed || j.type == JointType::Revolute || j.type == JointType::Continuous ||
                       j.type == JointType::Prismatic;
    if (!drawn || !keep(j)) continue;
    out.push_back(json::array({vec(linkOrigin(model, state, j.parent_link)), vec(linkOrigin(model, state, j.child_link))}));
  }
  return out;
}

}  // namespace

std::string ellipseFigureJson() {
  struct Figure {
    std::string robot, link, task, plane;
    std::vector<std::vector<std::pair<std::string, double>>> configurations;  ///< joint = value; others 0
  };
  const std::vector<Figure> figures = {
      // From bent to nearly stretched (q2 = 0 is the 2R's stretched singularity).
      {"planar_2r", "tip", "vx,vy", "xy",
       {{{"joint1", -1.25}, {"joint2", 2.6}}, {{"joint1", -0.75}, {"joint2", 1.9}}, {{"joint1", -0.2}, {"joint2", 1.2}},
        {{"joint1", 0.35}, {"joint2", 0.55}}, {{"joint1", 0.8}, {"joint2", 0.3}}}},
      // The PUMA in its vertical plane (joint 1 at 0), the wrist bent (joint 5 at 0.6) off its
      // wrist singularity; the elbow from bent towards its stretched singularity (joint 3 near 1.62).
      {"puma560", "link6", "vx,vy,vz,wx,wy,wz", "xz",
       {{{"joint2", 0.3}, {"joint3", -0.3}, {"joint5", 0.6}}, {{"joint2", 0.0}, {"joint3", 0.4}, {"joint5", 0.6}},
        {{"joint2", -0.4}, {"joint3", 0.9}, {"joint5", 0.6}}, {{"joint2", -0.7}, {"joint3", 1.25}, {"joint5", 0.6}},
        {{"joint2", -1.0}, {"joint3", 1.5}, {"joint5", 0.6}}}},
  };
  json robots = json::array();
  for (const Figure& f : figures) {
    const ShippedRobot shipped = findShippedRobot(f.robot);
    const RobotModel model = RobotModel::fromUrdfFile(shipped.urdf_path);
    OperationalPoint point;
    point.link = f.link;
    point.task = TaskSelection::parse(f.task);
    const Model api = Model::referencing(model, {point});
    Data data(api);
    json configurations = json::array();
    for (const auto& given : f.configurations) {
      Eigen::VectorXd q = Eigen::VectorXd::Zero(model.nq());
      for (const auto& [joint, value] : given) q(model.joint(joint).q_index) = value;
      compute(api, data, q, Eigen::VectorXd::Zero(model.nv()));
      const OperationalSpaceModel& osm = data.result(0);
      const Eigen::MatrixXd& Li = osm.Lambda_inv;  // J A^-1 J^T, rows of the task
      const Eigen::Index nv = f.plane == "xy" ? 2 : 3;
      Eigen::Matrix3d Lv = Eigen::Matrix3d::Zero();
      Lv.topLeftCorner(nv, nv) = Li.topLeftCorner(nv, nv).inverse();
      json Lw = nullptr;
      if (Li.rows() == 6) Lw = rows(Li.bottomRightCorner(3, 3).inverse());
      const Eigen::JacobiSVD<Eigen::MatrixXd> svd(osm.task.J.topRows(nv));
      const Eigen::VectorXd s = svd.singularValues();
      json qj = json::array();
      for (Eigen::Index i = 0; i < q.size(); ++i) qj.push_back(q(i));
      configurations.push_back({{"q", qj},
                                {"segments", segments(model, q, [](const JointInfo&) { return true; })},
                                {"point", vec(osm.task.p_BP)},
                                {"Lambda_v", rows(Lv)},
                                {"Lambda_w", Lw},
                                {"sigma_ratio", s(s.size() - 1) / s(0)}});
    }
    robots.push_back({{"name", f.robot}, {"plane", f.plane}, {"point_link", f.link}, {"configurations", configurations}});
  }
  return json{{"robots", robots}}.dump(1) + "\n";
}

std::string theorem3FigureJson() {
  const ShippedMultiArm shipped = findShippedMultiArm("two_planar_3r");
  const AugmentedObjectAnalysis analysis(shipped.spec, shipped.task, shipped.gravity);
  const RobotModel& model = analysis.model();
  MultiArmSpec spec = shipped.spec;
  const Eigen::VectorXd q = assembleMultiArm(model, analysis.system(), spec, shipped.R_WO, shipped.p_WO);
  const AugmentedObjectReport r = analysis.at(q, Eigen::VectorXd::Zero(model.nv()));
  Eigen::MatrixXd sum = r.object.Lambda;
  json arms = json::array();
  for (const auto& a : r.arms) {
    sum += a.Lambda;
    arms.push_back(rows(a.Lambda));
  }
  SimTK::State state = model.defaultState();
  model.setState(state, q, Eigen::VectorXd::Zero(model.nv()));
  const OperationalPoint op = analysis.objectPoint();
  TaskKinematics tk;
  computeTaskKinematics(model, state, op, tk);
  const std::string object_link = op.link;
  OperationalPoint origin;  // the object's frame: the box is centred on it
  origin.link = object_link;
  TaskKinematics frame;
  computeTaskKinematics(model, state, origin, frame);
  json outline = json::array();
  const Eigen::Vector3d half = 0.5 * shipped.spec.object.size;
  for (const auto& [sx, sy] : {std::pair{1.0, 1.0}, std::pair{-1.0, 1.0}, std::pair{-1.0, -1.0}, std::pair{1.0, -1.0}, std::pair{1.0, 1.0}})
    outline.push_back(vec(frame.p_BP + frame.R_BL * Eigen::Vector3d(sx * half.x(), sy * half.y(), 0.0)));
  const double difference = (sum - r.constrained.Lambda).cwiseAbs().maxCoeff() / r.constrained.Lambda.cwiseAbs().maxCoeff();
  return json{{"system", shipped.name},
              {"point", vec(tk.p_BP)},
              {"segments", segments(model, q, [&](const JointInfo& j) { return j.child_link != object_link && j.parent_link != object_link; })},
              {"object_outline", outline},
              {"Lambda_L", rows(r.object.Lambda)},
              {"Lambda_arms", arms},
              {"Lambda_plus", rows(r.constrained.Lambda)},
              {"Lambda_sum", rows(sum)},
              {"relative_difference", difference}}
             .dump(1) +
         "\n";
}

}  // namespace opspace::studies::paper
