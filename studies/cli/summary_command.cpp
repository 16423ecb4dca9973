// `opspace summary`: the main job for now. For every shipped robot at its nominal
// configuration: the operational-space model, its identity residuals, and eq. (22) checked
// against Simbody's forward dynamics. Optionally writes CSV + manifest to a run folder.

#include <Simbody.h>

#include <chrono>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include <opspace/io/csv_writer.hpp>
#include <opspace/analysis/consistency_checks.hpp>
#include <opspace/compute.hpp>
#include "cli_common.hpp"
#include "inspect_command.hpp"
#include <opspace/io/detail/json_eigen.hpp>
#include <opspace/model/robot_model.hpp>
#include <opspace/dynamics/operational_space_model.hpp>
#include <opspace/systems/shipped_robots.hpp>
#include <opspace/studies/detail/run_folder.hpp>
#include <opspace/studies/usage_error.hpp>

namespace opspace::studies::cli {
namespace {

struct SummaryArgs {
  std::string out;  ///< run folder to create; empty: print only
  bool json = false;
};

struct Row {
  std::string robot;
  int n = 0, m = 0;
  double cond = 0, lambda_min = 0, lambda_max = 0;
  bool singular = false;
  IdentityResiduals id;
  double eq22 = 0;
};

int runSummary(const SummaryArgs& a) {
  std::ostream& out = textOut(a.json);
  const auto robots = loadShippedRobots();
  std::vector<Row> rows;
  nlohmann::json inputs = nlohmann::json::array();
  for (const auto& r : robots) {
    const RobotModel model = RobotModel::fromUrdfFile(r.urdf_path);
    OperationalPoint point;
    point.link = r.tip;
    point.p_L = r.point;
    point.task = TaskSelection::parse(r.task);
    SimTK::State state = model.defaultState();
    // A fixed, non-zero velocity so that mu exercises the Coriolis terms.
    Eigen::VectorXd qdot(model.nv());
    for (int i = 0; i < model.nv(); ++i) qdot(i) = (i % 2 ? -0.5 : 0.5);
    model.setState(state, r.nominal_q, qdot);  // for eq. 22's check against Simbody's forward dynamics
    const Model api = Model::referencing(model, {point});
    Data data(api);
    compute(api, data, r.nominal_q, qdot);
    const OperationalSpaceModel& osm = data.result();
    Row row;
    row.robot = r.name;
    row.n = model.nv();
    row.m = point.task.size();
    row.cond = osm.cond_Lambda_inv;
    row.singular = osm.singular;
    if (osm.Lambda) {
      row.lambda_min = (*osm.Lambda_eigenvalues)(0);
      row.lambda_max = (*osm.Lambda_eigenvalues)(row.m - 1);
      row.id = checkIdentities(osm);
      row.eq22 = checkTaskDynamics(model, state, osm, Eigen::VectorXd::Ones(row.m));
    }
    rows.push_back(row);
    inputs.push_back({{"robot", r.name}, {"urdf", r.urdf_path}, {"fnv1a64", fileHash(r.urdf_path)},
                      {"tip", r.tip}, {"task", r.task}, {"q", toJson(r.nominal_q)},
                      {"qdot", toJson(qdot)}});
  }

  out << "opspace summary: operational-space model of every shipped robot at its nominal "
               "configuration\n";
  out << std::left << std::setw(14) << "robot" << std::right << std::setw(3) << "n"
            << std::setw(3) << "m" << std::setw(12) << "cond(L^-1)" << std::setw(12)
            << "eig(L)min" << std::setw(12) << "eig(L)max" << std::setw(11) << "|JJbar-I|"
            << std::setw(11) << "|N^2-N|" << std::setw(11) << "|JA^-1N^T|" << std::setw(11)
            << "eq.22 res" << "\n";
  for (const auto& r : rows) {
    out << std::left << std::setw(14) << r.robot << std::right << std::setw(3) << r.n
              << std::setw(3) << r.m << std::setprecision(4) << std::setw(12) << r.cond;
    if (r.singular) {
      out << "  singular\n";
      continue;
    }
    out << std::setw(12) << r.lambda_min << std::setw(12) << r.lambda_max
              << std::setprecision(2) << std::setw(11) << r.id.J_Jbar_minus_I << std::setw(11)
              << r.id.NT_squared_minus_NT << std::setw(11) << r.id.J_Ainv_N << std::setw(11)
              << r.eq22 << "\n";
  }

  nlohmann::json doc;
  if (a.json) {
    doc["command"] = "summary";
    doc["robots"] = nlohmann::json::array();
    for (const auto& r : rows) {
      nlohmann::json j = {{"robot", r.robot}, {"n", r.n}, {"m", r.m}, {"singular", r.singular},
                          {"cond_Lambda_inv", toJson(r.cond)}};
      const bool have = !r.singular;
      j["Lambda_eig_min"] = have ? toJson(r.lambda_min) : nlohmann::json(nullptr);
      j["Lambda_eig_max"] = have ? toJson(r.lambda_max) : nlohmann::json(nullptr);
      j["J_Jbar_minus_I"] = have ? toJson(r.id.J_Jbar_minus_I) : nlohmann::json(nullptr);
      j["NT2_minus_NT"] = have ? toJson(r.id.NT_squared_minus_NT) : nlohmann::json(nullptr);
      j["J_Ainv_NT"] = have ? toJson(r.id.J_Ainv_N) : nlohmann::json(nullptr);
      j["eq22_residual"] = have ? toJson(r.eq22) : nlohmann::json(nullptr);
      doc["robots"].push_back(j);
    }
    doc["inputs"] = inputs;
  }
  if (a.out.empty()) {
    if (a.json) printJson(doc);
    return 0;
  }
  RunFolder folder(a.out);
  {
    std::ostream& file = folder.open("summary.csv");
    CsvWriter csv(file, {"robot", "n", "m", "singular", "cond_Lambda_inv", "Lambda_eig_min", "Lambda_eig_max",
                         "J_Jbar_minus_I", "NT2_minus_NT", "J_Ainv_NT", "eq22_residual"});
    for (const auto& r : rows) {
      csv.cell(r.robot).cell(r.n).cell(r.m).cell(r.singular ? 1 : 0).cell(r.cond);
      if (r.singular) {
        for (int k = 0; k < 6; ++k) csv.empty();  // no Lambda at a singularity
      } else {
        csv.cell(r.lambda_min).cell(r.lambda_max).cell(r.id.J_Jbar_minus_I).cell(r.id.NT_squared_minus_NT)
            .cell(r.id.J_Ainv_N).cell(r.eq22);
      }
      csv.endRow();
    }
  }
  nlohmann::json manifest = provenance();
  manifest["study"] = "summary";
  manifest["seed"] = nullptr;
  manifest["inputs"] = inputs;
  manifest["outputs"] = {"summary.csv"};
  folder.write("manifest.json", manifest.dump(2) + "\n");
  folder.commit();
  const std::filesystem::path final_dir = folder.final();
  out << "wrote " << (final_dir / "summary.csv").string() << " and manifest.json\n";
  if (a.json) {
    doc["folder"] = final_dir.string();
    printJson(doc);
  }
  return 0;
}

}  // namespace

std::function<int()> addSummaryCommand(CLI::App& app) {
  auto args = std::make_shared<SummaryArgs>();
  CLI::App* sub = app.add_subcommand(
      "summary", "Operational-space model and its checks for every shipped robot (main job)");
  sub->add_option("--out", args->out, "Run folder to create (CSV + manifest.json)");
  sub->add_flag("--json", args->json, "Print one JSON document instead of the table");
  return [sub, args]() { return sub->parsed() ? runSummary(*args) : -1; };
}

std::function<int()> addRobotsCommand(CLI::App& app) {
  CLI::App* sub = app.add_subcommand("robots", "List the shipped robots");
  return [sub]() {
    if (!sub->parsed()) return -1;
    for (const auto& r : loadShippedRobots())
      std::cout << std::left << std::setw(14) << r.name << " tip " << std::setw(12) << r.tip
                << " " << r.urdf_path << "\n";
    return 0;
  };
}

}  // namespace opspace::studies::cli
