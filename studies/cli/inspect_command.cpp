// `opspace inspect`: the operational-space model of one robot at one state.

#include "inspect_command.hpp"

#include <Simbody.h>

#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include "io/json_eigen.hpp"
#include "io/number_list.hpp"
#include "model/robot_model.hpp"
#include "opspace/operational_space_model.hpp"
#include "shipped_robots.hpp"
#include "usage_error.hpp"

namespace opspace::cli {
namespace {

struct InspectArgs {
  std::string robot, tip, point = "0,0,0", q, qdot, task = "full", gravity = "0,0,-9.81";
  std::string policy = "report", fixed = "merge";
  double tolerance = 1e-8;
  bool json = false;
};

void printMatrix(std::ostream& os, const std::string& name, const Eigen::MatrixXd& m) {
  os << name << " (" << m.rows() << "x" << m.cols() << "):\n";
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    os << "  ";
    for (Eigen::Index j = 0; j < m.cols(); ++j) os << std::setw(14) << m(i, j);
    os << "\n";
  }
}
void printVector(std::ostream& os, const std::string& name, const Eigen::VectorXd& v) {
  os << name << ":";
  for (Eigen::Index i = 0; i < v.size(); ++i) os << " " << v(i);
  os << "\n";
}

int runInspect(const InspectArgs& a) {
  ModelOptions options;
  const Eigen::VectorXd gravity = parseNumberList(a.gravity, "--gravity");
  if (gravity.size() != 3) throw UsageError("--gravity needs 3 values");
  options.gravity = gravity;
  if (a.fixed == "merge") options.fixed_joints = FixedJointPolicy::Merge;
  else if (a.fixed == "weld") options.fixed_joints = FixedJointPolicy::Weld;
  else throw UsageError("--fixed-joints: expected merge or weld, got '" + a.fixed + "'");

  OperationalPoint point;
  point.link = a.tip;
  const Eigen::VectorXd p = parseNumberList(a.point, "--point");
  if (p.size() != 3) throw UsageError("--point needs 3 values, got " + std::to_string(p.size()));
  point.p_L = p;
  point.task = TaskSelection::parse(a.task);

  OperationalSpaceOptions os_options;
  os_options.policy = parseSingularityPolicy(a.policy);
  if (!(a.tolerance > 0 && a.tolerance < 1)) throw UsageError("--singular-tol must be in (0, 1)");
  os_options.relative_tolerance = a.tolerance;

  const std::string path = resolveRobot(a.robot);
  const RobotModel model = RobotModel::fromUrdfFile(path, options);
  for (const auto& w : model.warnings()) std::cerr << "opspace: warning: " << w.message() << "\n";
  if (!model.hasLink(point.link)) {
    std::string links;
    for (const auto& l : model.linkNames()) links += (links.empty() ? "" : ", ") + l;
    throw UsageError("--tip: unknown link '" + point.link + "' in " + path + " (links: " + links +
                     ")");
  }
  const Eigen::VectorXd q = parseNumberList(a.q, "--q");
  if (q.size() != model.nq())
    throw UsageError("--q has " + std::to_string(q.size()) + " values; " + model.name() +
                     " has " + std::to_string(model.nq()) + " coordinates");
  const Eigen::VectorXd qdot =
      a.qdot.empty() ? Eigen::VectorXd::Zero(model.nv()) : parseNumberList(a.qdot, "--qdot");
  if (qdot.size() != model.nv())
    throw UsageError("--qdot has " + std::to_string(qdot.size()) + " values; " + model.name() +
                     " has " + std::to_string(model.nv()) + " speeds");

  SimTK::State state = model.defaultState();
  model.setState(state, q, qdot);
  OperationalSpaceModel osm;
  computeOperationalSpaceModel(model, state, point, os_options, osm);

  if (a.json) {
    nlohmann::json j;
    j["joint_names"] = model.speedNames();
    j["q"] = toJson(q);
    j["qdot"] = toJson(qdot);
    j["A"] = toJson(osm.joint.A);
    j["b"] = toJson(osm.joint.b);
    j["g"] = toJson(osm.joint.g);
    j["J"] = toJson(osm.task.J);
    j["Jdot_qdot"] = toJson(osm.task.Jdot_qdot);
    j["Lambda_inv"] = toJson(osm.Lambda_inv);
    j["Lambda_inv_eigenvalues"] = toJson(osm.Lambda_inv_eigenvalues);
    j["Lambda"] = toJson(osm.Lambda);
    j["Lambda_eigenvalues"] = toJson(osm.Lambda_eigenvalues);
    j["Jbar"] = toJson(osm.Jbar);
    j["mu"] = toJson(osm.mu);
    j["p"] = toJson(osm.p);
    j["det_JJT"] = toJson(osm.det_JJT);
    j["cond_Lambda_inv"] = toJson(osm.cond_Lambda_inv);
    j["singular"] = osm.singular;
    std::cout << std::setprecision(17) << j.dump(2) << "\n";
    return 0;
  }
  std::ostream& os = std::cout;
  os << std::setprecision(8);
  os << "robot: " << model.name() << " (" << path << "), n = " << model.nv() << "\n";
  os << "operational point: link '" << point.link << "', p_L = [" << p.transpose()
     << "], task rows " << point.task.describe() << " (m = " << point.task.size() << ")\n";
  os << "conventions: J rows [v; w] in the base frame (eq. 5); A qdd + b + g = Gamma (eq. 1)\n";
  std::string names;
  for (const auto& n : model.speedNames()) names += (names.empty() ? "" : " ") + n;
  os << "joints: " << names << "\n";
  printVector(os, "q", q);
  printVector(os, "qdot", qdot);
  os << "x (point in base frame): " << osm.task.p_BP.transpose() << "\n";
  printMatrix(os, "A", osm.joint.A);
  printVector(os, "b", osm.joint.b);
  printVector(os, "g", osm.joint.g);
  printMatrix(os, "J", osm.task.J);
  printVector(os, "Jdot_qdot", osm.task.Jdot_qdot);
  printMatrix(os, "Lambda_inv = J A^-1 J^T (eq. 17)", osm.Lambda_inv);
  printVector(os, "eig(Lambda_inv), ascending", osm.Lambda_inv_eigenvalues);
  os << "det(J J^T): " << osm.det_JJT << "\n";
  os << "cond(Lambda_inv): " << osm.cond_Lambda_inv << "\n";
  os << "rank(Lambda_inv): " << osm.rank << " of " << point.task.size()
     << " (relative tolerance " << os_options.relative_tolerance << ")\n";
  os << "singular: " << (osm.singular ? "yes" : "no") << " (policy: " << toString(os_options.policy)
     << ")\n";
  if (osm.Lambda) {
    printMatrix(os, "Lambda", *osm.Lambda);
    printVector(os, "eig(Lambda), ascending", *osm.Lambda_eigenvalues);
    printMatrix(os, "Jbar = A^-1 J^T Lambda (eq. 21)", *osm.Jbar);
    printMatrix(os, "N^T = I - J^T Jbar^T (eq. 26)", *osm.N_T);
    printVector(os, "mu = Jbar^T b - Lambda Jdot qdot (eq. 23)", *osm.mu);
    printVector(os, "p = Jbar^T g (eq. 24)", *osm.p);
  } else {
    os << "Lambda, Jbar, N^T, mu, p: not defined at this singular configuration "
          "(use --singular-policy truncate|damp)\n";
  }
  return 0;
}

}  // namespace

