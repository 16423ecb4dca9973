// `opspace theorem2`: Theorem 2 (reduced effective inertia, eq. 29) on macro/mini systems: the
// shipped ones (systems/macro_mini.toml), those of a user registry (--systems FILE.toml,
// docs/systems.md), or one description of the whole split at a joint (--urdf FILE
// --mini-first-joint JOINT --tip LINK); analysis/reduced_effective_inertia.
//   opspace theorem2 SYSTEM --q ...           the check at one configuration (default: nominal)
//   opspace theorem2 [SYSTEM...] --samples N  a seeded sweep (uniform within the joint limits,
//                                             plus all-lower and all-upper), with --out a run
//                                             folder: theorem2_<system>.csv (one row per
//                                             sample), summary.csv, manifest.json
//   opspace theorem2 --urdf FILE --mini-first-joint J --tip L [--q ...]
//                                             the same on FILE split at J; --q in FILE's
//                                             coordinate order; the split is checked against
//                                             FILE loaded whole (A and J agree)
// Exit code 1 if the theorem fails anywhere (beyond round-off), 2 for bad arguments.

#include <limits>
#include <Simbody.h>

#include <Eigen/Eigenvalues>

#include <chrono>
#include <filesystem>
#include <optional>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <random>
#include <sstream>

#include "cli_common.hpp"
#include "inspect_command.hpp"
#include <opspace/analysis/sampling_ranges.hpp>
#include <opspace/io/csv_writer.hpp>
#include <opspace/io/detail/json_eigen.hpp>
#include <opspace/io/number_list.hpp>
#include <opspace/compute.hpp>
#include <opspace/io/progress.hpp>
#include <opspace/systems/macro_mini_systems.hpp>
#include <opspace/systems/system_registry.hpp>
#include <opspace/errors.hpp>
#include <opspace/dynamics/joint_space_dynamics.hpp>
#include <opspace/dynamics/task_jacobian.hpp>
#include <opspace/analysis/reduced_effective_inertia.hpp>
#include <opspace/studies/detail/run_folder.hpp>
#include <opspace/studies/usage_error.hpp>

