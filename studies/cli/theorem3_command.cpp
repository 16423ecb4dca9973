// `opspace theorem3`: Theorem 3 (the augmented object, eqs. 33-36) on multi-arm closed chains:
// the shipped ones (systems/multi_arm.toml) or those of a user registry (--systems FILE.toml,
// docs/systems.md); analysis/augmented_object: the additive Lambda_+, mu_+ and p_+ against
// Simbody's constrained dynamics of the real closed chain.
//   opspace theorem3 [SYSTEM...] [--samples N] [--seed S] [--out DIR]
//   opspace theorem3 SYSTEM --object-pose=x,y,z,roll,pitch,yaw   one given pose (world frame,
//                                             URDF rpy), every term printed (--json: all of them)
// Each sample draws an object pose around the nominal one (+-0.1 m, +-0.3 rad about the
// vertical; spatial systems also +-0.05 m in z and +-0.2 rad about x and y) and random joint
// speeds, assembles the chain (arms from the nominal assembly), and compares the two routes.
// Unreachable poses are counted and skipped. Exit 1 if the theorem fails anywhere.

#include <Simbody.h>

#include <Eigen/Geometry>
#include <chrono>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <random>

#include <opspace/io/csv_writer.hpp>
#include <opspace/analysis/augmented_object.hpp>
#include <opspace/io/progress.hpp>
#include "cli_common.hpp"
#include "inspect_command.hpp"
#include <opspace/io/detail/json_eigen.hpp>
#include <opspace/systems/multi_arm_systems.hpp>
#include <opspace/systems/system_registry.hpp>
#include <opspace/model/detail/urdf_compose.hpp>
#include <opspace/io/number_list.hpp>
#include <opspace/studies/detail/run_folder.hpp>
#include <opspace/studies/usage_error.hpp>

