#include <opspace/studies/scenario.hpp>

#include <cmath>
#include <filesystem>
#include <set>
#include <toml++/toml.h>

#include <opspace/io/csv_writer.hpp>
#include <opspace/io/detail/toml_reader.hpp>
#include <opspace/studies/usage_error.hpp>

#include <opspace/systems/macro_mini_systems.hpp>
#include <opspace/systems/multi_arm_systems.hpp>
#include <opspace/systems/shipped_robots.hpp>

namespace opspace::studies {
namespace {

namespace fs = std::filesystem;

ContactSurface parseSurface(const detail::TomlReader& r, const toml::table& t, const std::string& section) {
  r.onlyKeys(t, section, {"name", "shape", "normal", "offset", "center", "radius", "stiffness", "damping", "friction",
                          "tangential_damping"});
  ContactSurface s;
  s.name = r.string(t, section, "name").value_or("surface");
  const std::string shape = r.string(t, section, "shape").value_or("plane");
  if (shape == "plane") {
    s.shape = ContactSurface::Shape::Plane;
    s.normal = r.vec3(t, section, "normal", Eigen::Vector3d::UnitZ());
    if (s.normal.norm() == 0) r.fail(t.get("normal"), section + " normal", "the zero vector");
    s.normal.normalize();
    s.offset = r.number(t, section, "offset").value_or(0.0);
  } else if (shape == "sphere") {
    s.shape = ContactSurface::Shape::Sphere;
    s.center = r.vec3(t, section, "center", Eigen::Vector3d::Zero());
    if (!t.get("radius")) r.fail(&t, section + " radius", "required for a sphere");
    s.radius = r.positive(t, section, "radius", 1.0);
  } else {
    r.fail(t.get("shape"), section + " shape", "expected \"plane\" or \"sphere\", got \"" + shape + "\"");
  }
  s.stiffness = r.nonNegative(t, section, "stiffness", s.stiffness);
  s.damping = r.nonNegative(t, section, "damping", s.damping);
  s.friction = r.nonNegative(t, section, "friction", 0.0);
  s.tangential_damping = r.nonNegative(t, section, "tangential_damping", 0.0);
  return s;
}

// axis, start_direction, radius, period, amplitude of a [controller.trajectory] circle.
void parseCircle(const detail::TomlReader& r, const toml::table& t, const std::string& ts, CircleSpec& c) {
  c.axis = r.vec3(t, ts, "axis", c.axis);
  if (c.axis.norm() == 0) r.fail(t.get("axis"), ts + " axis", "the zero vector");
  c.start_direction = r.vec3(t, ts, "start_direction", c.start_direction);
  if ((c.start_direction - c.start_direction.dot(c.axis.normalized()) * c.axis.normalized()).norm() < 1e-9)
    r.fail(t.get("start_direction") ? t.get("start_direction") : &t, ts + " start_direction",
           "must not be parallel to the axis");
  c.radius = r.nonNegative(t, ts, "radius", c.radius);
  c.period = r.positive(t, ts, "period", c.period);
  c.amplitude = r.number(t, ts, "amplitude").value_or(c.amplitude);
  c.ramp = r.nonNegative(t, ts, "ramp", c.ramp);
}

template <class F>
void forEachTable(const detail::TomlReader& r, const toml::table& parent, const std::string& key, const std::string& section, F f) {
  const toml::node* n = parent.get(key);
  if (!n) return;
  if (n->is_table()) {
    f(*n->as_table());
    return;
  }
  if (!n->is_array_of_tables()) r.fail(n, section, "expected a table or an array of tables [[...]]");
  for (const auto& e : *n->as_array()) f(*e.as_table());
}

}  // namespace

std::string Scenario::where(const std::string& key) const {
  auto it = lines.find(key);
  return path + (it != lines.end() && it->second > 0 ? ":" + std::to_string(it->second) : "");
}

Eigen::Vector3d CircleSpec::startUnit() const {
  const Eigen::Vector3d a = axis.normalized();
  return (start_direction - start_direction.dot(a) * a).normalized();
}

TaskTrajectory CircleSpec::from(const Eigen::Vector3d& start, const Eigen::Matrix3d& R0,
                                const std::optional<Eigen::Vector3d>& center) const {
  const Eigen::Vector3d u = startUnit();
  return circleTrajectory(center.value_or(start - radius * u), axis.normalized(), u, radius, period, R0, amplitude, ramp);
}

Scenario loadScenario(const std::string& path) { return loadScenario(path, SystemRegistry::shipped()); }

Scenario loadScenario(const std::string& path, const SystemRegistry& given_registry) {
  if (!fs::is_regular_file(path)) throw UsageError("scenario file '" + path + "' does not exist or is not a file");
  toml::table root;
  try {
    root = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    throw UsageError(path + ":" + std::to_string(e.source().begin.line) + ": TOML syntax: " + std::string(e.description()));
  }
  const detail::TomlReader r(path);
  r.onlyKeys(root, "top level", {"scenario", "robot", "controller", "environment", "sensor", "integrator", "run"});
  Scenario sc;
  sc.path = path;
  const fs::path base = fs::path(path).parent_path();

  const toml::table* s = r.table(root, "scenario", true);
  r.onlyKeys(*s, "[scenario]", {"name", "description"});
  sc.name = r.string(*s, "[scenario]", "name").value_or("");
  if (sc.name.empty() || sc.name.find_first_of("/\\. ") == 0 || sc.name.find('/') != std::string::npos)
    r.fail(s->get("name") ? s->get("name") : s, "[scenario] name", "required: a folder name without '/'");
  sc.description = r.string(*s, "[scenario]", "description").value_or("");

  const toml::table* rb = r.table(root, "robot", true);
  r.onlyKeys(*rb, "[robot]", {"name", "urdf", "type", "arm", "tip", "q_arm", "separation", "object_mass", "q0",
                              "qdot0", "gravity", "system", "systems"});
  SystemRegistry registry = given_registry;
  if (const auto file = r.string(*rb, "[robot]", "systems")) {
    try {
      registry.addFile((base / *file).string());
    } catch (const std::invalid_argument& e) {
      r.fail(rb->get("systems"), "[robot] systems", e.what());
    }
  }
  sc.systems_files = registry.userFiles();
  const std::string type = r.string(*rb, "[robot]", "type").value_or("arm");
  if (type == "arm") {
    const auto name = r.string(*rb, "[robot]", "name");
    const auto urdf = r.string(*rb, "[robot]", "urdf");
    if (name.has_value() == urdf.has_value())
      r.fail(rb, "[robot]", "give exactly one of name (a shipped robot) or urdf (a path)");
    try {
      sc.robot = name ? registry.resolveRobot(*name) : registry.resolveRobot((base / *urdf).string());
    } catch (const std::invalid_argument& e) {
      r.fail(rb->get(name ? "name" : "urdf"), std::string("[robot] ") + (name ? "name" : "urdf"), e.what());
    }
  } else if (type == "dual-arm") {
    sc.dual_arm = true;
    const auto arm = r.string(*rb, "[robot]", "arm");
    if (!arm) r.fail(rb, "[robot] arm", "required for type = \"dual-arm\"");
    try {
      sc.robot = registry.resolveRobot(*arm);
    } catch (const std::invalid_argument& e) {
      r.fail(rb->get("arm"), "[robot] arm", e.what());
    }
    sc.dual.arm_urdf = sc.robot;
    const auto tip = r.string(*rb, "[robot]", "tip");
    if (!tip) r.fail(rb, "[robot] tip", "required for type = \"dual-arm\"");
    sc.dual.tip_link = *tip;
    const auto q_arm = r.numbers(*rb, "[robot]", "q_arm");
    if (!q_arm) r.fail(rb, "[robot] q_arm", "required for type = \"dual-arm\"");
    sc.dual.q_arm = *q_arm;
    sc.lines["robot.q_arm"] = r.line(rb->get("q_arm"));
    sc.dual.separation = r.positive(*rb, "[robot]", "separation", sc.dual.separation);
    sc.dual.object_mass = r.positive(*rb, "[robot]", "object_mass", sc.dual.object_mass);
  } else if (type == "macro-mini") {
    const auto system = r.string(*rb, "[robot]", "system");
    if (!system) r.fail(rb, "[robot] system", "required for type = \"macro-mini\" (a macro/mini system, shipped or of [robot] systems)");
    try {
      sc.macro_mini = registry.macroMini(*system);
      sc.robot = sc.macro_mini->macro_path;
    } catch (const std::invalid_argument& e) {
      r.fail(rb->get("system"), "[robot] system", e.what());
    }
  } else if (type == "multi-arm") {
    const auto system = r.string(*rb, "[robot]", "system");
    if (!system) r.fail(rb, "[robot] system", "required for type = \"multi-arm\" (a multi-arm system, shipped or of [robot] systems)");
    try {
      sc.multi_arm = registry.multiArm(*system);
      sc.robot = sc.multi_arm->spec.arms.front().source;
      sc.gravity = sc.multi_arm->gravity;  // planar systems move in a vertical plane; [robot] gravity overrides
    } catch (const std::invalid_argument& e) {
      r.fail(rb->get("system"), "[robot] system", e.what());
    }
  } else {
    r.fail(rb->get("type"), "[robot] type",
           "expected \"arm\", \"dual-arm\", \"macro-mini\" or \"multi-arm\", got \"" + type + "\"");
  }
  sc.q0 = r.numbers(*rb, "[robot]", "q0");
  sc.lines["robot.q0"] = r.line(rb->get("q0"));
  sc.qdot0 = r.numbers(*rb, "[robot]", "qdot0");
  sc.lines["robot.qdot0"] = r.line(rb->get("qdot0"));
  if (!sc.dual_arm && !sc.multi_arm && !sc.q0) r.fail(rb, "[robot] q0", "required");
  sc.gravity = r.vec3(*rb, "[robot]", "gravity", sc.gravity);

  if (const toml::table* c = r.table(root, "controller", false)) {
    const std::string sec = "[controller]";
    sc.controller = r.string(*c, sec, "type").value_or("none");
    if (sc.controller == "none" || sc.controller == "joint-pd") {
      r.onlyKeys(*c, sec, {"type", "q_desired", "kp", "kd", "gravity_compensation", "servo_rate", "parameter_rate"});
    } else if (sc.controller == "operational-space") {
      r.onlyKeys(*c, sec, {"type", "tip", "point", "kp", "kv", "kf", "ki", "kvf", "integral_limit", "kp_posture",
                           "kd_posture", "force_axes", "force_frame_rpy", "desired_force", "null_space", "posture",
                           "servo_rate", "parameter_rate", "trajectory", "estimate_mass_scale", "decoupling", "velocity_terms", "k_limit", "limit_margin",
                           "desired_force_step", "force_step_time",
                           "estimate_payload_link", "estimate_payload_mass", "estimate_payload_point"});
    } else if (sc.controller == "singularity") {
      r.onlyKeys(*c, sec, {"type", "tip", "point", "task", "strategy", "factor", "eta", "band", "command", "rate",
                           "rate_sign", "kp_s", "kv_s", "s_damping", "damping", "truncation", "kp", "kv", "kp_posture",
                           "kd_posture", "posture", "servo_rate", "line"});
    } else if (sc.controller == "dextrous") {
      if (!sc.macro_mini) r.fail(c->get("type"), sec + " type", "\"dextrous\" needs [robot] type = \"macro-mini\"");
      r.onlyKeys(*c, sec, {"type", "kp", "kv", "k_dextrous", "k_limit", "limit_margin", "kd_null", "target", "coordination", "servo_rate", "trajectory"});
    } else if (sc.controller == "augmented-object") {
      if (!sc.multi_arm) r.fail(c->get("type"), sec + " type", "\"augmented-object\" needs [robot] type = \"multi-arm\"");
      r.onlyKeys(*c, sec, {"type", "kp", "kv", "kd_null", "split", "squeeze", "tension_ki", "estimate_mass_scale", "servo_rate", "trajectory"});
    } else {
      r.fail(c->get("type"), sec + " type",
             "expected \"none\", \"joint-pd\", \"operational-space\", \"singularity\", \"dextrous\" or "
             "\"augmented-object\", got \"" + sc.controller + "\"");
    }
    if (sc.controller == "joint-pd") {
      sc.q_desired = r.numbers(*c, sec, "q_desired");
      sc.lines["controller.q_desired"] = r.line(c->get("q_desired"));
      const auto kp = r.numbers(*c, sec, "kp", -1, true), kd = r.numbers(*c, sec, "kd", -1, true);
      if (!kp) r.fail(c, sec + " kp", "required for joint-pd");
      if (!kd) r.fail(c, sec + " kd", "required for joint-pd");
      for (const auto& [key, v] : {std::pair{"kp", *kp}, std::pair{"kd", *kd}})
        if ((v.array() < 0).any()) r.fail(c->get(key), sec + " " + key, "gains must be >= 0");
      sc.kp = *kp;
      sc.kd = *kd;
      sc.lines["controller.kp"] = r.line(c->get("kp"));
      sc.lines["controller.kd"] = r.line(c->get("kd"));
      sc.gravity_compensation = r.boolean(*c, sec, "gravity_compensation").value_or(true);
    }
    if (sc.controller == "operational-space") {
      OscScenario o;
      const auto tip = r.string(*c, sec, "tip");
      if (!tip) r.fail(c, sec + " tip", "required for operational-space");
      o.tip = *tip;
      sc.lines["controller.tip"] = r.line(c->get("tip"));
      o.point = r.vec3(*c, sec, "point", o.point);
      OperationalSpaceGains& g = o.gains;
      g.kp = r.nonNegative(*c, sec, "kp", g.kp);
      g.kv = r.nonNegative(*c, sec, "kv", g.kv);
      g.kf = r.nonNegative(*c, sec, "kf", g.kf);
      g.ki = r.nonNegative(*c, sec, "ki", g.ki);
      g.kvf = r.nonNegative(*c, sec, "kvf", g.kvf);
      g.integral_limit = r.nonNegative(*c, sec, "integral_limit", g.integral_limit);
      g.kp_posture = r.nonNegative(*c, sec, "kp_posture", 0.0);
      g.kd_posture = r.nonNegative(*c, sec, "kd_posture", 0.0);
      g.k_limit = r.nonNegative(*c, sec, "k_limit", 0.0);
      g.limit_margin = r.positive(*c, sec, "limit_margin", g.limit_margin);
      o.force_axes = r.string(*c, sec, "force_axes").value_or("all-motion");
      o.force_frame_rpy = r.vec3(*c, sec, "force_frame_rpy", o.force_frame_rpy);
      try {
        GeneralizedSelection::parse(o.force_axes);
      } catch (const std::invalid_argument& e) {
        r.fail(c->get("force_axes"), sec + " force_axes", e.what());
      }
      if (const auto f = r.numbers(*c, sec, "desired_force", 6)) o.desired_force = *f;
      if (const auto f = r.numbers(*c, sec, "desired_force_step", 6)) o.force_step = Eigen::Matrix<double, 6, 1>(*f);
      o.force_step_time = r.nonNegative(*c, sec, "force_step_time", 0.0);
      const std::string decoupling = r.string(*c, sec, "decoupling").value_or("full");
      if (decoupling != "full" && decoupling != "none")
        r.fail(c->get("decoupling"), sec + " decoupling", "expected \"full\" or \"none\", got \"" + decoupling + "\"");
      g.decoupled = decoupling == "full";
      const std::string velocity_terms = r.string(*c, sec, "velocity_terms").value_or("factored");
      if (velocity_terms != "factored" && velocity_terms != "held")
        r.fail(c->get("velocity_terms"), sec + " velocity_terms", "expected \"factored\" or \"held\", got \"" + velocity_terms + "\"");
      g.factor_velocity_terms = velocity_terms == "factored";
      if (const auto ns = r.string(*c, sec, "null_space")) {
        try {
          o.null_space = NullSpaceInverse::parse(*ns);
        } catch (const std::invalid_argument& e) {
          r.fail(c->get("null_space"), sec + " null_space", e.what());
        }
      }
      o.estimate.scale = r.positive(*c, sec, "estimate_mass_scale", 1.0);
      {
        const std::optional<std::string> payload_link = r.string(*c, sec, "estimate_payload_link");
        const double payload_mass = r.nonNegative(*c, sec, "estimate_payload_mass", 0.0);
        const Eigen::Vector3d payload_point = r.vec3(*c, sec, "estimate_payload_point", Eigen::Vector3d::Zero());
        if (payload_link)
          o.estimate.point_masses.push_back({*payload_link, payload_mass, payload_point});
        else
          for (const char* k : {"estimate_payload_mass", "estimate_payload_point"})
            if (c->get(k)) r.fail(c->get(k), sec + " " + k, "needs estimate_payload_link (the link the payload is on)");
      }
      sc.lines["controller.estimate"] = r.line(c->get("estimate_mass_scale") ? c->get("estimate_mass_scale") : c->get("estimate_payload_link"));
      o.posture = r.numbers(*c, sec, "posture");
      sc.lines["controller.posture"] = r.line(c->get("posture"));
      if (const toml::table* t = r.table(*c, "trajectory", false)) {
        const std::string ts = "[controller.trajectory]";
        r.onlyKeys(*t, ts, {"type", "position", "rpy", "center", "axis", "start_direction", "radius", "period", "amplitude", "ramp"});
        o.trajectory = r.string(*t, ts, "type").value_or("hold");
        if (o.trajectory != "hold" && o.trajectory != "circle")
          r.fail(t->get("type"), ts + " type", "expected \"hold\" or \"circle\", got \"" + o.trajectory + "\"");
        if (t->get("position")) o.position = r.vec3(*t, ts, "position", Eigen::Vector3d::Zero());
        if (t->get("rpy")) o.rpy = r.vec3(*t, ts, "rpy", Eigen::Vector3d::Zero());
        if (t->get("center")) o.center = r.vec3(*t, ts, "center", Eigen::Vector3d::Zero());
        parseCircle(r, *t, ts, o.circle);
      }
      sc.osc = o;
    }
    if (sc.controller == "singularity") {
      SingularityScenario g;
      const auto tip = r.string(*c, sec, "tip");
      if (!tip) r.fail(c, sec + " tip", "required for singularity");
      g.tip = *tip;
      sc.lines["controller.tip"] = r.line(c->get("tip"));
      g.point = r.vec3(*c, sec, "point", g.point);
      g.task = r.string(*c, sec, "task").value_or("full");
      try {
        TaskSelection::parse(g.task);
      } catch (const std::invalid_argument& e) {
        r.fail(c->get("task"), sec + " task", e.what());
      }
      SingularityControlOptions& o = g.options;
      auto parsed = [&](const char* key, auto parse, auto fallback) {
        if (const auto text = r.string(*c, sec, key)) {
          try {
            return parse(*text);
          } catch (const std::invalid_argument& e) {
            r.fail(c->get(key), sec + " " + key, e.what());
          }
        }
        return fallback;
      };
      o.strategy = parsed("strategy", parseSingularityStrategy, o.strategy);
      o.command = parsed("command", parseSingularityCommand, o.command);
      const auto factor = r.string(*c, sec, "factor");
      if (!factor) r.fail(c, sec + " factor", "required for singularity (e.g. \"wrist\" or \"elbow\")");
      o.factor = *factor;
      sc.lines["controller.factor"] = r.line(c->get("factor"));
      o.eta = r.positive(*c, sec, "eta", o.eta);
      o.band = r.nonNegative(*c, sec, "band", o.band);
      o.rate = r.nonNegative(*c, sec, "rate", o.rate);
      if (const auto sign = r.number(*c, sec, "rate_sign")) {
        if (*sign != -1.0 && *sign != 0.0 && *sign != 1.0) r.fail(c->get("rate_sign"), sec + " rate_sign", "expected -1, 0 or 1");
        o.rate_sign = static_cast<int>(*sign);
      }
      o.kp_s = r.positive(*c, sec, "kp_s", o.kp_s);
      o.kv_s = r.positive(*c, sec, "kv_s", o.kv_s);
      o.s_damping = r.positive(*c, sec, "s_damping", o.s_damping);
      o.damping = r.positive(*c, sec, "damping", o.damping);
      o.truncation = r.positive(*c, sec, "truncation", o.truncation);
      o.kp = r.nonNegative(*c, sec, "kp", o.kp);
      o.kv = r.positive(*c, sec, "kv", o.kv);
      o.kp_posture = r.nonNegative(*c, sec, "kp_posture", o.kp_posture);
      o.kd_posture = r.nonNegative(*c, sec, "kd_posture", o.kd_posture);
      g.posture = r.numbers(*c, sec, "posture");
      sc.lines["controller.posture"] = r.line(c->get("posture"));
      const toml::table* t = r.table(*c, "line", true);
      const std::string ts = "[controller.line]";
      r.onlyKeys(*t, ts, {"end_q", "through_q", "start_time", "duration", "back_and_forth", "dwell"});
      const auto end_q = r.numbers(*t, ts, "end_q");
      if (!end_q) r.fail(t, ts + " end_q", "required: the configuration whose pose ends the line");
      g.end_q = *end_q;
      sc.lines["controller.line.end_q"] = r.line(t->get("end_q"));
      g.through_q = r.numbers(*t, ts, "through_q");
      sc.lines["controller.line.through_q"] = r.line(t->get("through_q"));
      g.start_time = r.nonNegative(*t, ts, "start_time", g.start_time);
      g.move_duration = r.positive(*t, ts, "duration", g.move_duration);
      g.dwell = r.nonNegative(*t, ts, "dwell", g.dwell);
      g.back_and_forth = r.boolean(*t, ts, "back_and_forth").value_or(false);
      sc.singularity = g;
    }
    if (sc.controller == "augmented-object") {
      AugmentedScenario a;
      a.gains.kp = r.nonNegative(*c, sec, "kp", a.gains.kp);
      a.gains.kv = r.nonNegative(*c, sec, "kv", a.gains.kv);
      a.gains.kd_null = r.nonNegative(*c, sec, "kd_null", a.gains.kd_null);
      if (const auto split = r.string(*c, sec, "split")) {
        try {
          a.gains.split = parseForceSplit(*split);
        } catch (const std::invalid_argument& e) {
          r.fail(c->get("split"), sec + " split", e.what());
        }
      }
      a.squeeze = r.number(*c, sec, "squeeze").value_or(0.0);
      a.gains.tension_ki = r.nonNegative(*c, sec, "tension_ki", a.gains.tension_ki);
      a.estimate_mass_scale = r.positive(*c, sec, "estimate_mass_scale", 1.0);
      if (const toml::table* t = r.table(*c, "trajectory", false)) {
        const std::string ts = "[controller.trajectory]";
        r.onlyKeys(*t, ts, {"type", "axis", "start_direction", "radius", "period", "amplitude", "ramp"});
        const std::string trajectory_type = r.string(*t, ts, "type").value_or("circle");
        if (trajectory_type != "circle")
          r.fail(t->get("type"), ts + " type", "expected \"circle\", got \"" + trajectory_type + "\"");
        parseCircle(r, *t, ts, a.circle);
      }
      sc.augmented = a;
    }
    if (sc.controller == "dextrous") {
      DextrousScenario d;
      DextrousGains& g = d.gains;
      g.kp = r.nonNegative(*c, sec, "kp", g.kp);
      g.kv = r.nonNegative(*c, sec, "kv", g.kv);
      g.k_dextrous = r.nonNegative(*c, sec, "k_dextrous", g.k_dextrous);
      g.k_limit = r.nonNegative(*c, sec, "k_limit", g.k_limit);
      g.limit_margin = r.positive(*c, sec, "limit_margin", g.limit_margin);
      g.kd_null = r.nonNegative(*c, sec, "kd_null", g.kd_null);
      if (const auto target = r.numbers(*c, sec, "target")) g.target.assign(target->data(), target->data() + target->size());
      if (const auto mode = r.string(*c, sec, "coordination")) {
        if (*mode == "potential") g.coordination = DextrousCoordination::Potential;
        else if (*mode == "decoupled") g.coordination = DextrousCoordination::Decoupled;
        else r.fail(c->get("coordination"), sec + " coordination", "expected \"potential\" or \"decoupled\", got \"" + *mode + "\"");
      }
      if (const toml::table* t = r.table(*c, "trajectory", false)) {
        const std::string ts = "[controller.trajectory]";
        r.onlyKeys(*t, ts, {"type", "axis", "start_direction", "radius", "period", "ramp"});
        const std::string trajectory_type = r.string(*t, ts, "type").value_or("circle");
        if (trajectory_type != "circle")
          r.fail(t->get("type"), ts + " type", "expected \"circle\", got \"" + trajectory_type + "\"");
        parseCircle(r, *t, ts, d.circle);
      }
      sc.dextrous = d;
    }
    sc.servo_rate = r.positive(*c, sec, "servo_rate", sc.servo_rate);
    sc.parameter_rate = r.nonNegative(*c, sec, "parameter_rate", 0.0);
  }

  if (const toml::table* env = r.table(root, "environment", false)) {
    r.onlyKeys(*env, "[environment]", {"surface", "contact"});
    forEachTable(r, *env, "surface", "[[environment.surface]]",
                 [&](const toml::table& t) { sc.surfaces.push_back(parseSurface(r, t, "[[environment.surface]]")); });
    forEachTable(r, *env, "contact", "[[environment.contact]]", [&](const toml::table& t) {
      const std::string sec = "[[environment.contact]]";
      r.onlyKeys(t, sec, {"link", "points"});
      ContactPoints cp;
      const auto link = r.string(t, sec, "link");
      if (!link) r.fail(&t, sec + " link", "required");
      cp.link = *link;
      const toml::node* pts = t.get("points");
      if (!pts || !pts->is_array() || pts->as_array()->empty())
        r.fail(pts ? pts : &t, sec + " points", "required: a list of [x, y, z] points in the link frame");
      for (const auto& p : *pts->as_array()) {
        if (!p.is_array() || p.as_array()->size() != 3) r.fail(&p, sec + " points", "each point is [x, y, z]");
        Eigen::Vector3d v;
        for (int i = 0; i < 3; ++i) {
          const auto& e = (*p.as_array())[static_cast<size_t>(i)];
          if (!e.is_number()) r.fail(&e, sec + " points", "coordinates must be numbers");
          v(i) = r.numberValue(e, sec + " points");
          if (!std::isfinite(v(i))) r.fail(&e, sec + " points", "coordinates must be finite");
        }
        cp.points.push_back(v);
      }
      sc.lines["contact." + cp.link] = r.line(t.get("link"));
      sc.contacts.push_back(cp);
    });
    if (sc.surfaces.empty() != sc.contacts.empty())
      r.fail(env, "[environment]", "surfaces and contact points come together: give both [[environment.surface]] and "
                                   "[[environment.contact]]");
  }

  if (const toml::table* t = r.table(root, "sensor", false)) {
    const std::string sec = "[sensor]";
    r.onlyKeys(*t, sec, {"link", "point", "frame", "force_noise", "torque_noise", "cutoff_hz"});
    if (sc.contacts.empty()) r.fail(t, sec, "a force sensor needs an [environment] with contact points");
    ForceSensorSpec spec;
    const auto link = r.string(*t, sec, "link");
    if (!link) r.fail(t, sec + " link", "required");
    spec.link = *link;
    bool on_contact_link = false;
    for (const auto& cp : sc.contacts) on_contact_link |= cp.link == spec.link;
    if (!on_contact_link) r.fail(t->get("link"), sec + " link", "'" + spec.link + "' carries no contact points");
    spec.point = r.vec3(*t, sec, "point", Eigen::Vector3d::Zero());
    const std::string frame = r.string(*t, sec, "frame").value_or("link");
    if (frame != "link" && frame != "base") r.fail(t->get("frame"), sec + " frame", "expected \"link\" or \"base\"");
    spec.in_link_frame = frame == "link";
    spec.force_noise = r.nonNegative(*t, sec, "force_noise", 0.0);
    spec.torque_noise = r.nonNegative(*t, sec, "torque_noise", 0.0);
    spec.cutoff_hz = r.nonNegative(*t, sec, "cutoff_hz", 0.0);
    sc.sensor = spec;
  }

  if (const toml::table* t = r.table(root, "integrator", false)) {
    const std::string sec = "[integrator]";
    r.onlyKeys(*t, sec, {"type", "rtol", "atol", "projection_accuracy", "project", "max_step", "max_steps"});
    if (const auto type_name = r.string(*t, sec, "type")) {
      try {
        sc.integrator.kind = parseIntegratorKind(*type_name);
      } catch (const std::invalid_argument& e) {
        r.fail(t->get("type"), sec + " type", e.what());
      }
    }
    sc.integrator.rtol = r.positive(*t, sec, "rtol", sc.integrator.rtol);
    sc.integrator.atol = r.positive(*t, sec, "atol", sc.integrator.atol);
    sc.integrator.projection_accuracy = r.positive(*t, sec, "projection_accuracy", sc.integrator.projection_accuracy);
    sc.integrator.project = r.boolean(*t, sec, "project").value_or(true);
    sc.integrator.max_step = r.nonNegative(*t, sec, "max_step", 0.0);
    if (const toml::node* ms = t->get("max_steps")) {  // a whole number in [1, 1e12]: never cast out of range
      const double v = r.positive(*t, sec, "max_steps", 1.0);
      if (v != std::floor(v) || v > 1e12) {
        std::string got;
        appendCsvNumber(got, v);  // shortest round-trip text
        r.fail(ms, sec + " max_steps", "expected a whole number in [1, 1e12], got " + got);
      }
      sc.integrator.max_steps = static_cast<long>(v);
    }
    if (sc.integrator.kind == IntegratorKind::SimbodyRkm && !sc.integrator.project)
      r.fail(t->get("project"), sec + " project", "simbody-rkm always projects");
  }

  const toml::table* run = r.table(root, "run", true);
  const std::string sec = "[run]";
  r.onlyKeys(*run, sec, {"duration", "output_rate", "seed", "record_link", "record_point", "joint_stops", "effort_limits",
                         "stop_frequency", "stop_dissipation"});
  if (!run->get("duration")) r.fail(run, sec + " duration", "required");
  sc.duration = r.positive(*run, sec, "duration", 1.0);
  sc.output_rate = r.positive(*run, sec, "output_rate", 100.0);
  const auto seed = r.number(*run, sec, "seed");
  if (seed && (*seed < 0 || *seed > 4294967295.0 || *seed != std::floor(*seed)))
    r.fail(run->get("seed"), sec + " seed", "expected an integer in [0, 4294967295]");
  sc.seed = static_cast<unsigned>(seed.value_or(1));
  sc.joint_stops = r.boolean(*run, sec, "joint_stops").value_or(true);
  sc.effort_limits = r.boolean(*run, sec, "effort_limits").value_or(true);
  sc.stops.frequency = r.positive(*run, sec, "stop_frequency", sc.stops.frequency);
  if (sc.stops.frequency > 1e6)  // stiffer stops only make the integrator crawl (and k overflow)
    r.fail(run->get("stop_frequency"), sec + " stop_frequency", "must be <= 1e6 rad/s, got " + std::to_string(sc.stops.frequency));
  sc.stops.dissipation = r.nonNegative(*run, sec, "stop_dissipation", sc.stops.dissipation);
  sc.stops.enabled = sc.joint_stops;
  if (const auto link = r.string(*run, sec, "record_link")) {
    OperationalPoint p;
    p.link = *link;
    p.p_L = r.vec3(*run, sec, "record_point", Eigen::Vector3d::Zero());
    sc.record_point = p;
    sc.lines["run.record_link"] = r.line(run->get("record_link"));
  }
  if (sc.sensor) sc.sensor->seed = sc.seed;
  return sc;
}

}  // namespace opspace::studies
