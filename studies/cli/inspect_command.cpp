// `opspace inspect`: the operational-space model of one robot at one state.

#include "inspect_command.hpp"

#include <Simbody.h>

#include <algorithm>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include "cli_common.hpp"
#include <opspace/io/detail/json_eigen.hpp>
#include <opspace/io/number_list.hpp>
#include <opspace/model/robot_model.hpp>
#include <opspace/compute.hpp>
#include <opspace/dynamics/operational_space_model.hpp>
#include <opspace/dynamics/task_coordinates.hpp>
#include <opspace/analysis/representation_invariance.hpp>
#include <opspace/studies/usage_error.hpp>

namespace opspace::studies::cli {
namespace {

struct InspectArgs {
  RobotArgs robot;
  PointArgs point;
  std::string q, qdot, orientation;
  std::string policy = "report";
  std::string route = "kernel";
  double tolerance = 1e-8;
  bool json = false;
};

nlohmann::json coordinatesJson(const TaskCoordinates& tc, const RepresentationInvariance& inv) {
  nlohmann::json c;
  c["representation"] = tc.representation;
  c["names"] = tc.names;
  c["x"] = toJson(tc.x);
  c["xdot"] = tc.xdot.size() ? toJson(tc.xdot) : nlohmann::json(nullptr);
  c["E"] = toJson(tc.E);
  c["E_plus"] = toJson(tc.E_plus);
  c["E_dot"] = toJson(tc.E_dot);
  c["J"] = toJson(tc.J);
  c["Jdot_qdot"] = toJson(tc.Jdot_qdot);
  c["Lambda"] = toJson(tc.Lambda);
  c["mu"] = toJson(tc.mu);
  c["p"] = toJson(tc.p);
  c["margin"] = toJson(tc.margin);
  c["representation_singular"] = tc.representation_singular;
  c["invariance"] = invarianceJson(inv);
  return c;
}

void printCoordinates(std::ostream& os, const TaskCoordinates& tc, const RepresentationInvariance& inv) {
  os << "\noperational coordinates x (--orientation " << tc.representation << "; paper section 3.2):\n";
  std::string names;
  for (const auto& n : tc.names) names += (names.empty() ? "" : " ") + n;
  os << "coordinates: " << names << "\n";
  printVector(os, "x", tc.x);
  os << "representation margin (sigma_min/sigma_max of E^+): " << tc.margin
     << (tc.representation_singular ? "  -> representation singular" : "") << "\n";
  printMatrix(os, "E^+ (theta = E^+ x_dot)", tc.E_plus);
  if (tc.representation_singular) {
    os << "E, x_dot, J = E J_o, Lambda(x), mu(x), p(x): not defined at this representation singularity "
          "(the robot's dynamics are unaffected; choose another --orientation)\n";
  } else {
    printVector(os, "x_dot = E theta", tc.xdot);
    printMatrix(os, "E (x_dot = E theta)", *tc.E);
    printMatrix(os, "E_dot", *tc.E_dot);
    printMatrix(os, "J = E J_o (eq. 4)", *tc.J);
    printVector(os, "Jdot_qdot = E_dot theta + E J_o_dot qdot", *tc.Jdot_qdot);
    if (tc.Lambda) {
      printMatrix(os, "Lambda(x) = E^+T Lambda_o E^+ (eq. 7)", *tc.Lambda);
      printVector(os, "mu(x) = E^+T mu_o - Lambda E_dot theta", *tc.mu);
      printVector(os, "p(x) = E^+T p_o", *tc.p);
    } else {
      os << "Lambda(x), mu(x), p(x): not defined (the basic model is singular)\n";
    }
  }
  os << "invariance (analysis/representation_invariance): " << inv.status() << "\n";
  if (inv.status() == "ok" || inv.status() == "FAILED")
    for (const auto& [name, c] : inv.checks())
      os << "  " << std::left << std::setw(18) << name << std::right << " residual " << std::setw(12) << c.residual
         << "  tolerance " << std::setw(12) << c.tolerance << (c.passed() ? "  ok" : "  FAILED") << "\n";
}

int runInspect(const InspectArgs& a) {
  std::string path;
  RobotModel model_loaded = loadRobot(a.robot, path);
  const OperationalPoint point = parsePoint(model_loaded, path, a.point);
  const int nq = model_loaded.nq(), nv = model_loaded.nv();
  const std::string robot_name = model_loaded.name();
  const Eigen::VectorXd p = point.p_L;
  std::optional<OrientationRepresentation> rep;
  if (!a.orientation.empty()) {
    try {
      rep = OrientationRepresentation::parse(a.orientation);
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--orientation: ") + e.what());
    }
    if (rotationBlock(point.task) < 0)
      throw UsageError("--orientation needs a task with the rotation rows wx,wy,wz in order (full or orientation); "
                       "--task is " + point.task.describe());
  }

  OperationalSpaceOptions os_options;
  os_options.inverse = RegularizedInverse::parse(a.policy);
  if (!(a.tolerance > 0 && a.tolerance < 1)) throw UsageError("--singular-tol must be in (0, 1)");
  os_options.relative_tolerance = a.tolerance;

  const Eigen::VectorXd q_given = parseNumberList(a.q, "--q");
  if (q_given.size() != nq)
    throw UsageError("--q has " + std::to_string(q_given.size()) + " values; " + robot_name + " has " + std::to_string(nq) +
                     " coordinates");
  // q as used: a floating joint's quaternion normalised (and echoed so); q outside the joint
  // limits is computed, with a warning.
  const Eigen::VectorXd q = model_loaded.normalizedQ(q_given);
  if ((q - q_given).cwiseAbs().maxCoeff() > 1e-12)
    std::cerr << "opspace: warning: --q: the floating joint's quaternion is not of unit norm; it is normalised, and q is "
                 "printed as used\n";
  {
    const Eigen::VectorXd lo = model_loaded.lowerLimits(), hi = model_loaded.upperLimits();
    for (Eigen::Index i = 0; i < nq; ++i)
      if (q(i) < lo(i) - 1e-12 || q(i) > hi(i) + 1e-12)
        std::cerr << "opspace: warning: --q: " << model_loaded.coordinateNames()[static_cast<size_t>(i)] << " = " << q(i)
                  << " is outside its joint limits [" << lo(i) << ", " << hi(i) << "]\n";
  }
  const Eigen::VectorXd qdot = a.qdot.empty() ? Eigen::VectorXd::Zero(nv) : parseNumberList(a.qdot, "--qdot");
  if (qdot.size() != nv)
    throw UsageError("--qdot has " + std::to_string(qdot.size()) + " values; " + robot_name + " has " + std::to_string(nv) +
                     " speeds");

  // The public API's one route (<opspace/compute.hpp>): the kernel where it applies, else
  // Simbody (the fallback is reported); --route simbody asks for Simbody's operators.
  ModelRoute route = ModelRoute::Kernel;
  try {
    route = parseModelRoute(a.route);
  } catch (const BadInput&) {
    throw UsageError("--route: expected kernel or simbody, got '" + a.route + "'");
  }
  const Model api(std::make_shared<const RobotModel>(std::move(model_loaded)), {point}, route);
  const RobotModel& model = api.robot();
  Data data(api);
  compute(api, data, q, qdot, os_options);
  const OperationalSpaceModel& osm = data.result(0);
  TaskCoordinates tc;
  RepresentationInvariance inv;
  if (rep) {
    computeTaskCoordinates(osm, point, qdot, *rep, tc);
    inv = checkRepresentationInvariance(osm, point, qdot, {*rep}).rows.front();
  }

  if (a.json) {
    nlohmann::json j;
    j["joint_names"] = model.speedNames();
    j["q"] = toJson(q);
    j["qdot"] = toJson(qdot);
    j["x"] = toJson(Eigen::VectorXd(osm.task.p_BP));  // the point in the base frame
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
    j["N_T"] = toJson(osm.N_T);
    j["mu"] = toJson(osm.mu);
    j["p"] = toJson(osm.p);
    j["det_JJT"] = toJson(osm.det_JJT);
    j["cond_Lambda_inv"] = toJson(osm.cond_Lambda_inv);
    j["singular"] = osm.singular;
    j["rank"] = osm.rank;
    j["route"] = toString(api.route());
    j["route_detail"] = api.describeRoute();
    if (rep) j["coordinates"] = coordinatesJson(tc, inv);
    std::cout << std::setprecision(17) << j.dump(2) << "\n";
    return 0;
  }
  std::ostream& os = std::cout;
  os << std::setprecision(8);
  os << "robot: " << model.name() << " (" << path << "), n = " << model.nv() << "\n";
  os << "operational point: link '" << point.link << "', p_L = [" << p.transpose()
     << "], task rows " << point.task.describe() << " (m = " << point.task.size() << ")\n";
  os << "route: " << api.describeRoute() << "\n";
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
  os << "singular: " << (osm.singular ? "yes" : "no") << " (policy: " << os_options.inverse.describe()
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
  if (rep) printCoordinates(os, tc, inv);
  return 0;
}

}  // namespace

std::function<int()> addInspectCommand(CLI::App& app) {
  auto args = std::make_shared<InspectArgs>();
  CLI::App* sub = app.add_subcommand("inspect", "Operational-space model of a robot at a state");
  sub->add_option("robot", args->robot.robot, "Shipped robot name, a --systems robot's name, or URDF path")->required();
  addSystemsOption(*sub, args->robot.systems_files);
  sub->add_option("--tip", args->point.tip, "Link carrying the operational point")->required();
  sub->add_option("--point", args->point.point, "Point in the tip link frame: x,y,z (m)");
  sub->add_option("--q", args->q, "Joint coordinates v1,...,vn")->required();
  sub->add_option("--qdot", args->qdot, "Joint speeds (default zeros)");
  sub->add_option("--task", args->point.task,
                  "full | position | orientation | planar | rows such as vx,vy,wz");
  sub->add_option("--gravity", args->robot.gravity, "Gravity gx,gy,gz in the base frame (m/s^2)");
  sub->add_option("--singular-policy", args->policy, "exact (report) | truncate[:threshold] | damp[:rho], relative to the largest eigenvalue of Lambda_inv")->capture_default_str();
  sub->add_option("--route", args->route,
                  "kernel (the lean kernel; Simbody where it does not apply) | simbody (Simbody's operators)")
      ->capture_default_str();
  sub->add_option("--singular-tol", args->tolerance, "Relative eigenvalue threshold for rank(Lambda_inv)")
      ->capture_default_str();
  sub->add_option("--fixed-joints", args->robot.fixed, "merge | weld");
  sub->add_option("--orientation", args->orientation,
                  "Also print x, E and the task quantities in x-coordinates: "
                  "euler-zyz | euler-zyx | dcm | quaternion | rotvec");
  sub->add_flag("--json", args->json, "Print JSON");
  return [sub, args]() { return sub->parsed() ? runInspect(*args) : -1; };
}

}  // namespace opspace::studies::cli
