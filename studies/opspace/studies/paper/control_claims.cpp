// Claims "tracking", "force" and "two_rate" (§4), "singularity" (§5.3), "dextrous" (§6.1) and
// "augmented" (§7): the control claims, each judged from the trajectory.csv of runs of a shipped
// scenario. See claims.hpp.

#include <algorithm>
#include <chrono>
#include <functional>
#include <cmath>
#include <cstdio>
#include <random>
#include <sstream>

#include <opspace/io/data_directory.hpp>
#include <opspace/studies/csv_table.hpp>
#include <opspace/studies/paper/claims.hpp>
#include <opspace/studies/paper/detail/claim_format.hpp>

namespace opspace::studies::paper {
namespace {

namespace fs = std::filesystem;

/// Where a claim's runs go: options.scenario_folder, or a temporary folder removed at the end.
class RunPlace {
 public:
  explicit RunPlace(const fs::path& given) : root_(given) {
    if (root_.empty()) {
      std::random_device rd;
      root_ = fs::temp_directory_path() / ("opspace-claim-" + std::to_string(rd()) + "-" +
                                           std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()));
      temporary_ = true;
    }
  }
  ~RunPlace() {
    if (temporary_) {
      std::error_code ec;
      fs::remove_all(root_, ec);
    }
  }
  RunPlace(const RunPlace&) = delete;
  RunPlace& operator=(const RunPlace&) = delete;
  fs::path operator/(const std::string& name) const { return root_ / name; }

 private:
  fs::path root_;
  bool temporary_ = false;
};

struct ScenarioRun {
  CsvTable t;
  bool completed = false;
  std::string message;
  LimitReport limits;                ///< clamped torques and coordinates past a limit (servo ticks)
};

/// Runs a shipped scenario (studies/scenarios/<file>.toml) with `overrides` (and `edit`, for
/// what no override reaches) and the implementation's controller, into place/<run>; reads its
/// trajectory back.
ScenarioRun runScenario(const std::string& file, const std::string& run, const ScenarioOverrides& overrides,
                        const PaperImplementation& impl, const RunPlace& place,
                        const std::function<void(Scenario&)>& edit = nullptr) {
  Scenario sc = loadScenario((dataDirectory() / "studies" / "scenarios" / (file + ".toml")).string());
  applyOverrides(sc, overrides);
  if (edit) edit(sc);
  ScenarioSimulation sim(sc);
  if (impl.controller) {
    std::shared_ptr<Controller> c = impl.controller(run, sim);
    if (c != sim.controller()) sim.setController(std::move(c));
  }
  ScenarioRunOptions ro;
  ro.out = place / run;
  ro.quiet = true;
  ScenarioRun r;
  const ScenarioRunResult result = sim.run(ro);
  r.completed = result.simulation.completed;
  r.limits = result.simulation.limits;
  r.message = result.simulation.message;
  r.t = readCsvTable((result.folder / "trajectory.csv").string());
  return r;
}

std::string at(double t) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "t = %.3f s", t);
  return buf;
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

/// The run completed (1 sample, residual 0) or not (residual 1 against 0.5).
void recordCompleted(ClaimCheck& k, const ScenarioRun& r, const std::string& run) {
  k.record(r.completed ? 0.0 : 1.0, 0.5, run + (r.completed ? "" : ": " + r.message));
}

/// "no torque clamped, no joint past a limit" or "torque clamped at 12 ticks (peak 1.3x effort,
/// mini/joint1), past a limit at 3 ticks (peak 0.004)".
std::string limitsText(const LimitReport& L) {
  std::string joints_e, joints_l;
  for (const auto& e : L.events) {
    std::string& list = e.kind == "effort" ? joints_e : joints_l;
    if (list.find(e.joint) == std::string::npos) list += (list.empty() ? "" : ", ") + e.joint;
  }
  const std::string effort = L.saturated_ticks == 0 ? "no torque clamped"
                                                    : "torque clamped at " + std::to_string(L.saturated_ticks) + " ticks (peak " +
                                                          num(L.peak_effort_ratio) + "x effort; " + joints_e + ")";
  const std::string limit = L.past_limit_ticks == 0 ? "no joint past a limit"
                                                    : "past a position limit at " + std::to_string(L.past_limit_ticks) + " ticks (peak " +
                                                          num(L.peak_past_limit) + "; " + joints_l + ")";
  return effort + ", " + limit;
}

constexpr const char* kWithinLimits =
    "no commanded torque beyond its effort limit and no joint past a position limit, at any tick";