namespace opspace::studies::cli {
namespace {

struct Theorem2Args {
  std::vector<std::string> systems, systems_files;
  std::string urdf, mini_first_joint, tip, point = "0,0,0", task = "full";
  int samples = 0;
  long long seed = 20261213;
  std::string q, out;
  bool quiet = false, json = false;
};

std::string joined(const Eigen::VectorXd& v, const char* sep) {
  std::ostringstream os;
  os << std::setprecision(10);
  for (Eigen::Index i = 0; i < v.size(); ++i) os << (i ? sep : "") << v(i);
  return os.str();
}

// A and J through the public API (the kernel where it applies), then eq. 29's check.
ReducedInertiaCheck checkAt(const MacroMiniModel& mm, const Model& api, Data& data, const Eigen::VectorXd& q) {
  compute(api, data, q, Eigen::VectorXd::Zero(api.nv()));
  const OperationalSpaceModel& r = data.result();
  return checkReducedInertia(r.joint.A, r.task.J, mm.partition.macro, mm.partition.mini);
}

int printOne(const MacroMiniModel& mm, const Eigen::VectorXd& q, bool json, bool split) {
  std::ostream& out = textOut(json);
  const OperationalPoint point = mm.shipped.operationalPoint();
  const Model api(mm.model, {point});
  Data data(api);
  const ReducedInertiaCheck c = checkAt(mm, api, data, q);
  const SplitCheck split_check = split ? checkSplit(RobotModel::fromUrdfFile(mm.shipped.macro_path), mm, q) : SplitCheck{};
  const bool verdict = c.holds && split_check.passed();
  out << mm.shipped.name << ": " << mm.shipped.description << "\n"
            << "task " << point.task.describe() << " at " << point.link << "; macro coordinates "
            << mm.partition.macro.size() << ", mini " << mm.partition.mini.size() << "\n";
  for (size_t i = 0; i < mm.model->coordinateNames().size(); ++i)
    out << (i ? ", " : "q: ") << mm.model->coordinateNames()[i] << " = " << q(static_cast<Eigen::Index>(i));
  out << "\n\n";
  out << std::setw(4) << "k" << std::setw(20) << "lambda_k(combined)" << std::setw(18) << "lambda_k(mini)"
            << std::setw(16) << "rel. margin" << "\n";
  const Eigen::Index m = c.mu.size();
  for (Eigen::Index i = 0; i < m; ++i) {
    out << std::setw(4) << i + 1 << std::setprecision(6) << std::setw(20) << 1.0 / c.mu(i) << std::setw(18);
    if (c.mu_mini(i) > c.tolerance)
      out << 1.0 / c.mu_mini(i);
    else
      out << "inf (singular)";
    out << std::setw(16) << c.relative_margin(i) << "\n";
  }
  out << "\nLoewner: smallest eigenvalue of Lambda^-1 - Lambda_mini^-1 = " << c.loewner_min
            << " (round-off allowance " << c.tolerance << ")\n"
            << "closed form Jt_M S^-1 Jt_M^T against the direct difference: " << c.closed_form_residual << "\n"
            << "|Jt_M| (free-mini macro Jacobian; 0 <=> equality): " << c.free_mini_jacobian_norm << "\n";
  // Directions of equality: u with u^T Jt_M = 0, i.e. eigenvectors of the Loewner gap at zero.
  const Eigen::MatrixXd gap = c.Lambda_inv - c.Lambda_mini_inv;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> gap_eig(0.5 * (gap + gap.transpose()));
  nlohmann::json equality = nlohmann::json::array();
  for (Eigen::Index i = 0; i < gap.rows(); ++i)
    if (gap_eig.eigenvalues()(i) <= 1e-12 * c.mu.maxCoeff()) {
      out << "equality along u = [" << gap_eig.eigenvectors().col(i).transpose()
                << "] (the free mini isolates the effector from the macro there)\n";
      equality.push_back(toJson(Eigen::VectorXd(gap_eig.eigenvectors().col(i))));
    }
  out << "\n"
            << "effective mass along each task axis (1 / u^T Lambda^-1 u):\n"
            << std::setw(8) << "axis" << std::setw(14) << "combined" << std::setw(14) << "mini alone" << std::setw(14)
            << "macro alone" << "\n";
  std::vector<std::string> axes;
  std::stringstream names(point.task.describe());
  for (std::string axis; std::getline(names, axis, ',');) axes.push_back(axis);
  nlohmann::json masses = nlohmann::json::array();
  for (Eigen::Index i = 0; i < m; ++i) {
    const Eigen::VectorXd u = Eigen::VectorXd::Unit(m, i);
    const double combined = effectiveMass(c.Lambda_inv, u), mini = effectiveMass(c.Lambda_mini_inv, u),
                 macro = effectiveMass(c.Lambda_macro_inv, u);
    out << std::setw(8) << axes[static_cast<size_t>(i)] << std::setw(14) << combined << std::setw(14) << mini
        << std::setw(14) << macro << "\n";
    masses.push_back({{"axis", axes[static_cast<size_t>(i)]}, {"combined", toJson(combined)}, {"mini_alone", toJson(mini)},
                      {"macro_alone", toJson(macro)}});
  }
  if (split)
    out << "\nsplit at the mini's first joint, against " << mm.shipped.macro_path << " loaded whole: |dA|/|A| = "
        << split_check.A << ", |dJ|/|J| = " << split_check.J << ", pose of the point " << split_check.pose << " (bound 1e-10)\n";
  out << "\nresult: " << (c.holds ? "HOLDS" : "VIOLATED") << (!split_check.passed() ? " (the split FAILED)" : "")
      << "\n";
  if (json) {
    Eigen::VectorXd combined(m);
    nlohmann::json mini = nlohmann::json::array();
    for (Eigen::Index i = 0; i < m; ++i) {
      combined(i) = 1.0 / c.mu(i);
      mini.push_back(c.mu_mini(i) > c.tolerance ? toJson(1.0 / c.mu_mini(i)) : nlohmann::json(nullptr));  // null: singular
    }
    nlohmann::json doc = {{"command", "theorem2"}, {"system", mm.shipped.name}, {"description", mm.shipped.description},
                          {"task", point.task.describe()}, {"coordinates", mm.model->coordinateNames()}, {"q", toJson(q)},
                          {"macro_coordinates", mm.partition.macro}, {"mini_coordinates", mm.partition.mini},
                          {"lambda_combined", toJson(combined)}, {"lambda_mini", mini}, {"relative_margin", toJson(c.relative_margin)},
                          {"worst_k", c.worst_k}, {"loewner_min", toJson(c.loewner_min)}, {"tolerance", toJson(c.tolerance)},
                          {"closed_form_residual", toJson(c.closed_form_residual)},
                          {"free_mini_jacobian_norm", toJson(c.free_mini_jacobian_norm)}, {"equality_directions", equality},
                          {"effective_masses", masses}, {"holds", c.holds}};
    if (split) doc["split"] = {{"file", mm.shipped.macro_path}, {"A_residual", toJson(split_check.A)},
                               {"J_residual", toJson(split_check.J)}, {"pose_residual", toJson(split_check.pose)},
                               {"passed", split_check.passed()}};
    doc["passed"] = verdict;
    printJson(doc);
  }
  return verdict ? 0 : 1;
}

int runTheorem2(const Theorem2Args& a) {
  if (a.seed < 0 || a.seed > 4294967295LL) throw UsageError("--seed must be in [0, 4294967295], got " + std::to_string(a.seed));
  const SystemRegistry registry = SystemRegistry::withFiles(a.systems_files);  // every entry checked before any output
  std::vector<ShippedMacroMini> systems;
  const bool one_shot = !a.urdf.empty();
  if (one_shot) {
    if (!a.systems.empty() || !a.systems_files.empty())
      throw UsageError("--urdf checks the system of one file; it takes no system names and no --systems");
    if (a.mini_first_joint.empty()) throw UsageError("--urdf needs --mini-first-joint JOINT (where the mini starts)");
    if (a.tip.empty()) throw UsageError("--urdf needs --tip LINK (the mini's link carrying the operational point)");
    if (!std::filesystem::is_regular_file(a.urdf)) throw UsageError("--urdf: '" + a.urdf + "' does not exist or is not a file");
    const Eigen::VectorXd p = parseNumberList(a.point, "--point");
    if (p.size() != 3) throw UsageError("--point needs 3 values, got " + std::to_string(p.size()));
    systems.push_back(macroMiniFromCombinedUrdf(a.urdf, a.mini_first_joint, a.tip, p, a.task));
  } else {
    if (!a.mini_first_joint.empty() || !a.tip.empty() || a.point != "0,0,0" || a.task != "full")
      throw UsageError("--mini-first-joint, --tip, --point and --task go with --urdf FILE (a registry names its own)");
    if (!a.systems.empty()) {
      for (const auto& name : a.systems) systems.push_back(registry.macroMini(name));
    } else if (!a.systems_files.empty()) {  // the user's systems (name the shipped ones to add them)
      systems = registry.userMacroMiniSystems();
      if (systems.empty()) throw UsageError("--systems: no macro/mini system in the files given");
    } else {
      systems = registry.macroMiniSystems();
    }
  }
  if (!a.q.empty()) {
    if (systems.size() != 1) throw UsageError("--q needs exactly one system");
    if (a.samples != 0 || !a.out.empty()) throw UsageError("--q checks one configuration; it takes no --samples or --out");
    const MacroMiniModel mm = loadMacroMini(systems[0]);
    reportWarnings(*mm.model);
    const Eigen::VectorXd given = parseNumberList(a.q, "--q");
    if (given.size() != mm.model->nq())
      throw UsageError("--q has " + std::to_string(given.size()) + " values; " + systems[0].name + " has " +
                       std::to_string(mm.model->nq()) + " coordinates");
    Eigen::VectorXd q = given;
    if (one_shot) {  // given in the file's order
      const std::vector<int> idx = splitCoordinateIndex(RobotModel::fromUrdfFile(a.urdf), *mm.model);
      for (size_t i = 0; i < idx.size(); ++i) q(idx[i]) = given(static_cast<Eigen::Index>(i));
    }
    return printOne(mm, q, a.json, one_shot);
  }
  if (a.samples == 0) {
    if (systems.size() != 1) throw UsageError("give one system (or --samples N for a sweep)");
    const MacroMiniModel mm = loadMacroMini(systems[0]);
    reportWarnings(*mm.model);
    return printOne(mm, systems[0].nominal_q, a.json, one_shot);
  }
  if (a.samples < 1 || a.samples > 10000000) throw UsageError("--samples must be in [1, 10000000], got " + std::to_string(a.samples));
  std::ostream& out = textOut(a.json);
  nlohmann::json per_system = nlohmann::json::array();
  std::unique_ptr<RunFolder> folder;
  if (!a.out.empty()) folder = std::make_unique<RunFolder>(a.out);

  std::ostringstream summary_text;
  CsvWriter summary(summary_text, {"system", "samples", "violations", "mini_singular_samples", "smallest_relative_margin",
                                   "worst_k", "worst_q", "largest_loewner_violation", "max_closed_form_residual",
                                   "max_free_mini_jacobian", "equality"});
  out << "Theorem 2 (eq. 29) over " << a.samples << " random configurations per system, plus all joints at their "
            << "lower and at their upper limits (seed " << a.seed << ")\n\n"
            << std::left << std::setw(20) << "system" << std::right << std::setw(10) << "samples" << std::setw(11)
            << "violations" << std::setw(14) << "min margin" << std::setw(8) << "at k" << std::setw(14) << "max |Jt_M|"
            << std::setw(14) << "closed form" << "\n";
  bool all = true;
  nlohmann::json inputs = nlohmann::json::array();
  for (const auto& shipped : systems) {
    const MacroMiniModel mm = loadMacroMini(shipped);
    const nlohmann::json warnings = reportWarnings(*mm.model);
    inputs.push_back({{"system", shipped.name}, {"macro", shipped.macro_path}, {"macro_fnv1a64", fileHash(shipped.macro_path)},
                      {"mini", shipped.mini_path}, {"mini_fnv1a64", fileHash(shipped.mini_path)},
                      {"tip", shipped.tip}, {"task", shipped.task}});
    if (one_shot) inputs.back()["mini_first_joint"] = a.mini_first_joint;
    inputs.back()["warnings"] = warnings;
    const OperationalPoint point = shipped.operationalPoint();
    const RobotModel& model = *mm.model;
    std::unique_ptr<CsvWriter> csv;
    const Eigen::Index m = point.task.size();
    if (folder) {
      std::ostream& file = folder->open("theorem2_" + shipped.name + ".csv");
      std::vector<std::string> columns{"sample", "kind"};
      for (const auto& n : model.coordinateNames()) columns.push_back("q_" + n);
      for (Eigen::Index k = 1; k <= m; ++k) columns.push_back("relative_margin_" + std::to_string(k));
      for (const char* c : {"loewner_min", "tolerance", "closed_form_residual", "free_mini_jacobian", "mini_singular", "holds"})
        columns.emplace_back(c);
      csv = std::make_unique<CsvWriter>(file, columns);
    }
    std::mt19937 rng(static_cast<unsigned>(a.seed));
    const SamplingRanges ranges = samplingRanges(model);  // the study rules for odd limits
    for (const std::string& note : ranges.notes) std::cerr << "opspace: warning: " << shipped.name << ": " << note << "\n";
    inputs.back()["sampling_notes"] = ranges.notes;
    const Eigen::VectorXd& lo = ranges.lo;
    const Eigen::VectorXd& hi = ranges.hi;
    const Model api(mm.model, {point});
    Data data(api);
    long violations = 0, singular = 0;
    double worst = std::numeric_limits<double>::infinity(), worst_loewner = 0, worst_closed = 0, max_free = 0;
    int worst_k = 0;
    Eigen::VectorXd worst_q;
    const int total = a.samples + 2;
    ProgressDisplay progress("theorem2 " + shipped.name, "samples", total, a.quiet);
    for (int k = 0; k < total; ++k) {
      const int mode = k < a.samples ? 0 : k - a.samples + 1;
      Eigen::VectorXd q(model.nq());
      for (Eigen::Index i = 0; i < model.nq(); ++i) {
        const double l = lo(i), h = hi(i);
        q(i) = mode == 1 ? l : mode == 2 ? h : std::uniform_real_distribution<double>(l, h)(rng);
      }
      const ReducedInertiaCheck c = checkAt(mm, api, data, q);
      violations += c.holds ? 0 : 1;
      singular += c.mini_singular ? 1 : 0;
      if (c.worst_margin < worst) {
        worst = c.worst_margin;
        worst_k = c.worst_k;
        worst_q = q;
      }
      worst_loewner = std::max(worst_loewner, -c.loewner_min);
      worst_closed = std::max(worst_closed, c.closed_form_residual);
      max_free = std::max(max_free, c.free_mini_jacobian_norm);
      if (csv) {
        csv->cell(k).cell(mode == 0 ? "random" : mode == 1 ? "lower_limits" : "upper_limits").cells(q);
        csv->cells(c.relative_margin.head(m)).cell(c.loewner_min).cell(c.tolerance).cell(c.closed_form_residual)
            .cell(c.free_mini_jacobian_norm).cell(c.mini_singular ? 1 : 0).cell(c.holds ? 1 : 0).endRow();
      }
      progress.update(k + 1);
    }
    progress.finish(total);
    all = all && violations == 0;
    const bool equality = max_free < 1e-12;
    out << std::left << std::setw(20) << shipped.name << std::right << std::setw(10) << total << std::setw(11)
              << violations << std::setprecision(4) << std::setw(14) << worst << std::setw(8) << worst_k
              << std::setw(14) << max_free << std::setw(14) << worst_closed << (equality ? "   equality" : "") << "\n";
    summary.cell(shipped.name).cell(total).cell(violations).cell(singular).cell(worst).cell(worst_k)
        .cell(joined(worst_q, " ")).cell(worst_loewner).cell(worst_closed).cell(max_free).cell(equality ? "yes" : "no")
        .endRow();
    per_system.push_back({{"system", shipped.name}, {"samples", total}, {"violations", violations},
                          {"mini_singular_samples", singular}, {"smallest_relative_margin", toJson(worst)},
                          {"worst_k", worst_k}, {"worst_q", toJson(worst_q)}, {"largest_loewner_violation", toJson(worst_loewner)},
                          {"max_closed_form_residual", toJson(worst_closed)}, {"max_free_mini_jacobian", toJson(max_free)},
                          {"equality", equality}});
  }
  out << "\nmin margin: the smallest 1 - lambda_k(combined) / lambda_k(mini) over the sweep (eq. 29 needs >= 0);\n"
               "|Jt_M|: the free-mini macro Jacobian, zero exactly when equality holds. result: "
            << (all ? "PASSED" : "FAILED") << "\n";
  if (folder) {
    folder->write("summary.csv", summary_text.str());
    nlohmann::json manifest = provenance();
    manifest["study"] = "theorem2";
    manifest["seed"] = a.seed;
    manifest["samples_per_system"] = a.samples;
    manifest["inputs"] = inputs;
    manifest["systems_files"] = systemsFilesJson(registry.userFiles());
    manifest["passed"] = all;
    nlohmann::json outputs = {"summary.csv"};
    for (const auto& sys : systems) outputs.push_back("theorem2_" + sys.name + ".csv");
    manifest["outputs"] = outputs;
    folder->write("manifest.json", manifest.dump(2) + "\n");
    folder->commit();
    out << "wrote " << folder->final().string() << " (summary.csv, one CSV per system, manifest.json)\n";
  }
  if (a.json) {
    nlohmann::json doc = {{"command", "theorem2"}, {"seed", a.seed}, {"samples_per_system", a.samples},
                          {"systems", per_system}, {"passed", all}};
    if (folder) doc["folder"] = folder->final().string();
    printJson(doc);
  }
  return all ? 0 : 1;
}

}  // namespace

std::function<int()> addTheorem2Command(CLI::App& app) {
  auto args = std::make_shared<Theorem2Args>();
  CLI::App* sub = app.add_subcommand("theorem2", "Theorem 2 (reduced effective inertia) on macro/mini systems: shipped, your registry's, or one URDF split at a joint");
  sub->add_option("systems", args->systems, "Macro/mini systems by name (default with --samples: all shipped, or all of --systems)");
  addSystemsOption(*sub, args->systems_files);
  sub->add_option("--urdf", args->urdf, "One description of the macro with the mini mounted, split at --mini-first-joint");
  sub->add_option("--mini-first-joint", args->mini_first_joint, "With --urdf: the joint where the mini starts (its subtree is the mini)");
  sub->add_option("--tip", args->tip, "With --urdf: the mini's link carrying the operational point");
  sub->add_option("--point", args->point, "With --urdf: the point in the tip link's frame, x,y,z (default 0,0,0)");
  sub->add_option("--task", args->task, "With --urdf: task coordinates (full, position, planar, or axes; default full)");
  sub->add_option("--q", args->q, "Check one configuration: [macro; mini] coordinates (with --urdf: the file's order)");
  sub->add_option("--samples", args->samples, "Random configurations per system for a sweep");
  sub->add_option("--seed", args->seed, "Seed (default 20261213)");
  sub->add_option("--out", args->out, "Run folder to create (per-system CSV, summary.csv, manifest.json)");
  sub->add_flag("--quiet", args->quiet, "No progress on stderr");
  sub->add_flag("--json", args->json, "Print one JSON document instead of the tables");
  return [sub, args]() { return sub->parsed() ? runTheorem2(*args) : -1; };
}

}  // namespace opspace::studies::cli
