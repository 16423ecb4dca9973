// `opspace theorem1`: Theorem 1 (dynamic consistency) verified over seeded sweeps of every
// shipped robot, the robots of a user registry (--systems FILE.toml), or one URDF
// (--urdf FILE --tip LINK [--point x,y,z] [--task T]); analysis/dynamic_consistency. Prints a summary per robot; with --out writes
// theorem1.csv (one row per configuration), uniqueness.csv (residual against the distance of a
// generalized inverse from Jbar) and manifest.json. Exit code 1 if any check fails.

#include <limits>
#include <Simbody.h>

#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <random>

#include <opspace/analysis/sampling_ranges.hpp>
#include <opspace/io/csv_writer.hpp>
#include <opspace/analysis/dynamic_consistency.hpp>
#include <opspace/compute.hpp>
#include "cli_common.hpp"
#include "inspect_command.hpp"
#include <opspace/io/detail/json_eigen.hpp>
#include <opspace/studies/detail/run_folder.hpp>
#include <opspace/systems/shipped_robots.hpp>
#include <opspace/systems/system_registry.hpp>
#include <opspace/io/number_list.hpp>
#include <opspace/studies/usage_error.hpp>

namespace opspace::studies::cli {
namespace {

struct Theorem1Args {
  std::vector<std::string> systems_files;
  std::string urdf, tip, point = "0,0,0", task = "full";
  int samples = 50;
  long long seed = 20261213;
  std::string out;
  bool json = false;
};

int runTheorem1(const Theorem1Args& a) {
  if (a.samples < 1 || a.samples > 1000000) throw UsageError("--samples must be in [1, 1000000], got " + std::to_string(a.samples));
  if (a.seed < 0 || a.seed > 4294967295LL) throw UsageError("--seed must be in [0, 4294967295], got " + std::to_string(a.seed));
  const SystemRegistry registry = SystemRegistry::withFiles(a.systems_files);  // every entry checked before any output
  std::vector<ShippedRobot> robots;
  if (!a.urdf.empty()) {
    if (!a.systems_files.empty()) throw UsageError("--urdf checks one file; it takes no --systems");
    if (a.tip.empty()) throw UsageError("--urdf needs --tip LINK (the link carrying the operational point)");
    if (!std::filesystem::is_regular_file(a.urdf)) throw UsageError("--urdf: '" + a.urdf + "' does not exist or is not a file");
    ShippedRobot r;
    r.name = std::filesystem::path(a.urdf).stem().string();
    r.urdf_path = a.urdf;
    r.tip = a.tip;
    const Eigen::VectorXd p = parseNumberList(a.point, "--point");
    if (p.size() != 3) throw UsageError("--point needs 3 values, got " + std::to_string(p.size()));
    r.point = p;
    r.task = a.task;
    robots.push_back(r);
  } else {
    if (!a.tip.empty() || a.point != "0,0,0" || a.task != "full")
      throw UsageError("--tip, --point and --task go with --urdf FILE (a registry names its own)");
    robots = a.systems_files.empty() ? registry.robots() : registry.userRobots();
    if (robots.empty()) throw UsageError("--systems: no robot entry (a table with urdf = ...) in the files given");
  }
  // Every robot loaded (and its point checked) before anything is written.
  std::vector<RobotModel> models;
  std::vector<nlohmann::json> warnings;
  for (const auto& robot : robots) {
    models.push_back(RobotModel::fromUrdfFile(robot.urdf_path));
    warnings.push_back(reportWarnings(models.back()));
    PointArgs pa;  // the tip and the task checked as the other commands check them
    pa.tip = robot.tip;
    pa.task = robot.task;
    (void)parsePoint(models.back(), robot.urdf_path, pa);
  }
  std::ostream& out = textOut(a.json);
  nlohmann::json per_robot = nlohmann::json::array();
  std::unique_ptr<RunFolder> folder;
  std::unique_ptr<CsvWriter> rows_csv, unique_csv;
  if (!a.out.empty()) {
    folder = std::make_unique<RunFolder>(a.out);
    std::ostream& rows_file = folder->open("theorem1.csv");
    std::ostream& unique_file = folder->open("uniqueness.csv");
    rows_csv = std::make_unique<CsvWriter>(
        rows_file, std::vector<std::string>{"robot", "sample", "kind", "n", "m", "cond_A", "cond_Lambda_inv", "J_Jbar_minus_I",
                                            "eq20_Jbar", "eq20_pseudo_inverse", "eq20_damped_least_squares",
                                            "minimum_energy", "tolerance", "energy_tolerance", "passed"});
    unique_csv = std::make_unique<CsvWriter>(
        unique_file, std::vector<std::string>{"robot", "sample", "distance", "eq20_residual", "lower_bound"});
  }
  out << "Theorem 1 (dynamic consistency, eqs. 19-21) over " << a.samples
            << " random configurations per robot, plus every joint at its lower and at its upper limit (seed "
            << a.seed << ")\n\n"
            << std::left << std::setw(14) << "robot" << std::right << std::setw(6) << "n x m" << std::setw(8) << "ok"
            << std::setw(8) << "sing." << std::setw(14) << "|JJbar-I|" << std::setw(14) << "eq20 Jbar" << std::setw(14)
            << "eq20 J+ min" << std::setw(14) << "eq20 DLS min" << std::setw(14) << "min-energy" << "\n";
  bool all = true;
  nlohmann::json inputs = nlohmann::json::array();
  for (size_t ri = 0; ri < robots.size(); ++ri) {
    const ShippedRobot& robot = robots[ri];
    const RobotModel& model = models[ri];
    inputs.push_back({{"robot", robot.name}, {"urdf", robot.urdf_path}, {"fnv1a64", fileHash(robot.urdf_path)},
                      {"tip", robot.tip}, {"task", robot.task}, {"warnings", warnings[ri]}});
    OperationalPoint point;
    point.link = robot.tip;
    point.p_L = robot.point;
    point.task = TaskSelection::parse(robot.task);
    std::mt19937 rng(static_cast<unsigned>(a.seed));
    // The joint limits, with the study rules for placeholder, over-a-turn and zero-width ones.
    const SamplingRanges ranges = samplingRanges(model);
    for (const std::string& note : ranges.notes) std::cerr << "opspace: warning: " << robot.name << ": " << note << "\n";
    inputs.back()["sampling_notes"] = ranges.notes;
    auto pick = [&](int i, int mode) {
      const double l = ranges.lo(i), h = ranges.hi(i);
      if (mode == 1) return l;
      if (mode == 2) return h;
      return std::uniform_real_distribution<double>(l, h)(rng);
    };
    int ok = 0, singular = 0;
    double worst_gen = 0, worst_eq20 = 0, worst_energy = 0, min_pinv = std::numeric_limits<double>::infinity(), min_dls = std::numeric_limits<double>::infinity();
    int nn = 0, mm = 0;
    const Model api = Model::referencing(model, {point});
    Data data(api);
    for (int k = 0; k < a.samples + 2; ++k) {
      const int mode = k < a.samples ? 0 : k - a.samples + 1;
      Eigen::VectorXd q(model.nq());
      for (int i = 0; i < model.nq(); ++i) q(i) = pick(i, mode);
      compute(api, data, q, Eigen::VectorXd::Zero(model.nv()));
      const OperationalSpaceModel& osm = data.result();
      const char* kind = mode == 0 ? "random" : (mode == 1 ? "lower_limits" : "upper_limits");
      if (osm.singular) {
        ++singular;
        if (rows_csv) {
          rows_csv->cell(robot.name).cell(k).cell(kind);
          for (int c = 0; c < 11; ++c) rows_csv->empty();  // no Lambda, no check at a singularity
          rows_csv->cell("singular").endRow();
        }
        continue;
      }
      DynamicConsistencyOptions opt;
      opt.seed = static_cast<unsigned>(a.seed) + static_cast<unsigned>(k);
      const DynamicConsistencyReport r = checkDynamicConsistency(osm, opt);
      nn = r.n;
      mm = r.m;
      ok += r.passed();
      all = all && r.passed();
      worst_gen = std::max(worst_gen, r.generalized_inverse);
      worst_eq20 = std::max(worst_eq20, r.eq20);
      worst_energy = std::max(worst_energy, r.minimum_energy);
      if (r.n > r.m) {
        min_pinv = std::min(min_pinv, r.eq20_pseudo_inverse);
        min_dls = std::min(min_dls, r.eq20_damped);
      }
      if (rows_csv) {
        rows_csv->cell(robot.name).cell(k).cell(kind).cell(r.n).cell(r.m).cell(r.cond_A).cell(r.cond_Lambda_inv)
            .cell(r.generalized_inverse).cell(r.eq20).cell(r.eq20_pseudo_inverse).cell(r.eq20_damped)
            .cell(r.minimum_energy).cell(r.tolerance).cell(r.energy_tolerance).cell(r.passed() ? "yes" : "no").endRow();
        for (const auto& u : r.uniqueness)
          unique_csv->cell(robot.name).cell(k).cell(u.distance).cell(u.eq20_residual).cell(r.uniqueness_slope * u.distance)
              .endRow();
      }
    }
    out << std::left << std::setw(14) << robot.name << std::right << std::setw(6)
              << (std::to_string(nn) + "x" + std::to_string(mm)) << std::setw(8) << ok << std::setw(8) << singular
              << std::setprecision(3) << std::setw(14) << worst_gen << std::setw(14) << worst_eq20;
    if (std::isfinite(min_pinv))
      out << std::setw(14) << min_pinv << std::setw(14) << min_dls;
    else
      out << std::setw(14) << "(n = m)" << std::setw(14) << "(n = m)";
    out << std::setw(14) << worst_energy << "\n";
    const bool redundant = std::isfinite(min_pinv);
    per_robot.push_back({{"robot", robot.name}, {"n", nn}, {"m", mm}, {"samples", a.samples + 2}, {"passed", ok},
                         {"singular", singular}, {"max_J_Jbar_minus_I", toJson(worst_gen)}, {"max_eq20_Jbar", toJson(worst_eq20)},
                         {"min_eq20_pseudo_inverse", redundant ? toJson(min_pinv) : nlohmann::json(nullptr)},
                         {"min_eq20_damped_least_squares", redundant ? toJson(min_dls) : nlohmann::json(nullptr)},
                         {"max_minimum_energy", toJson(worst_energy)}});
  }
  out << "\neq20: ||J A^-1 (I - J^T J#^T)|| / ||J A^-1|| for J# = Jbar (must be round-off), the pseudo-inverse\n"
               "J+ and damped least squares (smallest over the sweep: they leak). With n = m the generalized\n"
               "inverse is unique (J^-1), so there is nothing to compare. result: "
            << (all ? "PASSED" : "FAILED") << "\n";
  if (folder) {
    nlohmann::json manifest = provenance();
    manifest["study"] = "theorem1";
    manifest["seed"] = a.seed;
    manifest["samples_per_robot"] = a.samples;
    manifest["inputs"] = inputs;
    manifest["systems_files"] = systemsFilesJson(registry.userFiles());
    manifest["passed"] = all;
    manifest["outputs"] = {"theorem1.csv", "uniqueness.csv"};
    folder->write("manifest.json", manifest.dump(2) + "\n");
    folder->commit();
    out << "wrote " << (folder->final() / "theorem1.csv").string() << ", uniqueness.csv and manifest.json\n";
  }
  if (a.json) {
    nlohmann::json doc = {{"command", "theorem1"}, {"seed", a.seed}, {"samples_per_robot", a.samples},
                          {"robots", per_robot}, {"passed", all}};
    if (folder) doc["folder"] = folder->final().string();
    printJson(doc);
  }
  return all ? 0 : 1;
}

}  // namespace

std::function<int()> addTheorem1Command(CLI::App& app) {
  auto args = std::make_shared<Theorem1Args>();
  CLI::App* sub = app.add_subcommand("theorem1", "Theorem 1 (dynamic consistency) over seeded sweeps: every shipped robot, your registry's, or one URDF");
  addSystemsOption(*sub, args->systems_files);
  sub->add_option("--urdf", args->urdf, "Check one URDF instead (with --tip)");
  sub->add_option("--tip", args->tip, "With --urdf: the link carrying the operational point");
  sub->add_option("--point", args->point, "With --urdf: the point in the tip link's frame, x,y,z (default 0,0,0)");
  sub->add_option("--task", args->task, "With --urdf: task coordinates (full, position, planar, or axes; default full)");
  sub->add_option("--samples", args->samples, "Random configurations per robot (default 50)");
  sub->add_option("--seed", args->seed, "Seed (default 20261213)");
  sub->add_option("--out", args->out, "Run folder to create (theorem1.csv, uniqueness.csv, manifest.json)");
  sub->add_flag("--json", args->json, "Print one JSON document instead of the table");
  return [sub, args]() { return sub->parsed() ? runTheorem1(*args) : -1; };
}

}  // namespace opspace::studies::cli