/// The run stayed inside its drives' efforts and its joints' ranges (stops and saturation are on
/// in every shipped scenario): one sample, residual = saturated + past-limit ticks, against 0.5.
void recordWithinLimits(ClaimCheck& k, const ScenarioRun& r, const std::string& run) {
  k.record(static_cast<double>(r.limits.saturated_ticks + r.limits.past_limit_ticks), 0.5, run + ": " + limitsText(r.limits));
}

ClaimResult finish(ClaimResult c, const std::string& evidence) {
  std::ostringstream table;
  for (const auto& k : c.checks) table << k.name << ": " << detail::ratioText(k) << " (" << k.evaluated << " samples)\n";
  table << "(worst residual / tolerance)\n";
  c.pass = c.allChecksPass();
  c.details = table.str();
  c.evidence = evidence + "; " + detail::worstSummary(c);
  return c;
}

}  // namespace

ClaimResult trackingClaim(const PaperImplementation& impl, const ClaimOptions& options) {
  ClaimResult c = headedClaim("tracking");
  c.command = "opspace simulate studies/scenarios/puma_track_circle.toml";
  c.checks = {{"run_completed", "the integrator reached the end of the run"},
              {"within_limits", kWithinLimits},
              {"position_error", "|x_d - x| of the point after t = 2 s against 1e-4 m"}};
  const RunPlace place(options.scenario_folder);
  const ScenarioRun r = runScenario("puma_track_circle", "tracking", {}, impl, place);
  recordCompleted(c.checks[0], r, "tracking");
  recordWithinLimits(c.checks[1], r, "tracking");
  double worst = 0;
  for (size_t i = 0; i < r.t.rows.size(); ++i)
    if (r.t.at(i, "t") >= 2.0) {
      const double e = std::hypot(r.t.at(i, "ctrl_e_x"), r.t.at(i, "ctrl_e_y"), r.t.at(i, "ctrl_e_z"));
      worst = std::max(worst, e);
      c.checks[2].record(e, 1e-4, at(r.t.at(i, "t")));
    }
  return finish(c, "largest position error after 2 s " + num(worst) + " m; " + limitsText(r.limits));
}

ClaimResult singularityClaim(const PaperImplementation& impl, const ClaimOptions& options) {
  ClaimResult c = headedClaim("singularity");
  c.command = "opspace simulate studies/scenarios/puma_elbow_stretch.toml";
  c.checks = {{"run_completed", "the integrator reached the end of the run"},
              {"elbow_crossed", "the elbow factor s at the end has the sign opposite to its start (residual 1 if not, against 0.5)"},
              {"torque_step", "the largest torque change between servo ticks against 1 N m"},
              {"perpendicular_error", "the error orthogonal to the singular direction against 1e-3 m"},
              {"within_limits", kWithinLimits}};
  const RunPlace place(options.scenario_folder);
  const ScenarioRun r = runScenario("puma_elbow_stretch", "singularity", {}, impl, place);
  recordCompleted(c.checks[0], r, "singularity");
  recordWithinLimits(c.checks[4], r, "singularity");
  double step = 0, perp = 0, s0 = 0, s1 = 0;
  if (!r.t.rows.empty()) {
    s0 = r.t.at(0, "ctrl_s");
    s1 = r.t.at(r.t.rows.size() - 1, "ctrl_s");
    c.checks[1].record(s0 * s1 < 0 ? 0.0 : 1.0, 0.5, "s " + num(s0) + " -> " + num(s1));
  }
  for (size_t i = 0; i < r.t.rows.size(); ++i) {
    const double t = r.t.at(i, "t");
    step = std::max(step, r.t.at(i, "ctrl_peak_torque_step"));
    perp = std::max(perp, r.t.at(i, "ctrl_e_perpendicular"));
    c.checks[2].record(r.t.at(i, "ctrl_peak_torque_step"), 1.0, at(t));
    c.checks[3].record(r.t.at(i, "ctrl_e_perpendicular"), 1e-3, at(t));
  }
  return finish(c, "elbow factor " + num(s0) + " -> " + num(s1) + ", largest torque step per tick " + num(step) +
                       " N m, error orthogonal to the singular direction " + num(perp) + " m; " + limitsText(r.limits));
}