std::function<int()> addInspectCommand(CLI::App& app) {
  auto args = std::make_shared<InspectArgs>();
  CLI::App* sub = app.add_subcommand("inspect", "Operational-space model of a robot at a state");
  sub->add_option("robot", args->robot, "Shipped robot name or URDF path")->required();
  sub->add_option("--tip", args->tip, "Link carrying the operational point")->required();
  sub->add_option("--point", args->point, "Point in the tip link frame: x,y,z (m)");
  sub->add_option("--q", args->q, "Joint coordinates v1,...,vn")->required();
  sub->add_option("--qdot", args->qdot, "Joint speeds (default zeros)");
  sub->add_option("--task", args->task,
                  "full | position | orientation | planar | rows such as vx,vy,wz");
  sub->add_option("--gravity", args->gravity, "Gravity gx,gy,gz in the base frame (m/s^2)");
  sub->add_option("--singular-policy", args->policy, "report | truncate | damp");
  sub->add_option("--singular-tol", args->tolerance,
                  "Relative eigenvalue threshold for rank(Lambda_inv)");
  sub->add_option("--fixed-joints", args->fixed, "merge | weld");
  sub->add_flag("--json", args->json, "Print JSON");
  return [sub, args]() { return sub->parsed() ? runInspect(*args) : -1; };
}

}  // namespace opspace::cli
