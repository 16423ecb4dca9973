#include <opspace/studies/study_spec.hpp>
#include <opspace/io/data_directory.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <opspace/systems/macro_mini_systems.hpp>
#include <opspace/systems/multi_arm_systems.hpp>
#include <opspace/systems/shipped_robots.hpp>
#include <opspace/analysis/sweep_quantities.hpp>
#include <opspace/io/detail/toml_reader.hpp>
#include <opspace/studies/usage_error.hpp>

namespace opspace::studies {

namespace fs = std::filesystem;

const char* toString(SweepMethod m) {
  switch (m) {
    case SweepMethod::Grid: return "grid";
    case SweepMethod::Random: return "random";
    case SweepMethod::Halton: return "halton";
  }
  return "?";
}

std::string StudySpec::where(const std::string& key) const {
  const auto it = lines.find(key);
  return path + (it != lines.end() && it->second > 0 ? ":" + std::to_string(it->second) : "");
}

std::string studySpecsDirectory() { return (dataDirectory() / "studies" / "specs").string(); }

std::vector<std::string> builtinStudies() {
  std::vector<std::string> names;
  if (fs::is_directory(studySpecsDirectory()))
    for (const auto& e : fs::directory_iterator(studySpecsDirectory()))
      if (e.path().extension() == ".toml") names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

std::string resolveStudySpec(const std::string& name_or_path) {
  if (fs::is_regular_file(name_or_path)) return name_or_path;
  const fs::path builtin = fs::path(studySpecsDirectory()) / (name_or_path + ".toml");
  if (name_or_path.find('/') == std::string::npos && fs::is_regular_file(builtin)) return builtin.string();
  std::string list;
  for (const auto& n : builtinStudies()) list += (list.empty() ? "" : ", ") + n;
  throw UsageError("study '" + name_or_path + "' is neither a spec file nor a built-in study (built-in: " + list + ")");
}

StudySpec parseStudySpec(const std::string& path) { return parseStudySpec(path, SystemRegistry::shipped()); }

StudySpec parseStudySpec(const std::string& path, const SystemRegistry& given_registry, const std::string& base_dir) {
  if (!fs::is_regular_file(path)) throw UsageError(path + ": the study spec does not exist");
  const toml::table root = detail::TomlReader::parseFile(path);
  const detail::TomlReader r(path);
  r.onlyKeys(root, "top level", {"study", "system", "sweep", "parameter", "record"});
  StudySpec sp;
  sp.path = path;
  {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream os;
    os << in.rdbuf();
    sp.text = os.str();
  }
  // [study]
  const toml::table* st = r.table(root, "study", true);
  r.onlyKeys(*st, "[study]", {"name", "description", "seed", "chunk", "plot", "plot_plane"});
  const auto name = r.string(*st, "[study]", "name");
  if (!name || name->empty()) r.fail(st, "[study] name", "required: a non-empty name (the output folder's)");
  for (char c : *name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-'))
      r.fail(st->get("name"), "[study] name", "use letters, digits, '_' and '-' only, got '" + *name + "'");
  sp.name = *name;
  sp.description = r.string(*st, "[study]", "description").value_or("");
  sp.plot = r.string(*st, "[study]", "plot").value_or("");
  if (!sp.plot.empty() && sp.plot != "ellipses" && sp.plot != "anisotropy" && sp.plot != "margins" && sp.plot != "mass-ratio" &&
      sp.plot != "eigenvalues" && sp.plot != "theorem1" && sp.plot != "theorem3")
    r.fail(st->get("plot"), "[study] plot",
           "expected ellipses, anisotropy, margins, mass-ratio, eigenvalues, theorem1 or theorem3, got '" + sp.plot + "'");
  sp.plot_plane = r.string(*st, "[study]", "plot_plane").value_or("");
  if (!sp.plot_plane.empty() && sp.plot_plane != "x-y" && sp.plot_plane != "x-z" && sp.plot_plane != "y-z")
    r.fail(st->get("plot_plane"), "[study] plot_plane", "expected x-y, x-z or y-z, got '" + sp.plot_plane + "'");
  if (!sp.plot_plane.empty() && sp.plot != "ellipses")
    r.fail(st->get("plot_plane"), "[study] plot_plane", "goes with plot = \"ellipses\" (the plane the ellipses are drawn in)");
  if (const toml::node* n = st->get("seed")) {
    if (!n->is_integer() || n->value<std::int64_t>().value() < 0)
      r.fail(n, "[study] seed", "expected a non-negative integer");
    sp.seed = static_cast<std::uint64_t>(n->value<std::int64_t>().value());
  }
  if (const toml::node* n = st->get("chunk")) {
    if (!n->is_integer() || n->value<std::int64_t>().value() < 1 || n->value<std::int64_t>().value() > 1000000)
      r.fail(n, "[study] chunk", "expected an integer in [1, 1000000] (samples per checkpoint)");
    sp.chunk = static_cast<long>(n->value<std::int64_t>().value());
  }
  // [system]
  const toml::table* sy = r.table(root, "system", true);
  const fs::path base = base_dir.empty() ? fs::absolute(fs::path(path)).parent_path() : fs::path(base_dir);
  sp.base_dir = base.string();
  SystemRegistry registry = given_registry;
  if (const auto file = r.string(*sy, "[system]", "systems")) {
    try {
      registry.addFile((base / *file).string());
    } catch (const std::invalid_argument& e) {
      r.fail(sy->get("systems"), "[system] systems", e.what());
    }
  }
  sp.systems_files = registry.userFiles();
  sp.system_type = r.string(*sy, "[system]", "type").value_or("arm");
  if (sp.system_type == "arm") {
    r.onlyKeys(*sy, "[system]", {"type", "robot", "tip", "point", "task", "gravity", "systems"});
    const auto robot = r.string(*sy, "[system]", "robot");
    if (!robot) r.fail(sy, "[system] robot", "required for type = \"arm\" (a shipped name or a URDF path)");
    sp.robot_label = *robot;
    try {
      const fs::path rel = base / *robot;
      sp.robot = robot->find(".urdf") != std::string::npos && fs::exists(rel) ? rel.string() : registry.resolveRobot(*robot);
    } catch (const std::exception& e) {
      r.fail(sy->get("robot"), "[system] robot", e.what());
    }
    const auto tip = r.string(*sy, "[system]", "tip");
    if (!tip) r.fail(sy, "[system] tip", "required for type = \"arm\" (the link carrying the operational point)");
    sp.tip = *tip;
    sp.lines["system.tip"] = r.line(sy->get("tip"));
    sp.point = r.vec3(*sy, "[system]", "point", sp.point);
    sp.task = r.string(*sy, "[system]", "task").value_or("full");
    sp.lines["system.task"] = r.line(sy->get("task"));
    sp.gravity = r.vec3(*sy, "[system]", "gravity", sp.gravity);
  } else if (sp.system_type == "macro-mini") {
    r.onlyKeys(*sy, "[system]", {"type", "system", "systems"});
    const auto system = r.string(*sy, "[system]", "system");
    if (!system) r.fail(sy, "[system] system", "required for type = \"macro-mini\" (a macro/mini system, shipped or of [system] systems)");
    try {
      sp.macro_mini = registry.macroMini(*system);
    } catch (const std::invalid_argument& e) {
      r.fail(sy->get("system"), "[system] system", e.what());
    }
    sp.robot = sp.robot_label = *system;
  } else if (sp.system_type == "multi-arm") {
    r.onlyKeys(*sy, "[system]", {"type", "system", "systems"});
    const auto system = r.string(*sy, "[system]", "system");
    if (!system) r.fail(sy, "[system] system", "required for type = \"multi-arm\" (a multi-arm system, shipped or of [system] systems)");
    try {
      sp.multi_arm = registry.multiArm(*system);
    } catch (const std::invalid_argument& e) {
      r.fail(sy->get("system"), "[system] system", e.what());
    }
    sp.robot = sp.robot_label = *system;
  } else {
    r.fail(sy->get("type"), "[system] type", "expected \"arm\", \"macro-mini\" or \"multi-arm\", got \"" + sp.system_type + "\"");
  }
  // [sweep]
  const toml::table* sw = r.table(root, "sweep", true);
  r.onlyKeys(*sw, "[sweep]", {"method", "samples", "points", "coordinates", "fixed", "ranges"});
  const std::string method = r.string(*sw, "[sweep]", "method").value_or("random");
  if (method == "grid") sp.method = SweepMethod::Grid;
  else if (method == "random") sp.method = SweepMethod::Random;
  else if (method == "halton") sp.method = SweepMethod::Halton;
  else r.fail(sw->get("method"), "[sweep] method", "expected \"grid\", \"random\" or \"halton\", got \"" + method + "\"");
  auto positiveInteger = [&](const char* key, long max) -> long {
    const toml::node* n = sw->get(key);
    if (!n) return 0;
    if (!n->is_integer() || n->value<std::int64_t>().value() < 1 || n->value<std::int64_t>().value() > max)
      r.fail(n, std::string("[sweep] ") + key, "expected an integer in [1, " + std::to_string(max) + "]");
    return static_cast<long>(n->value<std::int64_t>().value());
  };
  sp.samples = positiveInteger("samples", 100000000);
  sp.points = positiveInteger("points", 100000);
  if (sp.method == SweepMethod::Grid) {
    if (sp.points < 2) r.fail(sw->get("points") ? sw->get("points") : sw, "[sweep] points", "required for method = \"grid\": an integer >= 2 per swept coordinate");
    if (sw->get("samples")) r.fail(sw->get("samples"), "[sweep] samples", "not used by method = \"grid\" (give points)");
  } else {
    if (sp.samples < 1) r.fail(sw, "[sweep] samples", "required for method = \"" + method + "\": a positive integer");
    if (sw->get("points")) r.fail(sw->get("points"), "[sweep] points", "only for method = \"grid\"");
  }
  sp.lines["sweep.coordinates"] = r.line(sw->get("coordinates"));
  if (const toml::node* n = sw->get("coordinates")) {
    if (n->is_string()) {
      if (n->value<std::string>().value() != "all") r.fail(n, "[sweep] coordinates", "expected \"all\" or a list of coordinate names");
    } else if (n->is_array()) {
      sp.all_coordinates = false;
      for (const auto& e : *n->as_array()) {
        if (!e.is_string()) r.fail(&e, "[sweep] coordinates", "expected a list of coordinate names (strings)");
        sp.coordinates.push_back(e.value<std::string>().value());
      }
      if (sp.coordinates.empty()) r.fail(n, "[sweep] coordinates", "the list is empty");
    } else {
      r.fail(n, "[sweep] coordinates", "expected \"all\" or a list of coordinate names");
    }
  }
  sp.fixed = r.numbers(*sw, "[sweep]", "fixed");
  sp.lines["sweep.fixed"] = r.line(sw->get("fixed"));
  if (const toml::node* n = sw->get("ranges")) {
    if (!n->is_table()) r.fail(n, "[sweep.ranges]", "expected a table of name = [lo, hi]");
    for (const auto& [k, v] : *n->as_table()) {
      const std::string key(k.str());
      const auto range = r.numbers(*n->as_table(), "[sweep.ranges]", key, 2);
      if (!((*range)(0) < (*range)(1))) r.fail(&v, "[sweep.ranges] " + key, "expected [lo, hi] with lo < hi");
      // A sample is lo + u (hi - lo): a width that overflows would make every sample inf or NaN.
      if (!std::isfinite((*range)(1) - (*range)(0)))
        r.fail(&v, "[sweep.ranges] " + key, "the width hi - lo overflows a double; use a range of finite width");
      sp.ranges[key] = {(*range)(0), (*range)(1)};
      sp.lines["sweep.ranges." + key] = r.line(&v);
    }
  }
  // [[parameter]]
  if (const toml::node* n = root.get("parameter")) {
    if (!n->is_array_of_tables()) r.fail(n, "[[parameter]]", "expected an array of tables ([[parameter]] blocks)");
    for (const auto& e : *n->as_array()) {
      const toml::table& t = *e.as_table();
      r.onlyKeys(t, "[[parameter]]", {"name", "link", "values"});
      ParameterAxis p;
      p.line = r.line(&e);
      const auto pname = r.string(t, "[[parameter]]", "name");
      if (!pname) r.fail(&t, "[[parameter]] name", "required: mass_scale, mini_mass_scale, link_mass_scale, grasp_width or object_mass_scale");
      const bool multi = *pname == "grasp_width" || *pname == "object_mass_scale";
      if (*pname != "mass_scale" && *pname != "mini_mass_scale" && *pname != "link_mass_scale" && !multi)
        r.fail(t.get("name"), "[[parameter]] name",
               "expected mass_scale, mini_mass_scale, link_mass_scale, grasp_width or object_mass_scale, got '" + *pname + "'");
      if (multi != (sp.system_type == "multi-arm"))
        r.fail(t.get("name"), "[[parameter]] name",
               multi ? *pname + " needs [system] type = \"multi-arm\""
                     : "a multi-arm system takes grasp_width and object_mass_scale, not " + *pname);
      if (*pname == "mini_mass_scale" && sp.system_type != "macro-mini")
        r.fail(t.get("name"), "[[parameter]] name", "mini_mass_scale needs [system] type = \"macro-mini\"");
      const auto link = r.string(t, "[[parameter]]", "link");
      if (*pname == "link_mass_scale" && (!link || link->empty()))
        r.fail(&t, "[[parameter]] link", "required for link_mass_scale: the link whose mass and inertia are scaled");
      if (*pname != "link_mass_scale" && link) r.fail(t.get("link"), "[[parameter]] link", "only for link_mass_scale");
      p.name = *pname;
      p.link = link.value_or("");
      for (const auto& q : sp.parameters)
        if (q.name == p.name && q.link == p.link)
          r.fail(t.get("name"), "[[parameter]] name", "'" + p.name + (p.link.empty() ? "" : " " + p.link) + "' is given twice");
      const auto values = r.numbers(t, "[[parameter]]", "values");
      if (!values || values->size() == 0) r.fail(&t, "[[parameter]] values", "required: a non-empty list of positive numbers");
      for (Eigen::Index i = 0; i < values->size(); ++i) {
        if (!((*values)(i) > 0)) r.fail(t.get("values"), "[[parameter]] values", "entry " + std::to_string(i + 1) + " must be positive");
        p.values.push_back((*values)(i));
      }
      sp.parameters.push_back(p);
    }
  }
  // [record]
  const toml::table* rec = r.table(root, "record", true);
  r.onlyKeys(*rec, "[record]", {"quantities", "directions"});
  const toml::node* qn = rec->get("quantities");
  if (!qn || !qn->is_array() || qn->as_array()->empty())
    r.fail(qn ? qn : rec, "[record] quantities", "required: a non-empty list of quantity names (" + quantityNamesList() + ")");
  for (const auto& e : *qn->as_array()) {
    if (!e.is_string()) r.fail(&e, "[record] quantities", "expected quantity names (strings)");
    const std::string q = e.value<std::string>().value();
    const SweepQuantity* known = findSweepQuantity(q);
    if (!known) r.fail(&e, "[record] quantities", "unknown quantity '" + q + "' (known: " + quantityNamesList() + ")");
    if (known->needs == SweepSystem::MacroMini && sp.system_type != "macro-mini")
      r.fail(&e, "[record] quantities", "'" + q + "' needs [system] type = \"macro-mini\"");
    if (known->needs == SweepSystem::MultiArm && sp.system_type != "multi-arm")
      r.fail(&e, "[record] quantities", "'" + q + "' needs [system] type = \"multi-arm\"");
    if (known->needs != SweepSystem::MultiArm && sp.system_type == "multi-arm")
      r.fail(&e, "[record] quantities", "'" + q + "' is not available for a multi-arm system (theorem3_margin is)");
    if (std::find(sp.quantities.begin(), sp.quantities.end(), q) != sp.quantities.end())
      r.fail(&e, "[record] quantities", "'" + q + "' is listed twice");
    sp.quantities.push_back(q);
  }
  if (const toml::node* dn = rec->get("directions")) {
    if (!dn->is_array()) r.fail(dn, "[record] directions", "expected a list of [x, y, z] directions");
    for (const auto& e : *dn->as_array()) {
      if (!e.is_array() || e.as_array()->size() != 3) r.fail(&e, "[record] directions", "each direction is [x, y, z]");
      Eigen::Vector3d d;
      for (int i = 0; i < 3; ++i) {
        const toml::node& c = *e.as_array()->get(static_cast<size_t>(i));
        if (!c.is_number()) r.fail(&c, "[record] directions", "each direction is three numbers");
        d(i) = r.numberValue(c, "[record] directions");
      }
      if (!d.allFinite() || d.norm() < 1e-12) r.fail(&e, "[record] directions", "a direction must be finite and non-zero");
      sp.directions.push_back(d.normalized());
    }
  }
  const bool wants_directions = std::find(sp.quantities.begin(), sp.quantities.end(), "effective_mass") != sp.quantities.end();
  if (wants_directions && sp.directions.empty())
    r.fail(rec, "[record] directions", "required by effective_mass: a list of [x, y, z] directions");
  if (!wants_directions && !sp.directions.empty())
    r.fail(rec->get("directions"), "[record] directions", "only used by effective_mass, which is not recorded");
  if (sp.plot == "ellipses")  // the plot draws each sample's ellipse at its operational point
    for (const char* needed : {"tip_position", "ellipsoid_axes"})
      if (std::find(sp.quantities.begin(), sp.quantities.end(), needed) == sp.quantities.end())
        r.fail(st->get("plot"), "[study] plot", std::string("\"ellipses\" needs the quantity ") + needed + " in [record] quantities");
  return sp;
}

}  // namespace opspace::studies
