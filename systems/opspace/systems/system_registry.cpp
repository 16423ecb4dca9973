#include <opspace/systems/system_registry.hpp>

#include <filesystem>
#include <set>

#include <opspace/errors.hpp>
#include <opspace/systems/detail/registry_entries.hpp>
#include <opspace/model/multi_arm.hpp>
#include <opspace/model/robot_model.hpp>

namespace opspace {
namespace {

namespace fs = std::filesystem;

template <class T>
T findEntry(const std::vector<T>& all, const std::string& name, const std::string& what,
            const std::vector<std::string>& files) {
  std::string names;
  for (const auto& e : all) {
    if (e.name == name) return e;
    names += (names.empty() ? "" : ", ") + e.name;
  }
  if (files.empty()) throw BadInput("'" + name + "' is not a shipped " + what + " (" + names + ")");
  std::string where;
  for (size_t i = 0; i < files.size(); ++i) where += (i ? ", " : "") + files[i];
  throw BadInput("'" + name + "' is not a " + what + " shipped or in " + where + " (" + names + ")");
}

}  // namespace

SystemRegistry SystemRegistry::shipped() {
  SystemRegistry r;
  r.robots_ = loadShippedRobots();
  r.macro_mini_ = loadShippedMacroMini();
  r.multi_arm_ = loadShippedMultiArm();
  r.shipped_robots_ = r.robots_.size();
  r.shipped_macro_mini_ = r.macro_mini_.size();
  r.shipped_multi_arm_ = r.multi_arm_.size();
  return r;
}

namespace {
template <class T>
std::vector<T> after(const std::vector<T>& all, size_t shipped) {
  return std::vector<T>(all.begin() + static_cast<std::ptrdiff_t>(shipped), all.end());
}
}  // namespace

std::vector<ShippedRobot> SystemRegistry::userRobots() const { return after(robots_, shipped_robots_); }
std::vector<ShippedMacroMini> SystemRegistry::userMacroMiniSystems() const { return after(macro_mini_, shipped_macro_mini_); }
std::vector<ShippedMultiArm> SystemRegistry::userMultiArmSystems() const { return after(multi_arm_, shipped_multi_arm_); }

SystemRegistry SystemRegistry::withFiles(const std::vector<std::string>& files) {
  SystemRegistry r = shipped();
  for (const auto& f : files) r.addFile(f);
  return r;
}

void SystemRegistry::addFile(const std::string& given) {
  std::error_code ec;
  if (!fs::is_regular_file(given, ec)) throw BadInput("systems file '" + given + "' does not exist or is not a file");
  const std::string path = fs::absolute(given).lexically_normal().string();
  for (const auto& f : user_files_)
    if (f == path) return;  // the same file twice (--systems and a spec's own systems key): once
  const detail::TomlReader reader(path);
  const toml::table root = detail::TomlReader::parseFile(path);
  if (root.empty()) reader.fail(&root, "top level", "no entries: give one table per robot or system (docs/systems.md)");
  const fs::path dir = fs::path(path).parent_path();
  std::set<std::string> taken;
  for (const auto& r : robots_) taken.insert(r.name);
  for (const auto& s : macro_mini_) taken.insert(s.name);
  for (const auto& s : multi_arm_) taken.insert(s.name);
  // Parsed into copies first: a bad entry leaves the registry as it was.
  std::vector<ShippedRobot> robots;
  std::vector<ShippedMacroMini> macro_mini;
  std::vector<ShippedMultiArm> multi_arm;
  reader.forEachEntry(root, [&](const std::string& name, const toml::table& t) {
    const std::string sec = "[" + name + "]";
    if (!taken.insert(name).second)
      reader.fail(&t, sec, "the name '" + name + "' is already registered (shipped or in an earlier systems file); rename it");
    const bool is_macro_mini = t.contains("macro") || t.contains("mini") || t.contains("mount_link");
    const bool is_multi_arm = t.contains("arm");
    const bool is_robot = t.contains("urdf");
    if (int(is_macro_mini) + int(is_multi_arm) + int(is_robot) != 1)
      reader.fail(&t, sec,
                  is_macro_mini || is_multi_arm || is_robot
                      ? "mixes the keys of different kinds of entry (macro/mini: macro, mini, mount_link; multi-arm: "
                        "[[" + name + ".arm]]; robot: urdf)"
                      : "of no known kind: a macro/mini system has macro, mini and mount_link, a multi-arm system has "
                        "[[" + name + ".arm]] tables, a robot has urdf (docs/systems.md)");
    // Each entry is loaded once here, so that a bad one is named where it is written and no
    // command stops half way through its output: the composed model, the tip, the size of
    // nominal_q, and for a closed chain the assembly at its nominal object pose.
    try {
      if (is_macro_mini) {
        macro_mini.push_back(detail::parseMacroMiniEntry(reader, dir, name, t));
        const MacroMiniModel mm = loadMacroMini(macro_mini.back());
        if (!mm.model->hasLink(macro_mini.back().operationalPoint().link))
          throw BadInput("tip '" + macro_mini.back().tip + "' is not a link of the mini");
      } else if (is_multi_arm) {
        multi_arm.push_back(detail::parseMultiArmEntry(reader, dir, name, t));
        const ShippedMultiArm& e = multi_arm.back();
        const MultiArmSystem sys = composeMultiArm(e.spec);
        const RobotModel model = RobotModel::fromUrdfString(sys.urdf_xml, e.name, sys.options);
        (void)assembleMultiArm(model, sys, e.spec, e.R_WO, e.p_WO);
      } else {
        robots.push_back(detail::parseRobotEntry(reader, dir, name, t));
        const RobotModel model = RobotModel::fromUrdfFile(robots.back().urdf_path);
        if (!model.hasLink(robots.back().tip)) throw BadInput("tip '" + robots.back().tip + "' is not a link of " + robots.back().urdf_path);
        if (robots.back().nominal_q.size() != model.nq())
          throw BadInput("nominal_q has " + std::to_string(robots.back().nominal_q.size()) + " values; the robot has " +
                         std::to_string(model.nq()) + " coordinates");
      }
    } catch (const BadInput& e) {
      if (std::string(e.what()).rfind(path, 0) == 0) throw;  // already names this file and its line
      reader.fail(&t, sec, e.what());
    } catch (const std::runtime_error& e) {  // the closed chain cannot be assembled at its nominal pose
      reader.fail(&t, sec, std::string(e.what()) + " (object_xyz, object_rpy and each arm's q_guess)");
    }
  });
  robots_.insert(robots_.end(), robots.begin(), robots.end());
  macro_mini_.insert(macro_mini_.end(), macro_mini.begin(), macro_mini.end());
  multi_arm_.insert(multi_arm_.end(), multi_arm.begin(), multi_arm.end());
  user_files_.push_back(path);
}

ShippedRobot SystemRegistry::robot(const std::string& name) const { return findEntry(robots_, name, "robot", user_files_); }

ShippedMacroMini SystemRegistry::macroMini(const std::string& name) const {
  return findEntry(macro_mini_, name, "macro/mini system", user_files_);
}

ShippedMultiArm SystemRegistry::multiArm(const std::string& name) const {
  return findEntry(multi_arm_, name, "multi-arm system", user_files_);
}

std::string SystemRegistry::resolveRobot(const std::string& name_or_path) const {
  std::string names;
  for (const auto& r : robots_) {
    if (r.name == name_or_path) return r.urdf_path;
    names += (names.empty() ? "" : ", ") + r.name;
  }
  if (fs::is_regular_file(name_or_path)) return name_or_path;
  throw BadInput("'" + name_or_path + "' is neither a " + (user_files_.empty() ? "shipped" : "shipped or registered") +
                 " robot (" + names + ") nor a URDF file");
}

}  // namespace opspace