ClaimResult dextrousClaim(const PaperImplementation& impl, const ClaimOptions& options) {
  ClaimResult c = headedClaim("dextrous");
  c.command = "opspace simulate studies/scenarios/planar_macro_mini_circle.toml [--k-dextrous 0 --k-limit 0]";
  c.checks = {{"runs_completed", "both runs reached their end"},
              {"task_undisturbed", "e_with(t) against 2 e_without(t) + 1e-4 m at every sample"},
              {"mini_deviation_falls", "mean deviation with coordination / mean without against 0.5"},
              {"deviation_at_end", "max |q_i - q*_i| / half-range at the end, with coordination, against 0.05"},
              {"within_limits", std::string("with coordination: ") + kWithinLimits + " (the uncoordinated run's events are reported, not judged)"}};
  const RunPlace place(options.scenario_folder);
  ScenarioOverrides o, without;
  if (!options.full) o.duration = 4.0;
  without = o;
  without.k_dextrous = 0.0;
  without.k_limit = 0.0;
  const ScenarioRun w = runScenario("planar_macro_mini_circle", "dextrous", o, impl, place);
  const ScenarioRun n = runScenario("planar_macro_mini_circle", "dextrous_uncoordinated", without, impl, place);
  c.checks[0].record(w.completed && n.completed ? 0.0 : 1.0, 0.5,
                     w.completed ? (n.completed ? "both" : "without: " + n.message) : "with: " + w.message);
  const size_t rows = std::min(w.t.rows.size(), n.t.rows.size());
  double ew = 0, en = 0, dw = 0, dn = 0;
  for (size_t i = 0; i < rows; ++i) {
    const double t = w.t.at(i, "t"), e_with = w.t.at(i, "ctrl_e_norm"), e_without = n.t.at(i, "ctrl_e_norm");
    ew = std::max(ew, e_with);
    en = std::max(en, e_without);
    c.checks[1].record(e_with, 2.0 * e_without + 1e-4, at(t));
    dw += w.t.at(i, "ctrl_mini_deviation");
    dn += n.t.at(i, "ctrl_mini_deviation");
  }
  if (rows > 0 && dn > 0) c.checks[2].record(dw / dn, 0.5, "mean " + num(dw / rows) + " against " + num(dn / rows));
  if (!w.t.rows.empty()) c.checks[3].record(w.t.at(w.t.rows.size() - 1, "ctrl_mini_deviation"), 0.05, "the end");
  recordWithinLimits(c.checks[4], w, "with coordination");
  return finish(c, "mean mini deviation " + num(rows ? dw / rows : 0) + " with coordination against " + num(rows ? dn / rows : 0) +
                       " without; largest task error " + num(ew) + " m with, " + num(en) + " m without; with: " + limitsText(w.limits) +
                       "; without: " + limitsText(n.limits));
}

ClaimResult augmentedClaim(const PaperImplementation& impl, const ClaimOptions& options) {
  ClaimResult c = headedClaim("augmented");
  c.command = "opspace simulate studies/scenarios/dual_planar_carry.toml";
  c.checks = {{"run_completed", "the integrator reached the end of the run"},
              {"tracking_error", "|e| of the object after t = 1 s against 1e-4"},
              {"weld_error", "the closed chain's position constraint error against 1e-8"},
              {"tension_error", "|measured - commanded tension| after t = 0.5 s against 0.01 N"},
              {"within_limits", kWithinLimits}};
  const RunPlace place(options.scenario_folder);
  ScenarioOverrides o;
  if (!options.full) o.duration = 1.5;
  const ScenarioRun r = runScenario("dual_planar_carry", "augmented", o, impl, place);
  recordCompleted(c.checks[0], r, "augmented");
  recordWithinLimits(c.checks[4], r, "augmented");
  double e = 0, weld = 0, tension = 0;
  for (size_t i = 0; i < r.t.rows.size(); ++i) {
    const double t = r.t.at(i, "t");
    weld = std::max(weld, r.t.at(i, "position_constraint_error"));
    c.checks[2].record(r.t.at(i, "position_constraint_error"), 1e-8, at(t));
    if (t >= 1.0) {
      e = std::max(e, r.t.at(i, "ctrl_e_norm"));
      c.checks[1].record(r.t.at(i, "ctrl_e_norm"), 1e-4, at(t));
    }
    if (t >= 0.5) {
      const double d = std::abs(r.t.at(i, "ctrl_tension_measured") - r.t.at(i, "ctrl_tension_command"));
      tension = std::max(tension, d);
      c.checks[3].record(d, 0.01, at(t));
    }
  }
  return finish(c, "tracking error after 1 s " + num(e) + ", weld error " + num(weld) + ", tension error " + num(tension) + " N; " +
                       limitsText(r.limits));
}