namespace opspace::studies::cli {
namespace {

struct Theorem3Args {
  std::vector<std::string> systems, systems_files;
  std::string object_pose;
  int samples = 50;
  long long seed = 20261213;
  std::string out;
  bool quiet = false, json = false;
};

nlohmann::json termsJson(const AugmentedObjectTerms& t) {
  return {{"Lambda", toJson(t.Lambda)}, {"mu", toJson(t.mu)}, {"p", toJson(t.p)}};
}

// One given object pose: every term of both routes.
int checkOnePose(const ShippedMultiArm& shipped, const Theorem3Args& a) {
  const Eigen::VectorXd pose = parseNumberList(a.object_pose, "--object-pose");
  if (pose.size() != 6) throw UsageError("--object-pose needs 6 values x,y,z,roll,pitch,yaw, got " + std::to_string(pose.size()));
  std::ostream& out = textOut(a.json);
  const AugmentedObjectAnalysis analysis(shipped.spec, shipped.task, shipped.gravity);
  const RobotModel& model = analysis.model();
  reportWarnings(model);
  MultiArmSpec spec = shipped.spec;
  const Eigen::Matrix3d R = rotationFromRpy(pose.tail<3>());
  const Eigen::Vector3d p = pose.head<3>();
  Eigen::VectorXd q;
  try {  // from the nominal assembly, as the sweep does
    const Eigen::VectorXd q_nominal = assembleMultiArm(model, analysis.system(), spec, shipped.R_WO, shipped.p_WO);
    for (size_t k = 0; k < spec.arms.size(); ++k) {
      const std::vector<int> idx = armCoordinates(model, analysis.system(), k);
      for (size_t i = 0; i < idx.size(); ++i) spec.arms[k].q_guess(static_cast<Eigen::Index>(i)) = q_nominal(idx[i]);
    }
    q = assembleMultiArm(model, analysis.system(), spec, R, p);
  } catch (const std::runtime_error& e) {
    throw UsageError("--object-pose: " + std::string(e.what()));
  }
  std::mt19937 rng(static_cast<unsigned>(a.seed));
  Eigen::VectorXd qdot(model.nv());
  for (Eigen::Index i = 0; i < qdot.size(); ++i) qdot(i) = std::uniform_real_distribution<double>(-1.0, 1.0)(rng);
  const AugmentedObjectReport r = analysis.at(q, qdot);
  const double tol = 1e-11 * std::max(1.0, r.cond_Lambda);
  const bool passed = r.lambda_error <= tol && r.mu_error <= tol && r.p_error <= tol && !r.singular_arm;
  out << shipped.name << ": " << shipped.description << "\nobject pose x,y,z = " << p.transpose() << ", roll,pitch,yaw = "
      << pose.tail<3>().transpose() << "; task " << shipped.task.describe() << "; joint speeds seeded (" << a.seed
      << "), projected onto the constraints\n\n";
  printMatrix(out, "Lambda_L (the object)", r.object.Lambda);
  for (size_t k = 0; k < r.arms.size(); ++k)
    printMatrix(out, "Lambda_" + std::to_string(k + 1) + " (arm " + std::to_string(k + 1) + " at the object point)", r.arms[k].Lambda);
  printMatrix(out, "Lambda_+ by the sum (eq. 34)", r.additive.Lambda);
  printMatrix(out, "Lambda_+ by the constrained dynamics", r.constrained.Lambda);
  printVector(out, "mu_+ by the sum", r.additive.mu);
  printVector(out, "mu_+ by the constrained dynamics", r.constrained.mu);
  printVector(out, "p_+ by the sum", r.additive.p);
  printVector(out, "p_+ by the constrained dynamics", r.constrained.p);
  out << "\nrelative differences: Lambda " << r.lambda_error << ", mu " << r.mu_error << ", p " << r.p_error
      << " (tolerance " << tol << " = 1e-11 cond(Lambda_+)); weld error " << r.constraint_error
      << (r.singular_arm ? "; an arm is singular there" : "") << "\nresult: " << (passed ? "HOLDS" : "VIOLATED") << "\n";
  if (a.json) {
    nlohmann::json arms = nlohmann::json::array();
    for (const auto& t : r.arms) arms.push_back(termsJson(t));
    printJson({{"command", "theorem3"}, {"system", shipped.name}, {"task", shipped.task.describe()},
               {"object_pose", toJson(pose)}, {"seed", a.seed}, {"q", toJson(q)}, {"qdot", toJson(r.qdot)},
               {"object", termsJson(r.object)}, {"arms", arms}, {"sum", termsJson(r.additive)},
               {"constrained", termsJson(r.constrained)}, {"lambda_error", toJson(r.lambda_error)},
               {"mu_error", toJson(r.mu_error)}, {"p_error", toJson(r.p_error)}, {"tolerance", toJson(tol)},
               {"cond_Lambda", toJson(r.cond_Lambda)}, {"constraint_error", toJson(r.constraint_error)},
               {"singular_arm", r.singular_arm}, {"passed", passed}});
  }
  return passed ? 0 : 1;
}

int runTheorem3(const Theorem3Args& a) {
  if (a.samples < 1 || a.samples > 1000000) throw UsageError("--samples must be in [1, 1000000], got " + std::to_string(a.samples));
  if (a.seed < 0 || a.seed > 4294967295LL) throw UsageError("--seed must be in [0, 4294967295], got " + std::to_string(a.seed));
  const SystemRegistry registry = SystemRegistry::withFiles(a.systems_files);
  std::vector<ShippedMultiArm> systems;
  if (!a.systems.empty()) {
    for (const auto& name : a.systems) systems.push_back(registry.multiArm(name));
  } else if (!a.systems_files.empty()) {  // the user's systems (name the shipped ones to add them)
    systems = registry.userMultiArmSystems();
    if (systems.empty()) throw UsageError("--systems: no multi-arm system in the files given");
  } else {
    systems = registry.multiArmSystems();
  }
  if (!a.object_pose.empty()) {
    if (systems.size() != 1) throw UsageError("--object-pose needs exactly one system");
    if (!a.out.empty()) throw UsageError("--object-pose checks one pose; it takes no --out");
    return checkOnePose(systems.front(), a);
  }
  std::ostream& out = textOut(a.json);
  nlohmann::json per_system = nlohmann::json::array();
  std::unique_ptr<RunFolder> folder;
  if (!a.out.empty()) folder = std::make_unique<RunFolder>(a.out);
  std::unique_ptr<CsvWriter> csv;
  if (folder) {
    std::ostream& file = folder->open("theorem3.csv");
    csv = std::make_unique<CsvWriter>(
        file, std::vector<std::string>{"system", "sample", "object_x", "object_y", "object_z", "object_rx", "object_ry",
                                       "object_rz", "cond_Lambda", "lambda_error", "mu_error", "p_error",
                                       "constraint_error", "tolerance", "passed"});
  }
  out << "Theorem 3 (eqs. 33-36): additive augmented object against Simbody's constrained dynamics, " << a.samples
            << " object poses per system (seed " << a.seed << ")\n\n"
            << std::left << std::setw(18) << "system" << std::right << std::setw(6) << "arms" << std::setw(8) << "ok"
            << std::setw(12) << "unreached" << std::setw(14) << "Lambda" << std::setw(14) << "mu" << std::setw(14) << "p"
            << "\n";
  bool all = true;
  nlohmann::json inputs = nlohmann::json::array();
  for (const auto& shipped : systems) {
    nlohmann::json arms = nlohmann::json::array();
    for (const auto& arm : shipped.spec.arms) arms.push_back({{"urdf", arm.source}, {"fnv1a64", fileHash(arm.source)}});
    inputs.push_back({{"system", shipped.name}, {"arms", arms}});
    const AugmentedObjectAnalysis analysis(shipped.spec, shipped.task, shipped.gravity);
    const RobotModel& model = analysis.model();
    inputs.back()["warnings"] = reportWarnings(model);
    MultiArmSpec spec = shipped.spec;
    const Eigen::VectorXd q_nominal = assembleMultiArm(model, analysis.system(), spec, shipped.R_WO, shipped.p_WO);
    for (size_t k = 0; k < spec.arms.size(); ++k) {  // later samples start from the nominal assembly
      const std::vector<int> idx = armCoordinates(model, analysis.system(), k);
      for (size_t i = 0; i < idx.size(); ++i) spec.arms[k].q_guess(static_cast<Eigen::Index>(i)) = q_nominal(idx[i]);
    }
    std::mt19937 rng(static_cast<unsigned>(a.seed));
    auto uni = [&](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
    int ok = 0, unreached = 0;
    double worst_L = 0, worst_mu = 0, worst_p = 0;
    const bool planar = shipped.spec.object.planar;
    ProgressDisplay progress("theorem3 " + shipped.name, "poses", a.samples, a.quiet);
    for (int k = 0; k < a.samples; ++k) {
      progress.update(k);
      const Eigen::Vector3d dp(uni(-0.1, 0.1), uni(-0.1, 0.1), planar ? 0.0 : uni(-0.05, 0.05));
      const Eigen::Vector3d rot(planar ? 0.0 : uni(-0.2, 0.2), planar ? 0.0 : uni(-0.2, 0.2), uni(-0.3, 0.3));
      const Eigen::Matrix3d R = (Eigen::AngleAxisd(rot(2), Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(rot(1), Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(rot(0), Eigen::Vector3d::UnitX())).toRotationMatrix() * shipped.R_WO;
      Eigen::VectorXd qdot(model.nv());
      for (Eigen::Index i = 0; i < qdot.size(); ++i) qdot(i) = uni(-1.0, 1.0);
      Eigen::VectorXd q;
      try {
        q = assembleMultiArm(model, analysis.system(), spec, R, shipped.p_WO + dp);
      } catch (const std::runtime_error&) {
        ++unreached;
        continue;
      }
      const AugmentedObjectReport r = analysis.at(q, qdot);
      const double tol = 1e-11 * std::max(1.0, r.cond_Lambda);
      const bool passed = r.lambda_error <= tol && r.mu_error <= tol && r.p_error <= tol && !r.singular_arm;
      ok += passed ? 1 : 0;
      all = all && passed;
      worst_L = std::max(worst_L, r.lambda_error);
      worst_mu = std::max(worst_mu, r.mu_error);
      worst_p = std::max(worst_p, r.p_error);
      if (csv) {
        const Eigen::Vector3d p = shipped.p_WO + dp;
        csv->cell(shipped.name).cell(k).cells(p).cells(rot).cell(r.cond_Lambda).cell(r.lambda_error).cell(r.mu_error)
            .cell(r.p_error).cell(r.constraint_error).cell(tol).cell(passed ? "yes" : "no").endRow();
      }
    }
    progress.finish(a.samples);
    out << std::left << std::setw(18) << shipped.name << std::right << std::setw(6) << shipped.spec.arms.size()
              << std::setw(8) << ok << std::setw(12) << unreached << std::setprecision(3) << std::setw(14) << worst_L
              << std::setw(14) << worst_mu << std::setw(14) << worst_p << "\n";
    per_system.push_back({{"system", shipped.name}, {"arms", shipped.spec.arms.size()}, {"poses", a.samples},
                          {"passed", ok}, {"unreached", unreached}, {"max_lambda_error", toJson(worst_L)},
                          {"max_mu_error", toJson(worst_mu)}, {"max_p_error", toJson(worst_p)}});
  }
  out << "\nLambda, mu, p: the largest relative difference between the additive model and the closed chain's\n"
               "constrained dynamics (must be round-off). result: "
            << (all ? "PASSED" : "FAILED") << "\n";
  if (folder) {
    nlohmann::json manifest = provenance();
    manifest["study"] = "theorem3";
    manifest["seed"] = a.seed;
    manifest["samples_per_system"] = a.samples;
    manifest["inputs"] = inputs;
    manifest["systems_files"] = systemsFilesJson(registry.userFiles());
    manifest["passed"] = all;
    manifest["outputs"] = {"theorem3.csv"};
    folder->write("manifest.json", manifest.dump(2) + "\n");
    folder->commit();
    out << "wrote " << (folder->final() / "theorem3.csv").string() << " and manifest.json\n";
  }
  if (a.json) {
    nlohmann::json doc = {{"command", "theorem3"}, {"seed", a.seed}, {"samples_per_system", a.samples},
                          {"systems", per_system}, {"passed", all}};
    if (folder) doc["folder"] = folder->final().string();
    printJson(doc);
  }
  return all ? 0 : 1;
}

}  // namespace

std::function<int()> addTheorem3Command(CLI::App& app) {
  auto args = std::make_shared<Theorem3Args>();
  CLI::App* sub = app.add_subcommand("theorem3", "Theorem 3 (augmented object) on multi-arm closed chains: shipped or your registry's");
  sub->add_option("systems", args->systems, "Multi-arm systems by name (default: all shipped, or all of --systems)");
  addSystemsOption(*sub, args->systems_files);
  sub->add_option("--object-pose", args->object_pose, "Check one object pose x,y,z,roll,pitch,yaw (world frame, URDF rpy) instead of random ones");
  sub->add_option("--samples", args->samples, "Object poses per system (default 50)");
  sub->add_option("--seed", args->seed, "Seed (default 20261213)");
  sub->add_option("--out", args->out, "Run folder to create (theorem3.csv, manifest.json)");
  sub->add_flag("--json", args->json, "Print one JSON document instead of the table");
  sub->add_flag("--quiet", args->quiet, "No progress on stderr");
  return [sub, args]() { return sub->parsed() ? runTheorem3(*args) : -1; };
}

}  // namespace opspace::studies::cli
