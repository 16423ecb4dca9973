// The scene of a simulation run folder (scene.hpp: runScene).

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <opspace/analysis/augmented_object.hpp>
#include <opspace/analysis/inertia_ellipsoid.hpp>
#include <opspace/errors.hpp>
#include <opspace/studies/csv_table.hpp>
#include <opspace/studies/detail/run_folder.hpp>
#include <opspace/model/macro_mini.hpp>
#include <opspace/studies/scenario.hpp>
#include <opspace/studies/study_spec.hpp>
#include <opspace/studies/scenario_simulation.hpp>
#include <opspace/studies/view/scene.hpp>
#include <opspace/systems/system_registry.hpp>

namespace opspace::studies {
namespace fs = std::filesystem;
namespace {

/// The scenario a run was made from: its file when it is unchanged, else the manifest's copy of
/// its text, written beside where the file was (so relative robot paths still resolve).
Scenario runScenario(const fs::path& manifest_path, const nlohmann::json& m, std::vector<std::string>& notices) {
  const std::string where = manifest_path.string();
  if (!m.contains("scenario") || !m["scenario"].is_object())
    throw BadInput(where + ": no \"scenario\" object; the viewer rebuilds the system from it");
  const nlohmann::json& s = m["scenario"];
  const std::string file = s.value("file", ""), hash = s.value("fnv1a64", ""), text = s.value("text", "");
  std::vector<std::string> systems_files;
  if (m.contains("system") && m["system"].contains("systems_files"))
    for (const auto& f : m["system"]["systems_files"]) systems_files.push_back(f.value("file", ""));
  const SystemRegistry registry = SystemRegistry::withFiles(systems_files);
  std::error_code ec;
  if (!file.empty() && fs::is_regular_file(file, ec) && fileHash(file) == hash) return loadScenario(file, registry);
  if (text.empty())
    throw BadInput(where + ": the scenario file '" + file + "' is gone or changed since the run, and the manifest holds no copy of its text");
  fs::path dir = fs::path(file).parent_path();
  if (dir.empty() || !fs::is_directory(dir, ec)) dir = fs::temp_directory_path();
  fs::path copy = dir / (".opspace-view-" + std::to_string(::getpid()) + "-" + fs::path(file).filename().string());
  {
    std::ofstream out(copy, std::ios::binary);
    out << text;
    if (!out) {  // a read-only folder: the temporary folder (relative robot paths may then fail)
      copy = fs::temp_directory_path() / copy.filename();
      std::ofstream again(copy, std::ios::binary);
      again << text;
    }
  }
  struct Remove {
    fs::path p;
    ~Remove() {
      std::error_code e;
      fs::remove(p, e);
    }
  } remove{copy};
  notices.push_back("the scenario file '" + file + "' is gone or changed since the run: the system is rebuilt from the manifest's copy");
  return loadScenario(copy.string(), registry);
}

std::string fmtNumber(double v) {
  std::ostringstream os;
  os << std::setprecision(3) << v;
  return os.str();
}

std::string fmtSeconds(double s) {
  std::ostringstream os;
  os << std::setprecision(4) << s << " s";
  return os.str();
}

/// A run or study folder's manifest.json; throws BadInput naming the file when it is not JSON.
nlohmann::json readManifest(const fs::path& path) {
  std::ifstream in(path);
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw BadInput(path.string() + ": not JSON (" + e.what() + ")");
  }
}

double hypot3(double a, double b, double c) { return std::sqrt(a * a + b * b + c * c); }

}  // namespace