ClaimResult forceClaim(const PaperImplementation& impl, const ClaimOptions& options) {
  ClaimResult c = headedClaim("force");
  c.command = "opspace simulate studies/scenarios/panda_press_sweep.toml [--decoupling none]";
  c.checks = {{"runs_completed", "the sweep and the same press standing still (radius 0), each with and without decoupling, reached their end"},
              {"force_independent_of_motion", "|f_z(sweep) - f_z(still)|, both with decoupling, at every sample against 0.05 N"},
              {"motion_tracked", "|e| of the point in the motion directions after the ramp (t >= 0.5 s), with decoupling, against 2e-3 m"},
              {"decoupling_matters", "0.5 N / max |f_z(sweep) - f_z(still)|, both without decoupling, against 1: the sweep is fast "
                                     "enough that the motion moves the comparison controller's force by at least 0.5 N"},
              {"within_limits", std::string("the sweep with decoupling: ") + kWithinLimits}};
  const RunPlace place(options.scenario_folder);
  ScenarioOverrides o, none;
  if (!options.full) o.duration = 2.0;  // the force step at 1.5 s included
  none = o;
  none.decoupling = "none";
  const std::string file = "panda_press_sweep";
  const ScenarioRun sweep = runScenario(file, "force", o, impl, place);
  const auto standStill = [](Scenario& sc) { sc.osc->circle.radius = 0.0; };  // the same press, no sweep
  const ScenarioRun still = runScenario(file, "force_still", o, impl, place, standStill);
  const ScenarioRun undecoupled = runScenario(file, "force_undecoupled", none, impl, place);
  const ScenarioRun still_undecoupled =
      runScenario(file, "force_still_undecoupled", none, impl, place, standStill);
  std::string failed;
  for (const auto& [label, r] : {std::pair<const char*, const ScenarioRun*>{"sweep", &sweep}, {"still", &still},
                                 {"sweep without decoupling", &undecoupled}, {"still without decoupling", &still_undecoupled}})
    if (!r->completed) failed += (failed.empty() ? "" : "; ") + std::string(label) + ": " + r->message;
  c.checks[0].record(failed.empty() ? 0.0 : 1.0, 0.5, failed.empty() ? "all four" : failed);
  const size_t rows = std::min({sweep.t.rows.size(), still.t.rows.size(), undecoupled.t.rows.size(), still_undecoupled.t.rows.size()});
  double with = 0, without = 0, motion = 0;
  for (size_t i = 0; i < rows; ++i) {
    const double t = sweep.t.at(i, "t"), reference = still.t.at(i, "fz");
    const double d = std::abs(sweep.t.at(i, "fz") - reference);
    with = std::max(with, d);
    without = std::max(without, std::abs(undecoupled.t.at(i, "fz") - still_undecoupled.t.at(i, "fz")));
    c.checks[1].record(d, 0.05, at(t));
    if (t >= 0.5) {
      const double e = std::hypot(sweep.t.at(i, "ctrl_e_x"), sweep.t.at(i, "ctrl_e_y"));
      motion = std::max(motion, e);
      c.checks[2].record(e, 2e-3, at(t));
    }
  }
  if (rows > 0) c.checks[3].record(without > 0 ? 0.5 / without : std::numeric_limits<double>::infinity(), 1.0, "the whole sweep");
  recordWithinLimits(c.checks[4], sweep, "force");
  return finish(c, "normal force of the sweep against standing still: " + num(with) + " N with decoupling, " + num(without) +
                       " N without (each against its own still press); motion error " + num(motion) + " m; " + limitsText(sweep.limits));
}

const std::vector<double>& twoRateParameterRates() {
  static const std::vector<double> rates = {200.0, 100.0, 50.0, 20.0};
  return rates;
}

