#include <opspace/studies/study_evaluator.hpp>

#include <Simbody.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <optional>
#include <set>
#include <sstream>

#include <opspace/analysis/augmented_object.hpp>
#include <opspace/systems/macro_mini_systems.hpp>
#include <opspace/systems/multi_arm_systems.hpp>
#include <opspace/compute.hpp>
#include <opspace/dynamics/operational_space_model.hpp>
#include <opspace/dynamics/singularity_measures.hpp>
#include <opspace/studies/detail/run_folder.hpp>
#include <opspace/systems/shipped_robots.hpp>
#include <opspace/systems/shipped_singularities.hpp>
#include <opspace/analysis/sweep_quantities.hpp>
#include <opspace/studies/usage_error.hpp>

namespace opspace::studies {
namespace {

// The singularity factors of a study's task: the closed forms where they describe it, the
// numeric sigma_min for any tree; none for a description the kinematic tree cannot take.
// Only the singularity_measures quantity reads the factors; finding them builds the shipped
// closed-form robots to compare with, a few milliseconds a study need not pay otherwise (#21).
bool recordsQuantity(const std::vector<std::string>& quantities, const char* name) {
  for (const auto& q : quantities)
    if (q == name) return true;
  return false;
}

std::shared_ptr<const SingularityModel> singularitiesOrNone(const RobotModel& model, const OperationalPoint& point) {
  try {
    return findSingularities(model, point);
  } catch (const Unsupported&) {
    return nullptr;
  }
}

/// A multi-arm system with every grasp moved away from the object's operational point by the
/// factor `grasp_width` (the grasp_width parameter).
ShippedMultiArm withGraspWidth(const ShippedMultiArm& system, double grasp_width) {
  ShippedMultiArm shipped = system;
  for (auto& arm : shipped.spec.arms) arm.p_grasp = shipped.spec.object.point + grasp_width * (arm.p_grasp - shipped.spec.object.point);
  return shipped;
}

/// "spec.toml:20: [[parameter]] grasp_width = 51: the nominal pose cannot be assembled: ...": a
/// grasp width the arms cannot reach is bad input, named where the spec gives it.
[[noreturn]] void unreachableGraspWidth(const StudySpec& spec, double grasp_width, const std::string& why) {
  int line = 0;
  for (const auto& a : spec.parameters)
    if (a.name == "grasp_width") line = a.line;
  char value[32];
  std::snprintf(value, sizeof value, "%.17g", grasp_width);
  throw UsageError(spec.path + (line > 0 ? ":" + std::to_string(line) : "") + ": [[parameter]] grasp_width = " + value +
                   ": the nominal pose cannot be assembled: " + why);
}

}  // namespace

struct StudyEvaluator::Point {
  std::shared_ptr<const RobotModel> model;         ///< arm, macro-mini
  std::unique_ptr<AugmentedObjectAnalysis> analysis;  ///< multi-arm (owns its closed chain)
  MultiArmSpec arms;                               ///< multi-arm: guesses from the nominal assembly
  Eigen::Matrix3d R_WO = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_WO = Eigen::Vector3d::Zero();
  OperationalPoint op;
  std::vector<int> macro, mini;
  /// The closed forms found by the robot's structure, and the numeric factor (null: neither).
  std::shared_ptr<const SingularityModel> singularities;
  // The public API: the lean kernel where it applies (open chains of up to 16 joints), else the
  // Simbody route, with the reason recorded.
  std::optional<Model> api;
  std::optional<Data> data;
  const OperationalSpaceModel* osm = nullptr;   ///< data's result after computeModel()
  void bind(ModelRoute route) {
    api.emplace(model, std::vector<OperationalPoint>{op}, route);
    data.emplace(*api);
  }
  void computeModel(const Eigen::VectorXd& q);  ///< osm at (q, qdot = 0)
};


std::vector<double> StudyEvaluator::parameterValues(long p) const {
  // The parameter grid, the first parameter varying slowest.
  std::vector<double> v(spec_.parameters.size());
  long rest = p;
  for (size_t k = 0; k < spec_.parameters.size(); ++k) {
    long stride = 1;
    for (size_t m = k + 1; m < spec_.parameters.size(); ++m) stride *= static_cast<long>(spec_.parameters[m].values.size());
    v[k] = spec_.parameters[k].values[static_cast<size_t>(rest / stride)];
    rest %= stride;
  }
  return v;
}

StudyEvaluator::Point& StudyEvaluator::point(long p) {
  auto it = points_.find(p);
  if (it != points_.end()) return *it->second;
  double mass_scale = 1.0, mini_mass_scale = 1.0, grasp_width = 1.0, object_mass_scale = 1.0;
  std::vector<std::pair<std::string, double>> link_scales;  // (link as the model names it, scale)
  const std::vector<double> values = parameterValues(p);
  for (size_t k = 0; k < values.size(); ++k) {
    const ParameterAxis& a = spec_.parameters[k];
    if (a.name == "mass_scale") mass_scale = values[k];
    else if (a.name == "mini_mass_scale") mini_mass_scale = values[k];
    else if (a.name == "grasp_width") grasp_width = values[k];
    else if (a.name == "object_mass_scale") object_mass_scale = values[k];
    else link_scales.emplace_back(a.link, values[k]);
  }
  if (spec_.system_type == "macro-mini")
    for (const auto& [link, s] : link_scales)
      if (link.rfind(MacroMiniSystem::kMacroPrefix, 0) != 0 && link.rfind(MacroMiniSystem::kMiniPrefix, 0) != 0)
        throw UsageError(spec_.path + ": [[parameter]] link: '" + link + "' is neither a macro/ nor a mini/ link");
  if (spec_.system_type != "multi-arm") {
    // The description is parsed once (unedited()); each parameter point edits its masses in
    // memory. Every factor is applied as a rewrite of the URDF numbers would apply it: all links
    // by mass_scale (the mini's by mass_scale x mini_mass_scale in one step), then each listed link.
    const Point& base = unedited();
    InertialEdit edit;
    if (spec_.system_type == "macro-mini") {
      for (const std::string& link : base.model->linkNames())
        if (base.model->linkFrame(link).body != 0)  // links fixed to the base carry no dynamics
          edit.link_scales.emplace_back(link, link.rfind(MacroMiniSystem::kMiniPrefix, 0) == 0 ? mass_scale * mini_mass_scale
                                                                                             : mass_scale);
    } else {
      edit.scale = mass_scale;
    }
    edit.link_scales.insert(edit.link_scales.end(), link_scales.begin(), link_scales.end());
    for (const auto& a : spec_.parameters)  // checked here too: an edit of factor 1 shares the base model
      if (!a.link.empty() && !base.model->hasLink(a.link)) {
        std::string links;
        for (const auto& l : base.model->linkNames()) links += (links.empty() ? "" : ", ") + l;
        throw UsageError(spec_.path + (a.line > 0 ? ":" + std::to_string(a.line) : "") + ": [[parameter]] link: '" + a.link +
                         "' is not a link of " + spec_.robot + " (links: " + links + ")");
      } else if (!a.link.empty() && base.model->linkFrame(a.link).body == 0) {
        throw UsageError(spec_.path + (a.line > 0 ? ":" + std::to_string(a.line) : "") + ": [[parameter]] link: '" + a.link +
                         "' is fixed to the base: its mass does not enter the dynamics");
      }
    auto pt = std::make_unique<Point>();
    pt->model = edit.isIdentity() ? base.model : std::make_shared<const RobotModel>(base.model->withInertialEdit(edit));
    pt->op = base.op;
    pt->singularities = base.singularities;
    pt->macro = base.macro;
    pt->mini = base.mini;
    pt->bind(route_);
    return *points_.emplace(p, std::move(pt)).first->second;
  }
  // multi-arm: grasp_width and object_mass_scale change the composed system itself.
  auto pt = std::make_unique<Point>();
  ShippedMultiArm shipped = withGraspWidth(*spec_.multi_arm, grasp_width);
  shipped.spec.object.mass *= object_mass_scale;
  pt->analysis = std::make_unique<AugmentedObjectAnalysis>(shipped.spec, shipped.task, shipped.gravity);
  const RobotModel& model = pt->analysis->model();
  Eigen::VectorXd q_nominal;
  try {
    q_nominal = assembleMultiArm(model, pt->analysis->system(), shipped.spec, shipped.R_WO, shipped.p_WO);
  } catch (const std::runtime_error& e) {
    unreachableGraspWidth(spec_, grasp_width, e.what());
  }
  for (size_t k = 0; k < shipped.spec.arms.size(); ++k) {  // later samples start from the nominal assembly
    const std::vector<int> idx = armCoordinates(model, pt->analysis->system(), k);
    for (size_t i = 0; i < idx.size(); ++i) shipped.spec.arms[k].q_guess(static_cast<Eigen::Index>(i)) = q_nominal(idx[i]);
  }
  pt->arms = shipped.spec;
  pt->R_WO = shipped.R_WO;
  pt->p_WO = shipped.p_WO;
  pt->op = pt->analysis->objectPoint();
  return *points_.emplace(p, std::move(pt)).first->second;
}

const StudyEvaluator::Point& StudyEvaluator::unedited() {
  if (unedited_) return *unedited_;
  auto pt = std::make_unique<Point>();
  ModelOptions options;
  options.gravity = spec_.gravity;
  if (spec_.system_type == "arm") {
    pt->model = std::make_shared<const RobotModel>(RobotModel::fromUrdfFile(spec_.robot, options));
    pt->op.link = spec_.tip;
    pt->op.p_L = spec_.point;
    try {
      pt->op.task = TaskSelection::parse(spec_.task);
    } catch (const std::invalid_argument& e) {
      throw UsageError(spec_.where("system.task") + ": [system] task: " + e.what());
    }
    if (!pt->model->hasLink(spec_.tip)) {
      std::string links;
      for (const auto& l : pt->model->linkNames()) links += (links.empty() ? "" : ", ") + l;
      throw UsageError(spec_.where("system.tip") + ": [system] tip: unknown link '" + spec_.tip + "' (links: " + links + ")");
    }
    if (recordsQuantity(spec_.quantities, "singularity_measures")) pt->singularities = singularitiesOrNone(*pt->model, pt->op);
  } else {
    const MacroMiniModel mm = loadMacroMini(*spec_.macro_mini, options);
    pt->model = mm.model;
    pt->op = mm.shipped.operationalPoint();
    pt->macro = mm.partition.macro;
    pt->mini = mm.partition.mini;
    if (recordsQuantity(spec_.quantities, "singularity_measures")) pt->singularities = singularitiesOrNone(*pt->model, pt->op);
  }
  unedited_ = std::move(pt);
  return *unedited_;
}

void StudyEvaluator::Point::computeModel(const Eigen::VectorXd& q) {
  compute(*api, *data, q, Eigen::VectorXd::Zero(model->nv()), OperationalSpaceOptions());
  osm = &data->result(0);
}

StudyEvaluator::~StudyEvaluator() = default;

StudyEvaluator::StudyEvaluator(const StudySpec& spec, ModelRoute route) : spec_(spec), route_(route) {
  double product = 1;  // in double: the product of several long lists overflows a long
  for (const auto& a : spec_.parameters) product *= static_cast<double>(a.values.size());
  if (product > 1e15)
    throw UsageError("the [[parameter]] lists give " + std::to_string(product) + " parameter points, more than 1e15");
  for (const auto& a : spec_.parameters) parameter_points_ *= static_cast<long>(a.values.size());
  Point& p0 = point(0);
  const bool multi = spec_.system_type == "multi-arm";
  if (multi) {
    // Every grasp width is checked here, before anything runs: a width the arms cannot reach
    // is bad input (each distinct value costs one assembly of the closed chain).
    std::set<double> widths;
    for (const auto& a : spec_.parameters)
      if (a.name == "grasp_width") widths.insert(a.values.begin(), a.values.end());
    for (double w : widths) {
      const ShippedMultiArm shipped = withGraspWidth(*spec_.multi_arm, w);
      const MultiArmSystem sys = composeMultiArm(shipped.spec);
      const RobotModel model = RobotModel::fromUrdfString(sys.urdf_xml, shipped.spec.name, sys.options);
      try {
        assembleMultiArm(model, sys, shipped.spec, shipped.R_WO, shipped.p_WO);
      } catch (const std::runtime_error& e) {
        unreachableGraspWidth(spec_, w, e.what());
      }
    }
  }
  std::vector<double> range_lo, range_hi, fixed_default;
  if (multi)
    for (const auto& arm : spec_.multi_arm->spec.arms) {
      const RobotModel alone = RobotModel::fromUrdfString(arm.urdf_xml, arm.source);  // (a named model: its warnings outlive the loop)
      for (const auto& w : alone.warnings()) warnings_.push_back(w.message());
    }
  if (multi) {
    // The object pose offsets from the nominal pose (planar systems: in their plane).
    const bool planar = spec_.multi_arm->spec.object.planar;
    const std::vector<std::pair<std::string, double>> axes =
        planar ? std::vector<std::pair<std::string, double>>{{"object_x", 0.1}, {"object_y", 0.1}, {"object_yaw", 0.3}}
               : std::vector<std::pair<std::string, double>>{{"object_x", 0.1},    {"object_y", 0.1},     {"object_z", 0.05},
                                                             {"object_roll", 0.2}, {"object_pitch", 0.2}, {"object_yaw", 0.3}};
    for (const auto& [name, half] : axes) {
      coordinate_names_.push_back(name);
      range_lo.push_back(-half);
      range_hi.push_back(half);
      fixed_default.push_back(0.0);
    }
  } else {
    const RobotModel& model = *p0.model;
    if (model.nq() != model.nv())
      throw UsageError(spec_.path + ": [system]: the model has a floating joint (nq != nv); sweeps take joint angles and lengths");
    coordinate_names_ = model.coordinateNames();
    for (const auto& w : model.warnings()) warnings_.push_back(w.message());
    const Eigen::VectorXd lo = model.lowerLimits(), hi = model.upperLimits();
    for (int i = 0; i < model.nq(); ++i) {
      range_lo.push_back(std::isfinite(lo(i)) ? lo(i) : -M_PI);
      range_hi.push_back(std::isfinite(hi(i)) ? hi(i) : M_PI);
      fixed_default.push_back(std::isfinite(lo(i)) && std::isfinite(hi(i)) ? 0.5 * (lo(i) + hi(i)) : 0.0);
    }
    for (const auto& j : model.joints())  // which coordinates are lengths, for the range rules below
      if (j.nq == 1 && j.type == JointType::Prismatic) prismatic_.insert(j.q_index);
  }
  const int n = static_cast<int>(coordinate_names_.size());
  auto index = [&](const std::string& name, const std::string& key) {
    for (size_t i = 0; i < coordinate_names_.size(); ++i)
      if (coordinate_names_[i] == name) return static_cast<int>(i);
    std::string list;
    for (const auto& c : coordinate_names_) list += (list.empty() ? "" : ", ") + c;
    throw UsageError(spec_.where(key) + ": [sweep] unknown coordinate '" + name + "' (coordinates: " + list + ")");
  };
  if (spec_.all_coordinates) {
    for (int i = 0; i < n; ++i) domain_.swept.push_back(i);
  } else {
    for (const auto& c : spec_.coordinates) {
      const int i = index(c, "sweep.coordinates");
      for (int s : domain_.swept)
        if (s == i) throw UsageError(spec_.where("sweep.coordinates") + ": [sweep] coordinates: '" + c + "' is listed twice");
      domain_.swept.push_back(i);
    }
  }
  for (const auto& [name, r] : spec_.ranges) {
    const int i = index(name, "sweep.ranges." + name);
    range_lo[static_cast<size_t>(i)] = r.first;
    range_hi[static_cast<size_t>(i)] = r.second;
  }
  if (spec_.fixed) {
    if (spec_.fixed->size() != n)
      throw UsageError(spec_.where("sweep.fixed") + ": [sweep] fixed: has " + std::to_string(spec_.fixed->size()) +
                       " values; the model has " + std::to_string(n) + " coordinates");
    domain_.fixed = *spec_.fixed;
  } else {
    domain_.fixed = Eigen::Map<const Eigen::VectorXd>(fixed_default.data(), n);
  }
  // A swept range taken from the joint limits must be one a study can use: placeholder limits
  // (a mobile base's +-999999 m, a revolute joint's +-1e16 rad) and zero-width limits are not.
  for (int i : domain_.swept) {
    const size_t k = static_cast<size_t>(i);
    const std::string& name = coordinate_names_[k];
    if (spec_.ranges.count(name) || multi) continue;
    const double width = range_hi[k] - range_lo[k];
    const std::string ask = "; give the range to sweep in the spec: [sweep.ranges] " + name + " = [lo, hi]";
    if (!(width > 0))
      throw UsageError(spec_.where("sweep.coordinates") + ": [sweep] coordinate '" + name + "': its joint limits [" +
                       std::to_string(range_lo[k]) + ", " + std::to_string(range_hi[k]) + "] have zero width" + ask);
    if (prismatic_.count(i) && width > kPlaceholderTravel)
      throw UsageError(spec_.where("sweep.coordinates") + ": [sweep] coordinate '" + name + "': its joint limits [" +
                       std::to_string(range_lo[k]) + ", " + std::to_string(range_hi[k]) + "] m look like placeholders (over " +
                       std::to_string(static_cast<int>(kPlaceholderTravel)) + " m of travel)" + ask);
    if (!prismatic_.count(i) && width > 2 * M_PI + 1e-9) {
      // One turn within the limits: [-pi, pi] when the limits hold it, else a turn from the lower limit.
      const double lo = range_lo[k] <= -M_PI && range_hi[k] >= M_PI ? -M_PI : range_lo[k];
      std::ostringstream os;
      os << "[sweep] coordinate '" << name << "': its joint limits [" << range_lo[k] << ", " << range_hi[k]
         << "] rad span more than a turn; swept over one turn, [" << lo << ", " << lo + 2 * M_PI
         << "], instead (give [sweep.ranges] " << name << " = [lo, hi] to choose)";
      warnings_.push_back(os.str());
      range_lo[k] = lo;
      range_hi[k] = lo + 2 * M_PI;
    }
  }
  for (int i : domain_.swept) {
    domain_.lo.push_back(range_lo[static_cast<size_t>(i)]);
    domain_.hi.push_back(range_hi[static_cast<size_t>(i)]);
  }
  sampler_ = std::make_unique<SweepSampler>(spec_.method, spec_.method == SweepMethod::Grid ? spec_.points : spec_.samples, spec_.seed,
                                            domain_);
  // Columns, and every quantity checked against the task once.
  columns_.push_back("sample");
  for (const auto& a : spec_.parameters) columns_.push_back(a.column());
  for (const auto& c : coordinate_names_) columns_.push_back("q_" + c);
  const Eigen::VectorXd q0 = sampler_->configuration(0);
  const SweepContext ctx = [&] {
    if (multi) return SweepContext{nullptr, p0.op, q0, spec_.directions, nullptr, nullptr, nullptr, nullptr, true};
    p0.computeModel(q0);
    return SweepContext{p0.osm, p0.op, q0, spec_.directions, p0.macro.empty() ? nullptr : &p0.macro,
                        p0.mini.empty() ? nullptr : &p0.mini, p0.singularities.get()};
  }();
  for (const auto& name : spec_.quantities) {
    const SweepQuantity& q = *findSweepQuantity(name);
    try {
      checkSweepQuantity(q, ctx);
    } catch (const std::invalid_argument& e) {
      throw UsageError(spec_.path + ": [record] quantities: " + e.what());
    }
    for (const auto& c : q.columns(ctx)) columns_.push_back(c);
  }
}

void StudyEvaluator::evaluate(long i, std::vector<double>& row) {
  const long S = sampler_->configurations();
  const long p = i / S, j = i % S;
  Point& pt = point(p);
  const Eigen::VectorXd q = sampler_->configuration(j);
  row.clear();
  row.push_back(static_cast<double>(i));
  for (double v : parameterValues(p)) row.push_back(v);
  for (Eigen::Index k = 0; k < q.size(); ++k) row.push_back(q(k));
  std::optional<AugmentedObjectReport> report;
  if (pt.analysis) {
    // The object pose from the offsets (as opspace theorem3), and joint speeds in [-1, 1) from
    // the configuration index (the same for every parameter point).
    auto value = [&](const char* name) {
      for (size_t k = 0; k < coordinate_names_.size(); ++k)
        if (coordinate_names_[k] == name) return q(static_cast<Eigen::Index>(k));
      return 0.0;
    };
    const Eigen::Vector3d dp(value("object_x"), value("object_y"), value("object_z"));
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(value("object_yaw"), Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(value("object_pitch"), Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(value("object_roll"), Eigen::Vector3d::UnitX())).toRotationMatrix() * pt.R_WO;
    const RobotModel& model = pt.analysis->model();
    Eigen::VectorXd qdot(model.nv());
    for (Eigen::Index k = 0; k < qdot.size(); ++k) qdot(k) = 2.0 * hashUniform(spec_.seed, static_cast<std::uint64_t>(j), 1000 + static_cast<std::uint64_t>(k)) - 1.0;
    try {
      const Eigen::VectorXd qc = assembleMultiArm(model, pt.analysis->system(), pt.arms, R, pt.p_WO + dp);
      report = pt.analysis->at(qc, qdot);
    } catch (const std::runtime_error&) {
      // unreachable pose: reported as reached = 0
    }
  } else {
    pt.computeModel(q);
  }
  const SweepContext ctx = pt.analysis ? SweepContext{nullptr, pt.op, q, spec_.directions, nullptr, nullptr, nullptr, report ? &*report : nullptr, true}
                                       : SweepContext{pt.osm, pt.op, q, spec_.directions, pt.macro.empty() ? nullptr : &pt.macro,
                                                      pt.mini.empty() ? nullptr : &pt.mini, pt.singularities.get()};
  for (const auto& name : spec_.quantities) findSweepQuantity(name)->evaluate(ctx, row);
  if (row.size() != columns_.size()) throw std::logic_error("study: a quantity wrote the wrong number of values");
  for (size_t c = 0; c < row.size(); ++c)
    if (std::isnan(row[c])) throw std::runtime_error("study: sample " + std::to_string(i) + ": column " + columns_[c] + " is NaN");
}

std::string StudyEvaluator::modelRoute() const {
  if (spec_.system_type == "multi-arm") return "simbody (closed chain: the augmented-object analysis)";
  const auto it = points_.find(0);
  if (it == points_.end() || !it->second->api || it->second->api->route() == ModelRoute::Kernel)
    return "kernel (toolkit/opspace/dynamics/operational_space_kernel)";
  return "simbody (" + it->second->api->fallbackReason() + ")";
}

std::string StudyEvaluator::describe() const {
  nlohmann::json j;
  j["system_type"] = spec_.system_type;
  j["system"] = spec_.robot_label;
  if (spec_.system_type == "arm") {
    j["urdf"] = spec_.robot;
    j["urdf_fnv1a64"] = fileHash(spec_.robot);
    j["tip"] = spec_.tip;
    j["task"] = spec_.task;
  } else if (spec_.system_type == "multi-arm") {
    nlohmann::json arms = nlohmann::json::array();
    for (const auto& arm : spec_.multi_arm->spec.arms) arms.push_back({{"urdf", arm.source}, {"fnv1a64", fileHash(arm.source)}});
    j["arms"] = arms;
  } else {
    const ShippedMacroMini& s = *spec_.macro_mini;
    j["macro_urdf"] = s.macro_path;
    j["macro_fnv1a64"] = fileHash(s.macro_path);
    j["mini_urdf"] = s.mini_path;
    j["mini_fnv1a64"] = fileHash(s.mini_path);
  }
  nlohmann::json files = nlohmann::json::array();
  for (const auto& f : spec_.systems_files) files.push_back({{"file", f}, {"fnv1a64", fileHash(f)}});
  j["systems_files"] = files;
  j["coordinates"] = coordinate_names_;
  nlohmann::json swept = nlohmann::json::array();
  for (size_t k = 0; k < domain_.swept.size(); ++k)
    swept.push_back({{"coordinate", coordinate_names_[static_cast<size_t>(domain_.swept[k])]}, {"lo", domain_.lo[k]}, {"hi", domain_.hi[k]}});
  j["swept"] = swept;
  j["fixed"] = std::vector<double>(domain_.fixed.data(), domain_.fixed.data() + domain_.fixed.size());
  j["configurations_per_parameter_point"] = sampler_->configurations();
  j["model_route"] = modelRoute();
  j["parameter_points"] = parameter_points_;
  return j.dump();
}

}  // namespace opspace::studies
