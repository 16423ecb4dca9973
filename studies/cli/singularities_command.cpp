// `opspace singularities`: the singularity classification of a configuration (analytic factors
// for the shipped robots that have them, the signed sigma_min and the SVD for any robot, the
// inertia along and orthogonal to the singular direction), or, with --sweep-joint, a CSV sweep
// of one joint (the factors followed along it, so sigma_min changes sign where it crosses).

#include <Simbody.h>

#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>

#include "cli_common.hpp"
#include <opspace/io/csv_writer.hpp>
#include <opspace/systems/shipped_singularities.hpp>
#include <opspace/compute.hpp>
#include "inspect_command.hpp"
#include <opspace/io/detail/json_eigen.hpp>
#include <opspace/io/number_list.hpp>
#include <opspace/studies/detail/run_folder.hpp>
#include <opspace/analysis/singularity_analysis.hpp>
#include <opspace/studies/usage_error.hpp>

namespace opspace::studies::cli {
namespace {

struct SingularitiesArgs {
  RobotArgs robot;
  PointArgs point;
  std::string q;
  double eta = 0.05;
  std::string sweep_joint;  ///< a coordinate name or a 0-based index; empty: no sweep
  double from = 0, to = 0;
  int steps = 101;
  std::string out;
  bool json = false;
};


int runSingularities(const SingularitiesArgs& a) {
  if (!(a.eta > 0)) throw UsageError("--eta must be positive");
  std::string path;
  const RobotModel model = loadRobot(a.robot, path);
  const OperationalPoint point = parsePoint(model, path, a.point);
  const Eigen::VectorXd q0 = parseNumberList(a.q, "--q");
  if (q0.size() != model.nq())
    throw UsageError("--q has " + std::to_string(q0.size()) + " values; " + model.name() + " has " +
                     std::to_string(model.nq()) + " coordinates");
  // The closed-form factors of the robot, found by its structure (any copy of a shipped URDF),
  // where they describe this task, and the numeric sigma_min of any tree.
  std::shared_ptr<const SingularityModel> factors_model;
  std::string no_factors;
  try {
    factors_model = findSingularities(model, point);
  } catch (const Unsupported& e) {
    no_factors = e.what();
  }
  if (!factors_model && no_factors.empty())
    no_factors = "the task " + point.task.describe() + " has more rows than " + model.name() + " has coordinates";
  OperationalSpaceOptions options;
  options.inverse = RegularizedInverse::damp(1e-3);  // never NaN, even exactly at a singularity
  const Model api = Model::referencing(model, {point});
  Data data(api);
  auto evaluate = [&](const Eigen::VectorXd& q) {
    compute(api, data, q, Eigen::VectorXd::Zero(model.nv()), options);
    return data.result();
  };
  if (a.sweep_joint.empty()) {
    const OperationalSpaceModel osm = evaluate(q0);
    const JacobianSvd svd = analyzeJacobian(osm.task.J);
    const SingularInertia inertia = singularInertia(osm);
    const auto factors = factors_model ? std::optional<SingularityFactors>(factors_model->evaluate(q0, a.eta)) : std::nullopt;
    auto closedForm = [&](const SingularityFactor& x) { return x.name != NumericSingularityModel::kFactor; };
    if (a.json) {
      nlohmann::json j;
      j["singular_values"] = toJson(svd.sigma);
      j["rank"] = svd.rank;
      j["measure"] = toJson(svd.measure);
      j["condition"] = toJson(svd.condition);
      j["singular_direction"] = toJson(inertia.singular_direction);
      j["m_singular"] = toJson(inertia.m_singular);
      j["lambda_perp_eigenvalues"] = toJson(inertia.lambda_perp_eigenvalues);
      nlohmann::json closed = nlohmann::json::array(), all = nlohmann::json::array();
      if (factors)
        for (const auto& x : factors->factors) {
          nlohmann::json f{{"name", x.name}, {"value", toJson(x.value)}, {"eta", x.eta}, {"inside", x.inside()},
                           {"meaning", x.meaning}, {"gradient", toJson(x.gradient)},
                           {"kind", closedForm(x) ? "closed form" : "numeric"}};
          all.push_back(f);
          if (closedForm(x)) closed.push_back(f);
        }
      j["analytic_factors"] = closed.empty() ? nlohmann::json(nullptr) : closed;
      j["factors"] = all;
      if (!no_factors.empty()) j["no_factors"] = no_factors;
      std::cout << std::setprecision(17) << j.dump(2) << "\n";
      return 0;
    }
    std::cout << std::setprecision(6) << "robot: " << model.name() << ", task " << point.task.describe() << " at '"
              << point.link << "'\n";
    printVector(std::cout, "singular values of J (descending)", svd.sigma);
    std::cout << "rank " << svd.rank << " of " << svd.sigma.size() << ", det measure " << svd.measure << ", cond "
              << svd.condition << "\n";
    printVector(std::cout, "singular direction u (task space)", inertia.singular_direction);
    std::cout << "effective mass along u: " << inertia.m_singular << "\n";
    printVector(std::cout, "inertia orthogonal to u, eigenvalues", inertia.lambda_perp_eigenvalues);
    if (factors) {
      bool any_closed = false;
      for (const auto& x : factors->factors) any_closed = any_closed || closedForm(x);
      std::cout << "singularity factors";
      if (any_closed && factors->constant != 0) std::cout << " (det J = " << factors->constant << " x product of the closed forms)";
      std::cout << ":\n";
      for (const auto& x : factors->factors)
        std::cout << "  " << std::left << std::setw(10) << x.name << std::right << std::setw(14) << x.value
                  << (x.inside() ? "  INSIDE" : "  outside") << " |s| <= " << x.eta << "  (" << x.meaning << ")\n";
      if (!any_closed)
        std::cout << "  (no closed form for " << model.name() << " with this task: sigma_min is the factor)\n";
    } else {
      std::cout << "singularity factors: none (" << no_factors << "); the SVD above is the route\n";
    }
    return 0;
  }
  const int joint = coordinateIndex(model, a.sweep_joint, "--sweep-joint");
  const std::string joint_name = model.coordinateNames()[static_cast<size_t>(joint)];
  if (a.steps < 2 || a.steps > 1000000) throw UsageError("--steps must be in [2, 1000000]");
  if (!(a.from < a.to)) throw UsageError("--from must be below --to");
  if (a.out.empty()) throw UsageError("--sweep-joint needs --out DIR");
  RunFolder folder(a.out);
  {
    std::ostream& file = folder.open("singularity_sweep.csv");
    std::vector<std::string> columns{"q_sweep", "measure", "sigma_min", "rank", "m_singular"};
    const Eigen::Index m = point.task.size();
    for (Eigen::Index i = 0; i + 1 < m; ++i) columns.push_back("lambda_perp_" + std::to_string(i));
    std::optional<SingularityFactors> last;  // the factors followed along the sweep
    if (factors_model)
      for (const auto& n : factors_model->factorNames()) columns.push_back("s_" + n);
    CsvWriter csv(file, columns);
    for (int k = 0; k < a.steps; ++k) {
      Eigen::VectorXd q = q0;
      q(joint) = a.from + (a.to - a.from) * k / (a.steps - 1);
      const OperationalSpaceModel osm = evaluate(q);
      const SingularInertia in = singularInertia(osm);
      const JacobianSvd svd = analyzeJacobian(osm.task.J);
      csv.cell(q(joint)).cell(svd.measure).cell(in.sigma_min).cell(in.rank).cell(in.m_singular);
      for (Eigen::Index i = 0; i + 1 < m; ++i)  // empty where there is no such eigenvalue
        if (i < in.lambda_perp_eigenvalues.size()) csv.cell(in.lambda_perp_eigenvalues(i));
        else csv.empty();
      if (factors_model) {
        last = last ? factors_model->follow(q, a.eta, *last) : factors_model->evaluate(q, a.eta);
        for (const auto& f : last->factors) csv.cell(f.value);
      }
      csv.endRow();
    }
  }
  nlohmann::json manifest = provenance();
  manifest["study"] = "singularity_sweep";
  manifest["inputs"] = {{"urdf", path}, {"fnv1a64", fileHash(path)}, {"tip", point.link}, {"task", point.task.describe()},
                        {"q", toJson(q0)}, {"sweep_joint", joint_name}, {"sweep_index", joint}, {"from", a.from}, {"to", a.to},
                        {"steps", a.steps}};
  manifest["outputs"] = {"singularity_sweep.csv"};
  folder.write("manifest.json", manifest.dump(2) + "\n");
  folder.commit();
  textOut(a.json) << "wrote " << (folder.final() / "singularity_sweep.csv").string() << " and manifest.json\n";
  if (a.json)
    printJson({{"command", "singularities"}, {"sweep_joint", joint_name}, {"sweep_index", joint}, {"from", a.from}, {"to", a.to},
               {"rows", a.steps}, {"folder", folder.final().string()},
               {"csv", (folder.final() / "singularity_sweep.csv").string()}});
  return 0;
}

}  // namespace

std::function<int()> addSingularitiesCommand(CLI::App& app) {
  auto args = std::make_shared<SingularitiesArgs>();
  CLI::App* sub = app.add_subcommand("singularities", "Singularity classification of a configuration, or a sweep");
  sub->add_option("robot", args->robot.robot, "Shipped robot name, a --systems robot's name, or URDF path")->required();
  addSystemsOption(*sub, args->robot.systems_files);
  sub->add_option("--tip", args->point.tip, "Link carrying the operational point")->required();
  sub->add_option("--point", args->point.point, "Point in the tip link frame: x,y,z (m)");
  sub->add_option("--task", args->point.task, "full | position | orientation | planar | rows");
  sub->add_option("--q", args->q, "Joint coordinates")->required();
  sub->add_option("--eta", args->eta, "Neighbourhood half-width of the singularity factors (eq. 28)");
  sub->add_option("--sweep-joint", args->sweep_joint, "Sweep this coordinate (its name, or its 0-based index) from --from to --to");
  sub->add_option("--from", args->from, "Sweep start");
  sub->add_option("--to", args->to, "Sweep end");
  sub->add_option("--steps", args->steps, "Sweep points (default 101)");
  sub->add_option("--out", args->out, "Run folder for the sweep (CSV + manifest)");
  sub->add_flag("--json", args->json, "Print JSON (classification only)");
  return [sub, args]() { return sub->parsed() ? runSingularities(*args) : -1; };
}

}  // namespace opspace::studies::cli