std::string runScene(const fs::path& folder, const SceneOptions& options, int max_frames) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) throw BadInput("run folder '" + folder.string() + "' does not exist or is not a folder");
  const fs::path manifest_path = folder / "manifest.json", trajectory_path = folder / "trajectory.csv";
  if (!fs::is_regular_file(manifest_path, ec))
    throw BadInput("run folder '" + folder.string() + "' has no manifest.json; is it a folder `opspace simulate` wrote?");
  if (!fs::is_regular_file(trajectory_path, ec))
    throw BadInput("run folder '" + folder.string() + "' has no trajectory.csv; is it a folder `opspace simulate` wrote?");
  if (max_frames < 2) throw BadInput("--max-frames: must be at least 2, got " + std::to_string(max_frames));
  const nlohmann::json m = readManifest(manifest_path);
  if (!m.is_object() || m.value("study", "") != "simulate")
    throw BadInput(manifest_path.string() + ": not a simulation run (\"study\" is not \"simulate\"); opspace view --run shows the "
                   "folders `opspace simulate` writes");
  std::vector<std::string> notices;
  Scenario sc = runScenario(manifest_path, m, notices);
  auto sim = std::make_shared<ScenarioSimulation>(sc);
  std::shared_ptr<const RobotModel> robot(sim, &sim->model());
  CsvTable t;
  try {
    t = readCsvTable(trajectory_path.string());
  } catch (const std::exception& e) {
    throw BadInput(e.what());
  }
  if (!t.has("t")) throw BadInput(trajectory_path.string() + ": no column 't'");
  std::vector<std::size_t> qcol;
  for (const std::string& n : robot->coordinateNames()) {
    if (!t.has("q_" + n))
      throw BadInput(trajectory_path.string() + ": no column 'q_" + n + "': it was not written for " + sim->label() +
                     " (the scenario changed since the run?)");
    qcol.push_back(t.column("q_" + n));
  }
  if (t.rows.empty()) throw BadInput(trajectory_path.string() + ": no rows");

  RobotScene scene(robot, options);
  for (const auto& n : notices) scene.addNotice(n);
  // The point whose ellipsoid is drawn: the recorded one, else the controller's. A closed chain
  // (loop welds) has no tree ellipsoid of its own: its point is marked and its path drawn.
  std::optional<OperationalPoint> point = sc.record_point;
  if (!point && sc.osc) point = OperationalPoint{sc.osc->tip, sc.osc->point, Eigen::Matrix3d::Identity(), TaskSelection::full()};
  const bool closed = robot->loopWeldCount() > 0;
  if (closed && point && !sc.multi_arm)
    scene.addNotice("a closed chain (" + std::to_string(robot->loopWeldCount()) +
                    " loop welds) that is not a multi-arm system: the point's path and forces are drawn, not its ellipsoid");
  const std::size_t rows = t.rows.size();
  const std::size_t want = std::min<std::size_t>(rows, static_cast<std::size_t>(max_frames));
  std::vector<std::size_t> picked;
  for (std::size_t k = 0; k < want; ++k)
    picked.push_back(want == 1 ? 0 : static_cast<std::size_t>(std::llround(static_cast<double>(k) * (rows - 1) / (want - 1))));
  if (rows > want)
    scene.addNotice("trajectory.csv has " + std::to_string(rows) + " rows: " + std::to_string(want) + " frames are shown, evenly spaced");
  const bool has_x = t.has("x") && t.has("y") && t.has("z");
  const bool has_f = sc.sensor && t.has("fx") && t.has("fy") && t.has("fz");
  // The commanded force (operational-space force control): F_d, the force the effector applies,
  // base frame; a step after force_step_time.
  const bool commanded = sc.osc && sc.osc->force_axes != "all-motion" &&
                         (sc.osc->desired_force.head<3>().norm() > 0 || (sc.osc->force_step && sc.osc->force_step->head<3>().norm() > 0));
  auto desiredForce = [&](double time) -> Eigen::Vector3d {
    if (sc.osc->force_step && time >= sc.osc->force_step_time) return sc.osc->force_step->head<3>();
    return sc.osc->desired_force.head<3>();
  };
  // The augmented object of a multi-arm run, frame by frame (Theorem 3): Lambda_+ and each
  // arm's Lambda_i at the object's point, and the grasp frames.
  std::shared_ptr<AugmentedObjectAnalysis> augmented;
  if (sc.multi_arm) {
    try {
      augmented = std::make_shared<AugmentedObjectAnalysis>(sc.multi_arm->spec, sc.multi_arm->task, sc.gravity);
      if (augmented->model().coordinateNames() != robot->coordinateNames()) {
        augmented.reset();
        scene.addNotice("the run's system has other coordinates than its multi-arm spec's: Lambda_+ is not drawn");
      }
    } catch (const std::exception& e) {
      augmented.reset();
      scene.addNotice(std::string("Lambda_+ is not drawn: ") + e.what());
    }
  }
  const bool has_d = t.has("ctrl_x_d") && t.has("ctrl_y_d") && t.has("ctrl_z_d");
  double f_max = 0;
  if (has_f)
    for (std::size_t r : picked) {
      const double n = hypot3(t.at(r, "fx"), t.at(r, "fy"), t.at(r, "fz"));
      if (std::isfinite(n)) f_max = std::max(f_max, n);
    }
  if (commanded)
    for (std::size_t r : picked) f_max = std::max(f_max, desiredForce(t.rows[r][t.column("t")]).norm());
  const auto names = robot->linkNames();
  auto linkIndex = [&](const std::string& link) {
    return static_cast<std::size_t>(std::find(names.begin(), names.end(), link) - names.begin());
  };
  const auto origins = robot->jointOrigins();
  double reach = 0;
  for (const auto& o : origins) reach += o.norm();
  reach = std::max(reach, 0.2);
  const double f_scale = f_max > 0 ? 0.3 * reach / f_max : 0;  // m per N
  for (std::size_t r : picked) {
    Eigen::VectorXd q(static_cast<Eigen::Index>(qcol.size()));
    for (std::size_t k = 0; k < qcol.size(); ++k) q(static_cast<Eigen::Index>(k)) = t.rows[r][qcol[k]];
    const double time = t.rows[r][t.column("t")];
    if (!q.allFinite() || !std::isfinite(time))
      throw BadInput(trajectory_path.string() + ": row " + std::to_string(r + 1) + " has a non-finite t or q");
    const int f = point && !closed ? scene.addConfiguration(q, {*point}, time) : scene.addPoses(q, time);
    const bool need_poses = has_f || commanded || !sc.contacts.empty() || augmented;
    const auto poses = need_poses ? robot->linkPoses(q) : std::vector<std::pair<Eigen::Matrix3d, Eigen::Vector3d>>{};
    if (has_x) {  // a non-finite recorded value draws nothing (the plots show it as a gap)
      const Eigen::Vector3d x(t.at(r, "x"), t.at(r, "y"), t.at(r, "z"));
      if ((closed || !point) && x.allFinite()) scene.addMarker(f, x, 0.012 * reach, "#e07010");
    }
    if (has_f || commanded) {  // at the sensor's point (the force-controlled point), base frame
      const std::string& link = sc.sensor ? sc.sensor->link : sc.osc->tip;
      const Eigen::Vector3d p_L = sc.sensor ? sc.sensor->point : sc.osc->point;
      const auto& [R, p] = poses.at(linkIndex(link));
      const Eigen::Vector3d at = p + R * p_L;
      if (has_f) {
        // The sensor reads the contact wrench on the link; the effector applies minus that.
        Eigen::Vector3d contact(t.at(r, "fx"), t.at(r, "fy"), t.at(r, "fz"));
        if (sc.sensor->in_link_frame) contact = R * contact;
        if (contact.allFinite()) scene.addArrow(f, at, -f_scale * contact, "#c03030", "measured force");
      }
      if (commanded) scene.addArrow(f, at, f_scale * desiredForce(time), "#1f9e89", "commanded force");
    }
    for (const ContactPoints& c : sc.contacts) {  // the points that can touch the surfaces
      const auto& [R, p] = poses.at(linkIndex(c.link));
      for (const Eigen::Vector3d& pt : c.points) scene.addMarker(f, p + R * pt, 0.006 * reach, "#202020");
    }
    if (augmented) {
      const AugmentedObjectReport rep = augmented->at(q, Eigen::VectorXd::Zero(robot->nv()));
      const OperationalPoint op = augmented->objectPoint();
      const auto& [R_O, p_O] = poses.at(linkIndex(op.link));
      const Eigen::Vector3d x = R_O * op.p_L + p_O;
      auto inverseOf = [](const Eigen::MatrixXd& L) { return Eigen::MatrixXd(L.completeOrthogonalDecomposition().pseudoInverse()); };
      SceneEllipsoid plus = forceEllipsoid(inverseOf(rep.additive.Lambda), op.task, op.R_BT, x);
      plus.label = "Lambda_+";
      plus.opacity = 0.2;
      scene.addEllipsoid(f, plus);
      const char* const palette[] = {"#2ca02c", "#9467bd", "#8c564b", "#17becf"};
      for (std::size_t i = 0; i < rep.arms.size(); ++i) {
        SceneEllipsoid e = forceEllipsoid(inverseOf(rep.arms[i].Lambda), op.task, op.R_BT, x);
        e.label = "Lambda_" + std::to_string(i + 1);
        e.colour = palette[i % 4];
        scene.addEllipsoid(f, e);
      }
      for (const std::string& tip : augmented->system().tip_links) {
        const auto& [R, p] = poses.at(linkIndex(tip));
        scene.addTriad(f, R, p, 0.06 * reach);
      }
    }
    const Eigen::Vector3d x_d = has_d ? Eigen::Vector3d(t.at(r, "ctrl_x_d"), t.at(r, "ctrl_y_d"), t.at(r, "ctrl_z_d")) : Eigen::Vector3d::Zero();
    if (has_d && x_d.allFinite()) scene.addMarker(f, x_d, 0.008 * reach, "#20a040");
  }
  if ((has_f || commanded) && f_max > 0)
    scene.addKey(std::string("forces the effector applies, at the sensor's point: ") + (has_f ? "measured (red)" : "") +
                 (has_f && commanded ? ", " : "") + (commanded ? "commanded F_d (teal)" : "") + "; 1 m is " +
                 fmtNumber(1.0 / f_scale) + " N, the largest " + fmtNumber(f_max) + " N");
  if (!sc.contacts.empty()) scene.addKey("black dots: the link points that can touch the contact surfaces");
  if (augmented)
    scene.addKey("Theorem 3 along the run: Lambda_+ (blue, faint) and each arm's Lambda_i at the object's point; triads: the grasp frames");
  if (has_d) scene.addKey("green: the controller's desired position x_d");
  for (const ContactSurface& s : sc.surfaces) {
    if (s.shape != ContactSurface::Shape::Plane) continue;
    // A thin square plate on the plane, centred at the foot of the base origin's perpendicular.
    const Eigen::Vector3d n = s.normal.normalized();
    Eigen::Vector3d a = n.unitOrthogonal(), b = n.cross(a);
    Eigen::Matrix3d R;
    R << a, b, n;
    const double side = 0.8 * reach, thick = 0.004 * reach;
    scene.addStaticBox(R, n * (s.offset - 0.5 * thick), Eigen::Vector3d(side, side, thick), "#8fb8de", 0.45);
    scene.addKey("contact surface '" + s.name + "' (blue plate): the plane n.x = " + fmtNumber(s.offset) + " m");
  }
  // The time plots: every row, or 2000 evenly spaced (the last kept) for a longer run.
  std::vector<std::size_t> plotted;
  const std::size_t points = std::min<std::size_t>(rows, 2000);
  for (std::size_t k = 0; k < points; ++k)
    plotted.push_back(points == 1 ? 0 : static_cast<std::size_t>(std::llround(static_cast<double>(k) * (rows - 1) / (points - 1))));
  auto column = [&](const std::string& name) {
    std::vector<double> v;
    const std::size_t c = t.column(name);
    for (std::size_t r : plotted) v.push_back(t.rows[r][c]);
    return v;
  };
  const std::vector<double> time = column("t");
  if (t.has("ctrl_e_norm"))
    scene.addPlot("tracking error |e|", "m", time, {{"|e|", column("ctrl_e_norm")}});
  else if (t.has("ctrl_e_x") && t.has("ctrl_e_y") && t.has("ctrl_e_z")) {
    std::vector<double> e;
    for (std::size_t r : plotted) e.push_back(hypot3(t.at(r, "ctrl_e_x"), t.at(r, "ctrl_e_y"), t.at(r, "ctrl_e_z")));
    scene.addPlot("position error |e|", "m", time, {{"|e|", e}});
  }
  {
    std::vector<std::pair<std::string, std::vector<double>>> tau;
    for (const std::string& n : robot->speedNames())
      if (t.has("tau_" + n) && tau.size() < 7) tau.emplace_back(n, column("tau_" + n));
    if (!tau.empty())
      scene.addPlot(robot->nv() > 7 ? "joint torques (the first 7)" : "joint torques", "N m", time, tau);
  }
  if (has_f)
    scene.addPlot(std::string("the sensor's reading (the contact force on the link") + (sc.sensor->in_link_frame ? ", link frame)" : ")"), "N",
                  time, {{"fx", column("fx")}, {"fy", column("fy")}, {"fz", column("fz")}});
  if (t.has("ctrl_tension_measured") && t.has("ctrl_tension_command"))
    scene.addPlot("internal tension", "N", time,
                  {{"measured", column("ctrl_tension_measured")}, {"command", column("ctrl_tension_command")}});
  if (closed && t.has("position_constraint_error"))
    scene.addPlot("constraint error", "m", time, {{"position", column("position_constraint_error")}});
  if (t.has("kinetic_energy")) scene.addPlot("kinetic energy", "J", time, {{"T", column("kinetic_energy")}});
  const std::string name = m["scenario"].value("name", "run");
  const std::string label = fs::path(sim->label()).extension() == ".urdf" ? robot->name() : sim->label();
  std::string subtitle = label + ", " + sc.controller + " controller, " + toString(sc.integrator.kind) + "; " +
                         std::to_string(rows) + " rows over " + fmtSeconds(time.back() - time.front());
  if (m.contains("complete") && m["complete"] == false)
    subtitle += " (the run is INCOMPLETE: " + (m["failure"].is_string() ? m["failure"].get<std::string>() : std::string("?")) + ")";
  nlohmann::json j = nlohmann::json::parse(scene.json("run " + name + " (" + folder.filename().string() + ")", subtitle, name));
  j["timed"] = true;
  j["run"] = {{"folder", folder.filename().string()}, {"scenario", name}, {"rows", rows}};
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace opspace::studies