ClaimResult twoRateClaim(const PaperImplementation& impl, const ClaimOptions& options) {
  ClaimResult c = headedClaim("two_rate");
  c.command = "opspace simulate studies/scenarios/panda_track_circle.toml --parameter-rate R (R = 0, 1000, 200, 100, 50, 20)";
  c.checks = {{"runs_completed", "every run reached its end"},
              {"equal_rates_are_single_rate", "|e(parameters at 1 kHz, two-rate path) - e(single rate)| at every sample against 1e-9 m"},
              {"tracking_at_100_hz", "|e| of the point from t = 1 s (the ramp ends at 0.5 s; its transient is left out), parameters at "
                                     "100 Hz, against 1e-3 m"},
              {"staleness_first_order", "|s - 1| against 0.25, s the log-log slope of the excess error max|e(T_p)| - max|e(single)| "
                                        "against the parameter period T_p = 5, 10, 20, 50 ms"},
              {"within_limits", std::string("every run: ") + kWithinLimits}};
  const RunPlace place(options.scenario_folder);
  ScenarioOverrides o;
  if (!options.full) o.duration = 2.0;
  const std::string file = "panda_track_circle";
  auto run = [&](const std::string& name, double rate) {
    ScenarioOverrides r = o;
    r.parameter_rate = rate;
    return runScenario(file, name, r, impl, place);
  };
  auto error = [](const ScenarioRun& r, size_t i) { return std::hypot(r.t.at(i, "ctrl_e_x"), r.t.at(i, "ctrl_e_y"), r.t.at(i, "ctrl_e_z")); };
  auto worstAfterRamp = [&](const ScenarioRun& r) {
    double w = 0;
    for (size_t i = 0; i < r.t.rows.size(); ++i)
      if (r.t.at(i, "t") >= 1.0) w = std::max(w, error(r, i));
    return w;
  };
  std::vector<std::pair<std::string, ScenarioRun>> runs;
  runs.emplace_back("single rate", run("two_rate_single", 0.0));
  runs.emplace_back("1000 Hz", run("two_rate_1000", 1000.0));
  for (const double rate : twoRateParameterRates()) runs.emplace_back(num(rate) + " Hz", run("two_rate_" + num(rate), rate));
  std::string failed;
  LimitReport all;
  for (const auto& [label, r] : runs) {
    if (!r.completed) failed += (failed.empty() ? "" : "; ") + label + ": " + r.message;
    all.saturated_ticks += r.limits.saturated_ticks;
    all.past_limit_ticks += r.limits.past_limit_ticks;
    all.peak_effort_ratio = std::max(all.peak_effort_ratio, r.limits.peak_effort_ratio);
    all.peak_past_limit = std::max(all.peak_past_limit, r.limits.peak_past_limit);
    all.events.insert(all.events.end(), r.limits.events.begin(), r.limits.events.end());
  }
  c.checks[0].record(failed.empty() ? 0.0 : 1.0, 0.5, failed.empty() ? "all " + std::to_string(runs.size()) : failed);
  const ScenarioRun& single = runs[0].second;
  const ScenarioRun& equal = runs[1].second;
  for (size_t i = 0; i < std::min(single.t.rows.size(), equal.t.rows.size()); ++i) {
    const double d = std::hypot(single.t.at(i, "ctrl_e_x") - equal.t.at(i, "ctrl_e_x"), single.t.at(i, "ctrl_e_y") - equal.t.at(i, "ctrl_e_y"),
                                single.t.at(i, "ctrl_e_z") - equal.t.at(i, "ctrl_e_z"));
    c.checks[1].record(d, 1e-9, at(single.t.at(i, "t")));
  }
  const auto found100 = std::find_if(runs.begin(), runs.end(), [](const auto& r) { return r.first == num(100.0) + " Hz"; });
  if (found100 == runs.end()) {
    c.checks[2].record(1.0, 0.5, "no 100 Hz run");
  } else {
    const ScenarioRun& at100 = found100->second;
    for (size_t i = 0; i < at100.t.rows.size(); ++i)
      if (at100.t.at(i, "t") >= 1.0) c.checks[2].record(error(at100, i), 1e-3, at(at100.t.at(i, "t")));
  }
  // The excess error against the period, fitted in log-log (least squares).
  const double e0 = worstAfterRamp(single);
  std::string table = "single rate " + num(e0) + " m";
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int points = 0;
  bool positive = true;
  for (size_t k = 0; k < twoRateParameterRates().size(); ++k) {
    const double T = 1.0 / twoRateParameterRates()[k], e = worstAfterRamp(runs[2 + k].second), excess = e - e0;
    table += ", " + num(twoRateParameterRates()[k]) + " Hz " + num(e) + " m";
    if (!(excess > 0)) {
      positive = false;
      continue;
    }
    const double x = std::log(T), y = std::log(excess);
    sx += x, sy += y, sxx += x * x, sxy += x * y, ++points;
  }
  double slope = std::numeric_limits<double>::quiet_NaN();
  if (positive && points >= 2) slope = (points * sxy - sx * sy) / (points * sxx - sx * sx);
  c.checks[3].record(std::isfinite(slope) ? std::abs(slope - 1.0) : std::numeric_limits<double>::infinity(), 0.25,
                     "slope " + num(slope) + (positive ? "" : " (an excess error was not positive)"));
  for (const auto& [label, r] : runs) recordWithinLimits(c.checks[4], r, label);
  return finish(c, "worst position error from t = 1 s: " + table + "; excess error against the parameter period: log-log slope " + num(slope) +
                       "; " + limitsText(all));
}

}  // namespace opspace::studies::paper
