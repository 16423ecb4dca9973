// `opspace view`: one self-contained HTML page with a 3-D view (docs/viewer.md) of a robot at a
// configuration, with its operational point's inertia ellipsoids, or of a simulation run folder.

#include <filesystem>
#include <iomanip>
#include <sstream>
#include <iostream>
#include <memory>

#include "cli_common.hpp"
#include "inspect_command.hpp"
#include <opspace/errors.hpp>
#include <opspace/io/number_list.hpp>
#include <opspace/studies/detail/run_folder.hpp>
#include <opspace/studies/usage_error.hpp>
#include <opspace/studies/view/scene.hpp>
#include <opspace/systems/macro_mini_systems.hpp>
#include <opspace/systems/multi_arm_systems.hpp>
#include <opspace/systems/system_registry.hpp>

namespace opspace::studies::cli {
namespace {
namespace fs = std::filesystem;

struct ViewArgs {
  RobotArgs robot;
  PointArgs point;
  std::string q, run, system, study, out, size = "720x480";
  std::vector<std::string> package_paths;
  bool frames = false, no_rotational = false;
  double scale = 0, rotational_scale = 0, eta = 0.05;
  int max_frames = 0;  ///< 0: the library's default (runs 600, studies 400)
};

void parseSize(const std::string& text, SceneOptions& o) {
  const std::size_t x = text.find('x');
  try {
    if (x == std::string::npos) throw std::invalid_argument("");
    std::size_t used = 0;
    o.width = std::stoi(text.substr(0, x), &used);
    if (used != x) throw std::invalid_argument("");
    o.height = std::stoi(text.substr(x + 1), &used);
    if (used != text.size() - x - 1) throw std::invalid_argument("");
  } catch (const std::exception&) {
    throw UsageError("--size: expected WIDTHxHEIGHT in pixels (e.g. 720x480), got '" + text + "'");
  }
}

int runView(const ViewArgs& a) {
  if (a.out.empty()) throw UsageError("--out: give the HTML file to write");
  const fs::path out(a.out);
  {
    std::error_code ec;
    const fs::path dir = out.parent_path().empty() ? fs::path(".") : out.parent_path();
    if (!fs::is_directory(dir, ec)) throw UsageError("--out: the folder '" + dir.string() + "' does not exist");
    if (fs::is_directory(out, ec)) throw UsageError("--out: '" + a.out + "' is a folder; give a file name");
  }
  if ((a.run.empty() ? 0 : 1) + (a.robot.robot.empty() ? 0 : 1) + (a.system.empty() ? 0 : 1) + (a.study.empty() ? 0 : 1) != 1)
    throw UsageError("give one of: a robot (a shipped name, a --systems name or a URDF path), --run FOLDER, --study FOLDER "
                     "or --system NAME");
  if (a.robot.robot.empty() && (a.point.point != "0,0,0" || a.point.task != "full" || a.robot.gravity != "0,0,-9.81"))
    throw UsageError("--point, --task and --gravity belong to a robot view; --run, --study and --system take them from "
                     "the run's scenario, the study's spec or the system's registry");
  SceneOptions o;
  o.package_paths = a.package_paths;
  o.joint_frames = a.frames;
  o.translational_scale = a.scale;
  o.rotational_scale = a.rotational_scale;
  o.rotational = !a.no_rotational;
  o.eta = a.eta;
  parseSize(a.size, o);
  validate(o);

  nlohmann::json scene;
  std::string title;
  if (!a.study.empty()) {
    if (!a.point.tip.empty() || !a.q.empty()) throw UsageError("--tip and --q belong to a robot view, not to --study");
    scene = nlohmann::json::parse(studyScene(a.study, o, a.max_frames ? a.max_frames : 400));
    title = scene.value("title", "opspace study");
  } else if (!a.system.empty()) {
    if (!a.point.tip.empty() || a.max_frames != 0) throw UsageError("--tip and --max-frames do not apply to --system");
    const SystemRegistry registry = SystemRegistry::withFiles(a.robot.systems_files);
    std::string names;
    for (const auto& m : registry.macroMiniSystems()) {
      names += (names.empty() ? "" : ", ") + m.name;
      if (m.name != a.system) continue;
      Eigen::VectorXd q = m.nominal_q;
      if (!a.q.empty()) q = parseNumberList(a.q, "--q");
      scene = nlohmann::json::parse(macroMiniScene(m.spec, m.operationalPoint(), m.miniPoint(), q, o, m.name));
    }
    for (const auto& m : registry.multiArmSystems()) {
      names += (names.empty() ? "" : ", ") + m.name;
      if (m.name != a.system) continue;
      if (!a.q.empty()) throw UsageError("--q does not apply to a multi-arm system: it is assembled at its nominal object pose");
      scene = nlohmann::json::parse(multiArmScene(m.spec, m.task, m.R_WO, m.p_WO, m.gravity, o, m.name));
    }
    if (scene.is_null()) throw UsageError("--system: no macro/mini or multi-arm system '" + a.system + "' (known: " + names + ")");
    title = scene.value("title", a.system);
  } else if (!a.run.empty()) {
    if (!a.point.tip.empty() || !a.q.empty()) throw UsageError("--tip and --q belong to a robot view, not to --run");
    scene = nlohmann::json::parse(runScene(a.run, o, a.max_frames ? a.max_frames : 600));
    title = scene.value("title", "opspace run");
  } else {
    if (a.max_frames != 0) throw UsageError("--max-frames belongs to --run and --study");
    std::string path;
    auto robot = std::make_shared<const RobotModel>(loadRobot(a.robot, path));
    Eigen::VectorXd q;
    if (a.q.empty()) {  // the zero configuration (unit quaternions), moved into the joint limits
      q = Eigen::VectorXd::Zero(robot->nq());
      for (const JointInfo& j : robot->joints())  // a floating joint's coordinates: qw, qx, qy, qz, x, y, z
        if (j.type == JointType::Floating && j.q_index >= 0) q(j.q_index) = 1.0;
      q = robot->normalizedQ(q.cwiseMax(robot->lowerLimits()).cwiseMin(robot->upperLimits()));
    } else {
      q = parseNumberList(a.q, "--q");
      if (q.size() != robot->nq())
        throw UsageError("--q has " + std::to_string(q.size()) + " values; " + robot->name() + " has " +
                         std::to_string(robot->nq()) + " coordinates");
      q = robot->normalizedQ(q);
    }
    std::vector<OperationalPoint> points;
    if (!a.point.tip.empty()) points.push_back(parsePoint(*robot, path, a.point));
    RobotScene rs(robot, o);
    rs.addConfiguration(q, points);
    std::string qs;
    for (Eigen::Index i = 0; i < q.size(); ++i) {
      std::ostringstream os;
      os << std::setprecision(6) << q(i);
      qs += (i ? ", " : "") + os.str();
    }
    title = robot->name() + (points.empty() ? "" : " with the inertia ellipsoids at '" + points[0].link + "'");
    scene = nlohmann::json::parse(rs.json(title, "q = [" + qs + "]" + (points.empty() ? "" : ", task " + points[0].task.describe()), robot->name()));
  }
  // The bundle is read after the input is checked: bad input is exit 2 with or without it.
  const std::string html = viewerPage({scene.dump()}, title);
  for (const auto& n : scene["notices"]) std::cerr << "opspace: notice: " << n.get<std::string>() << "\n";
  writeFileAtomically(out, html);
  std::cout << "wrote " << out.string() << " (" << scene["frames"].size() << (scene["frames"].size() == 1 ? " frame, " : " frames, ")
            << (html.size() + 1023) / 1024 << " KiB); open it in a browser\n";
  return 0;
}

}  // namespace

std::function<int()> addViewCommand(CLI::App& app) {
  auto args = std::make_shared<ViewArgs>();
  CLI::App* sub = app.add_subcommand("view", "A 3-D view in one self-contained HTML file: a robot with its ellipsoids, or a run");
  sub->add_option("robot", args->robot.robot, "Shipped robot name, a --systems robot's name, or URDF path");
  addSystemsOption(*sub, args->robot.systems_files);
  sub->add_option("--system", args->system, "A macro/mini or multi-arm system (shipped or --systems): Theorem 2 or 3 drawn");
  sub->add_option("--study", args->study, "A study run folder (opspace study run's output) to scrub through its samples");
  sub->add_option("--run", args->run, "A simulation run folder (opspace simulate's output) to play instead of a robot");
  sub->add_option("--out", args->out, "The HTML file to write")->required();
  sub->add_option("--tip", args->point.tip, "Link carrying the operational point (its ellipsoids are drawn)");
  sub->add_option("--point", args->point.point, "Point in the tip link frame: x,y,z (m)");
  sub->add_option("--task", args->point.task, "full | position | orientation | planar | rows such as vx,vy,wz");
  sub->add_option("--q", args->q, "Joint coordinates (default: zero, moved into the joint limits)");
  sub->add_option("--gravity", args->robot.gravity, "Gravity gx,gy,gz in the base frame (m/s^2)");
  sub->add_option("--package-path", args->package_paths,
                  "Where package://NAME/... meshes are: NAME=DIR, or DIR holding the package (repeatable)");
  sub->add_flag("--frames", args->frames, "Show the link frames from the start");
  sub->add_option("--ellipsoid-scale", args->scale, "Translational ellipsoid: semi-axis s sqrt(m), s in m/sqrt(kg) (0: chosen)");
  sub->add_option("--rotational-scale", args->rotational_scale, "Rotational ellipsoid's s in m/sqrt(kg m^2) (0: chosen)");
  sub->add_flag("--no-rotational", args->no_rotational, "Do not draw the rotational ellipsoid");
  sub->add_option("--eta", args->eta, "Half-width of the singularity neighbourhoods D_s (eq. 28)");
  sub->add_option("--size", args->size, "The drawing's size in pixels, WIDTHxHEIGHT");
  sub->add_option("--max-frames", args->max_frames, "--run (default 600) or --study (default 400): at most this many frames, evenly spaced");
  return [sub, args]() { return sub->parsed() ? runView(*args) : -1; };
}

}  // namespace opspace::studies::cli