namespace opspace::studies {

std::string studyScene(const fs::path& folder, const SceneOptions& options, int max_frames) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) throw BadInput("study folder '" + folder.string() + "' does not exist or is not a folder");
  const fs::path manifest_path = folder / "manifest.json", samples_path = folder / "samples.csv", spec_path = folder / "spec.toml";
  for (const fs::path& p : {manifest_path, samples_path, spec_path})
    if (!fs::is_regular_file(p, ec))
      throw BadInput("study folder '" + folder.string() + "' has no " + p.filename().string() +
                     "; is it a folder `opspace study run` wrote?");
  if (max_frames < 2) throw BadInput("--max-frames: must be at least 2, got " + std::to_string(max_frames));
  const nlohmann::json m = readManifest(manifest_path);
  if (!m.is_object() || !m.contains("spec") || !m["spec"].is_object() || m.value("study", "") == "simulate")
    throw BadInput(manifest_path.string() + ": not a study run (no \"spec\"); opspace view --study shows the folders "
                   "`opspace study run` writes");
  std::vector<std::string> systems_files;
  if (m["spec"].contains("systems_files")) {
    for (const auto& f : m["spec"]["systems_files"]) {
      if (f.is_object()) systems_files.push_back(f.value("file", ""));
      else if (f.is_string()) systems_files.push_back(f.get<std::string>());
    }
  }
  // The folder's copy of the spec, its relative paths from where the original was.
  const StudySpec spec = parseStudySpec(spec_path.string(), SystemRegistry::withFiles(systems_files), m["spec"].value("base_dir", ""));
  std::shared_ptr<const RobotModel> robot;
  OperationalPoint point;
  ModelOptions mo;
  mo.gravity = spec.gravity;
  if (spec.system_type == "arm") {
    robot = std::make_shared<const RobotModel>(RobotModel::fromUrdfFile(spec.robot, mo));
    point.link = spec.tip;
    point.p_L = spec.point;
    point.task = TaskSelection::parse(spec.task);
  } else if (spec.system_type == "macro-mini") {
    robot = std::make_shared<const RobotModel>(RobotModel::fromUrdfString(composeMacroMini(spec.macro_mini->spec).urdf_xml,
                                                                          spec.macro_mini->name, mo));
    point = spec.macro_mini->operationalPoint();
  } else {
    throw Unsupported(spec_path.string() + ": a study of a " + spec.system_type +
                      " system is not drawn (its samples hold object poses, not the arms' q); view the system itself "
                      "with opspace view --system " + (spec.multi_arm ? spec.multi_arm->name : std::string("NAME")));
  }
  CsvTable t;
  try {
    t = readCsvTable(samples_path.string());
  } catch (const std::exception& e) {
    throw BadInput(e.what());
  }
  if (t.rows.empty()) throw BadInput(samples_path.string() + ": no rows");
  std::vector<std::size_t> qcol;
  for (const std::string& n : robot->coordinateNames()) {
    if (!t.has("q_" + n)) throw BadInput(samples_path.string() + ": no column 'q_" + n + "'");
    qcol.push_back(t.column("q_" + n));
  }
  const std::size_t rows = t.rows.size();
  const std::size_t want = std::min<std::size_t>(rows, static_cast<std::size_t>(max_frames));
  RobotScene scene(robot, options);
  if (rows > want)
    scene.addNotice("samples.csv has " + std::to_string(rows) + " samples: " + std::to_string(want) + " frames are shown, evenly spaced");
  if (!spec.parameters.empty())
    scene.addNotice("the study's [[parameter]] axes (mass scales and the like) are not drawn: each frame is the unedited robot at the sample's q");
  const bool has_sample = t.has("sample");
  for (std::size_t k = 0; k < want; ++k) {
    const std::size_t r = want == 1 ? 0 : static_cast<std::size_t>(std::llround(static_cast<double>(k) * (rows - 1) / (want - 1)));
    Eigen::VectorXd q(static_cast<Eigen::Index>(qcol.size()));
    for (std::size_t c = 0; c < qcol.size(); ++c) q(static_cast<Eigen::Index>(c)) = t.rows[r][qcol[c]];
    if (!q.allFinite()) throw BadInput(samples_path.string() + ": sample row " + std::to_string(r + 1) + " has a non-finite q");
    const long id = has_sample ? std::lround(t.rows[r][t.column("sample")]) : static_cast<long>(r);
    scene.addConfiguration(q, {point}, std::nullopt, "sample " + std::to_string(id) + " of " + std::to_string(rows));
  }
  nlohmann::json j = nlohmann::json::parse(
      scene.json("study " + spec.name + " (" + folder.filename().string() + ")",
                 spec.description + " (" + std::to_string(rows) + " samples; scrub through them)", spec.name));
  j["timed"] = false;
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace opspace::studies
