// `opspace simulate` as a process: the shipped scenarios run with every integrator and agree,
// the run folder holds a tidy CSV and a manifest, integration failures keep a partial
// trajectory marked incomplete, and every bad scenario names the file, the line and the key,
// exits with code 2 and writes nothing.

#include <opspace/control/motion_force.hpp>
#include <opspace/io/data_directory.hpp>
#include <opspace/studies/scenario_simulation.hpp>
#include <opspace/systems/shipped_robots.hpp>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <regex>
#include <sstream>
#include <vector>

#include "support/cli_runner.hpp"
#include "support/matrix_compare.hpp"

namespace opspace::test {
namespace {

namespace fs = std::filesystem;

std::string readText(const fs::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

class Simulate : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("opspace_simulate_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  /// The shipped scenario with `key = value` lines replaced (or added to their table).
  fs::path variant(const std::string& shipped, const std::map<std::string, std::string>& replace,
                   const std::string& name = "s.toml") {
    std::string text = readText(dataDirectory() / "studies" / "scenarios" / shipped);
    for (const auto& [key, value] : replace) {
      // `key` may carry a lookahead to pick one of several lines, e.g. type(?= = "cvode).
      const std::string bare = key.substr(0, key.find('('));
      const std::regex line("(^|\n)" + key + " = [^\n]*");
      text = std::regex_replace(text, line, "$1" + bare + " = " + value);
    }
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p;
  }
  CliResult simulate(const fs::path& scenario, const std::string& extra = "") {
    return runCli(OPSPACE_CLI, "simulate " + shellQuote(scenario.string()) + " --quiet --out " +
                                   shellQuote((dir_ / "run").string()) + " " + extra);
  }
  fs::path dir_;
};

TEST_F(Simulate, PumaJointPdRunsWithEveryIntegratorAndTheyAgree) {
  const fs::path sc = variant("puma_joint_pd.toml", {{"duration", "0.3"}, {"rtol", "1e-10"}, {"atol", "1e-12"}});
  std::map<std::string, std::vector<double>> finals;
  for (const char* integ : {"cvode-adams", "cvode-bdf", "arkode-erk", "ida", "simbody-rkm"}) {
    fs::remove_all(dir_ / "run");
    const CliResult r = simulate(sc, std::string("--integrator ") + integ);
    ASSERT_EQ(r.code, 0) << integ << ": " << r.err;
    const Csv csv = readCsv(dir_ / "run" / "trajectory.csv");
    ASSERT_EQ(csv.rows.size(), 31u) << integ;  // 0, 0.01, ..., 0.3
    EXPECT_NEAR(csv.rows.back()[0], 0.3, 1e-12);
    for (const char* col : {"q_joint1", "qdot_joint6", "tau_joint2", "x", "qw", "kinetic_energy", "potential_energy",
                            "position_constraint_error"})
      EXPECT_NO_THROW(csv.at(0, col)) << col;
    std::vector<double> q;
    for (int j = 1; j <= 6; ++j) q.push_back(csv.at(csv.rows.size() - 1, "q_joint" + std::to_string(j)));
    finals[integ] = q;
    const auto manifest = nlohmann::json::parse(readText(dir_ / "run" / "manifest.json"));
    EXPECT_EQ(manifest["complete"], true);
    EXPECT_EQ(manifest["integrator"]["type"], integ);
    EXPECT_EQ(manifest["seed"], 1);
    EXPECT_GT(manifest["statistics"]["rhs_evaluations"].get<long>(), 0);
    EXPECT_EQ(manifest["statistics"]["servo_ticks"], 300);
    for (const char* k : {"simbody", "sundials", "eigen", "urdfdom"}) EXPECT_TRUE(manifest["libraries"].contains(k)) << k;
    EXPECT_NE(manifest["scenario"]["text"].get<std::string>().find("[controller]"), std::string::npos);
  }
  // Same trajectory from five integrators (each ~1e-8 accurate at rtol 1e-10).
  for (const auto& [name, q] : finals)
    for (size_t j = 0; j < q.size(); ++j) EXPECT_NEAR(q[j], finals["simbody-rkm"][j], 1e-6) << name << " joint " << j + 1;
}

TEST_F(Simulate, DualArmScenarioHoldsItsConstraints) {
  const fs::path sc = variant("dual_arm_hold.toml", {{"duration", "0.2"}});
  const CliResult r = simulate(sc);
  ASSERT_EQ(r.code, 0) << r.err;
  const Csv csv = readCsv(dir_ / "run" / "trajectory.csv");
  double worst = 0;
  for (size_t i = 0; i < csv.rows.size(); ++i)
    worst = std::max({worst, csv.at(i, "position_constraint_error"), csv.at(i, "velocity_constraint_error")});
  EXPECT_LE(worst, 1e-9);
  EXPECT_EQ(nlohmann::json::parse(readText(dir_ / "run" / "manifest.json"))["system"]["loop_welds"], 2);
}

TEST_F(Simulate, ContactScenarioRecordsTheSensor) {
  const fs::path sc = variant("puma_press_plane.toml", {{"duration", "0.5"}});
  const CliResult r = simulate(sc);
  ASSERT_EQ(r.code, 0) << r.err;
  const Csv csv = readCsv(dir_ / "run" / "trajectory.csv");
  // At the end the tool rests on the table (z = 0.715 m, within the penetration) and pushes.
  const size_t last = csv.rows.size() - 1;
  EXPECT_NEAR(csv.at(last, "z"), 0.715, 2e-3);
  const double f = std::sqrt(std::pow(csv.at(last, "fx"), 2) + std::pow(csv.at(last, "fy"), 2) + std::pow(csv.at(last, "fz"), 2));
  EXPECT_GT(f, 0.5);
}

// Scenario (c) of issue #5 from the command line: the same posture task through the three
// null-space inverses; only Jbar keeps the end-effector where it was.
TEST_F(Simulate, PostureScenarioLeaksOnlyWithoutJbar) {
  const fs::path sc = variant("panda_posture_null_space.toml", {{"duration", "0.5"}});
  std::map<std::string, double> worst;
  for (const char* ns : {"dynamically-consistent", "pseudo-inverse", "damped-least-squares"}) {
    fs::remove_all(dir_ / "run");
    const CliResult r = simulate(sc, std::string("--null-space ") + ns);
    ASSERT_EQ(r.code, 0) << ns << ": " << r.err;
    const Csv csv = readCsv(dir_ / "run" / "trajectory.csv");
    double w = 0;
    for (size_t i = 0; i < csv.rows.size(); ++i)
      w = std::max(w, std::hypot(csv.at(i, "ctrl_e_x"), csv.at(i, "ctrl_e_y"), csv.at(i, "ctrl_e_z")));
    worst[ns] = w;
    // The manifest records the canonical form (damped-least-squares gets its default rho).
    EXPECT_EQ(nlohmann::json::parse(readText(dir_ / "run" / "manifest.json"))["controller"]["null_space"],
              NullSpaceInverse::parse(ns).describe());
  }
  EXPECT_LT(worst["dynamically-consistent"], 1e-5);
  EXPECT_GT(worst["pseudo-inverse"], 1e3 * worst["dynamically-consistent"]);
  EXPECT_GT(worst["damped-least-squares"], 1e3 * worst["dynamically-consistent"]);
  const CliResult bad = simulate(variant("puma_joint_pd.toml", {}, "pd.toml"), "--null-space pseudo-inverse");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--null-space: the scenario's controller is not operational-space"), std::string::npos);
}

TEST_F(Simulate, CircleTrackingSettlesToTheSamplingFloor) {
  const CliResult r = simulate(variant("puma_track_circle.toml", {{"duration", "2.0"}}));
  ASSERT_EQ(r.code, 0) << r.err;
  const Csv csv = readCsv(dir_ / "run" / "trajectory.csv");
  // After the start-up transient (zero initial speed against a moving reference, time
  // constant 1/20 s), the error is the 1 kHz hold's: micrometres on a 5 cm circle.
  double late = 0;
  for (size_t i = csv.rows.size() / 2; i < csv.rows.size(); ++i)
    late = std::max(late, std::hypot(csv.at(i, "ctrl_e_x"), csv.at(i, "ctrl_e_y"), csv.at(i, "ctrl_e_z")));
  EXPECT_LT(late, 5e-5);
}

// Scenario (b) of issue #5: force control along z on a compliant table while sliding. With
// the dynamic decoupling the force converges to its step and barely notices the sliding; the
// comparison controller (constant Lambda^, no mu^) lets the motion shake the force.
TEST_F(Simulate, PressAndSlideForceLoopIsDecoupledFromTheMotion) {
  const fs::path sc = variant("panda_press_slide.toml", {});
  std::map<std::string, std::pair<double, double>> ripple, mean_after;
  for (const char* d : {"full", "none"}) {
    fs::remove_all(dir_ / "run");
    const CliResult r = simulate(sc, std::string("--decoupling ") + d);
    ASSERT_EQ(r.code, 0) << d << ": " << r.err;
    const Csv csv = readCsv(dir_ / "run" / "trajectory.csv");
    auto window = [&](double t0, double t1) {
      double lo = 1e300, hi = -1e300, sum = 0;
      int n = 0;
      for (size_t i = 0; i < csv.rows.size(); ++i) {
        const double t = csv.at(i, "t");
        if (t < t0 || t > t1) continue;
        const double f = csv.at(i, "fz");  // the table's force on the tool, +z
        lo = std::min(lo, f);
        hi = std::max(hi, f);
        sum += f;
        ++n;
      }
      return std::pair{hi - lo, sum / n};
    };
    const auto before = window(1.0, 1.5), after = window(2.5, 3.0);
    ripple[d] = {before.first, after.first};
    mean_after[d] = {before.second, after.second};
  }
  // With the joint stops and a posture task holding the self-motion (issue #19), the force sits
  // on its targets (10 N, then 20 N) within 2 % with and without decoupling, and sliding moves
  // it by less than 2 N peak to peak. (Before #19 the Panda's self-motion drifted into joint
  // 2's unenforced limit during the slide; the 3x smaller ripple this test then showed for full
  // decoupling came from that drift: 3.7 N against 12 N. With the drift held, the two differ by
  // less than 0.1 N at this slow slide.)
  for (const char* d : {"full", "none"}) {
    EXPECT_NEAR(mean_after[d].first, 10.0, 0.2) << d;
    EXPECT_NEAR(mean_after[d].second, 20.0, 0.4) << d;
    EXPECT_LT(ripple[d].first, 2.0) << d;
    EXPECT_LT(ripple[d].second, 2.0) << d;
  }
  std::cout << "[ force ripple while sliding (N, peak to peak), 10 N / 20 N: full " << ripple["full"].first << " / "
            << ripple["full"].second << ", none " << ripple["none"].first << " / " << ripple["none"].second << " ]\n";
}

TEST_F(Simulate, IntegratorFailureKeepsThePartialTrajectoryMarkedIncomplete) {
  const fs::path sc = variant("puma_joint_pd.toml", {{"rtol", "1e-12\nmax_steps = 3"}});
  const CliResult r = simulate(sc);
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("CV_TOO_MUCH_WORK"), std::string::npos) << r.err;
  const auto manifest = nlohmann::json::parse(readText(dir_ / "run" / "manifest.json"));
  EXPECT_EQ(manifest["complete"], false);
  EXPECT_NE(manifest["failure"].get<std::string>().find("failed at t = "), std::string::npos);
  EXPECT_GE(readCsv(dir_ / "run" / "trajectory.csv").rows.size(), 1u);
}

struct BadScenario {
  const char* name;
  const char* shipped;
  std::map<std::string, std::string> replace;
  std::string message;  // must appear in stderr (after the file name and line)
};
void PrintTo(const BadScenario& b, std::ostream* os) { *os << b.name; }

class SimulateBad : public Simulate, public ::testing::WithParamInterface<BadScenario> {};

TEST_P(SimulateBad, NamesFileLineAndKeyAndWritesNothing) {
  const BadScenario& b = GetParam();
  const fs::path sc = variant(b.shipped, b.replace);
  const CliResult r = simulate(sc);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find(sc.string() + ":"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(b.message), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "run"));
  for (const auto& e : fs::directory_iterator(dir_))  // no staging folder left behind
    EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos) << e.path();
  EXPECT_EQ(r.err.find("nan"), std::string::npos);
}

INSTANTIATE_TEST_SUITE_P(
    All, SimulateBad,
    ::testing::Values(
        BadScenario{"KpWrongLength", "puma_joint_pd.toml", {{"kp", "[1, 2, 3]"}},
                    ":17: [controller] kp: has 3 values; expected 1 or 6"},
        BadScenario{"Q0WrongLength", "puma_joint_pd.toml", {{"q0", "[0, 0]"}}, ":11: [robot] q0: has 2 values"},
        BadScenario{"UnknownKey", "puma_joint_pd.toml", {{"servo_rate", "1000.0\nservo_rat = 3"}},
                    "[controller] servo_rat: unknown key"},
        BadScenario{"BadIntegrator", "puma_joint_pd.toml", {{"type(?= = \"cvode)", "\"rk4\""}},
                    "[integrator] type: unknown integrator 'rk4'"},
        BadScenario{"NegativeTolerance", "puma_joint_pd.toml", {{"rtol", "-1e-8"}}, "[integrator] rtol: must be positive"},
        BadScenario{"NotANumber", "puma_joint_pd.toml", {{"duration", "\"long\""}}, "[run] duration: expected a number"},
        BadScenario{"TomlSyntax", "puma_joint_pd.toml", {{"duration", "2.0 2.0"}}, "TOML syntax"},
        BadScenario{"UnknownRobot", "puma_joint_pd.toml", {{"name", "\"r2d2\""}}, "[robot] name:"},
        BadScenario{"UnknownRecordLink", "puma_joint_pd.toml", {{"record_link", "\"hand\""}},
                    "[run] record_link: unknown link 'hand'"},
        BadScenario{"UnknownContactLink", "puma_press_plane.toml", {{"link", "\"hand\""}}, "unknown link 'hand'"},
        BadScenario{"NonFiniteQ0", "puma_joint_pd.toml", {{"q0", "[nan, 0, 0, 0, 0, 0]"}}, "[robot] q0: entry 1 is not finite"},
        BadScenario{"BadShape", "puma_press_plane.toml", {{"shape", "\"cube\""}}, "shape: expected \"plane\" or \"sphere\""},
        BadScenario{"SphereWithoutRadius", "puma_press_plane.toml", {{"shape", "\"sphere\""}}, "radius: required"},
        BadScenario{"NegativeOscGain", "puma_track_circle.toml", {{"kv", "-1.0"}}, "[controller] kv: must be >= 0"},
        BadScenario{"BadNullSpace", "panda_posture_null_space.toml", {{"null_space", "\"transpose\""}},
                    "[controller] null_space: unknown null-space inverse 'transpose'"},
        BadScenario{"BadForceAxes", "puma_track_circle.toml", {{"kv", "40.0\nforce_axes = \"fq\""}},
                    "[controller] force_axes: force axes: unknown axis 'fq'"},
        BadScenario{"PayloadMassWithoutLink", "puma_track_circle.toml", {{"kv", "40.0\nestimate_payload_mass = 1.0"}},
                    "[controller] estimate_payload_mass: needs estimate_payload_link"},
        BadScenario{"UnknownPayloadLink", "puma_track_circle.toml", {{"kv", "40.0\nestimate_payload_link = \"hand\"\nestimate_payload_mass = 1.0"}},
                    "inertial edit: link 'hand' does not exist (links: "},
        BadScenario{"IntegerBeyond2To53", "puma_joint_pd.toml", {{"duration", "9007199254740993"}},
                    "[run] duration: integer 9007199254740993 is beyond 2^53"},
        BadScenario{"NanContactPoint", "puma_press_plane.toml", {{"points", "[[nan, 0.0, 0.1]]"}},
                    "points: coordinates must be finite"},
        BadScenario{"HugeMaxSteps", "puma_joint_pd.toml", {{"rtol", "1e-8\nmax_steps = 1e300"}},
                    "max_steps: expected a whole number in [1, 1e12]"},
        BadScenario{"FractionalMaxSteps", "puma_joint_pd.toml", {{"rtol", "1e-8\nmax_steps = 0.5"}},
                    "max_steps: expected a whole number in [1, 1e12], got 0.5"},
        BadScenario{"HugeDuration", "puma_joint_pd.toml", {{"duration", "1e300"}},
                    "servo ticks (duration 1e+300 s x 1e+03 Hz), more than --max-servo-ticks = 1e+08"},
        BadScenario{"HugeServoRate", "puma_joint_pd.toml", {{"servo_rate", "1e12"}},
                    "the run needs 2e+12 servo ticks (duration 2 s x 1e+12 Hz), more than --max-servo-ticks = 1e+08"},
        BadScenario{"HugeOutputRate", "puma_joint_pd.toml", {{"output_rate", "1e9"}},
                    "trajectory.csv would have 2e+09 rows (duration 2 s x output_rate 1e+09 Hz), more than --max-output-rows = 1e+07"},
        BadScenario{"HugeOutput", "puma_joint_pd.toml", {{"output_rate", "4.9e6"}},
                    "trajectory.csv would be about"},
        BadScenario{"OscUnknownTip", "puma_track_circle.toml", {{"tip", "\"hand\""}}, "[controller] tip: unknown link 'hand'"},
        BadScenario{"BadSingularityStrategy", "puma_wrist_line.toml", {{"strategy", "\"magic\""}},
                    "[controller] strategy: unknown singularity strategy 'magic'"},
        BadScenario{"UnknownSingularityFactor", "puma_wrist_line.toml", {{"factor", "\"knee\""}},
                    "has no singularity factor 'knee' (it has elbow, shoulder, wrist, sigma_min)"},
        BadScenario{"FactorTaskMismatch", "puma_wrist_line.toml", {{"task", "\"position\""}},
                    "do not describe this operational point's task"},
        BadScenario{"BadRateSign", "puma_wrist_line.toml", {{"command", "\"cross\"\nrate_sign = 2"}},
                    "[controller] rate_sign: expected -1, 0 or 1"},
        BadScenario{"LineEndWrongLength", "puma_wrist_line.toml", {{"end_q", "[0, 0]"}},
                    "[controller] line.end_q: has 2 values"},
        BadScenario{"NegativeEta", "puma_elbow_stretch.toml", {{"eta", "-0.05"}}, "[controller] eta: must be positive"},
        BadScenario{"UnknownMacroMini", "planar_macro_mini_circle.toml", {{"system", "\"r2d2\""}},
                    "[robot] system: 'r2d2' is not a shipped macro/mini system"},
        BadScenario{"DextrousOnAnArm", "puma_track_circle.toml", {{"type(?= = \"operational)", "\"dextrous\""}},
                    "[controller] type: \"dextrous\" needs [robot] type = \"macro-mini\""},
        BadScenario{"NegativeDextrousGain", "planar_macro_mini_circle.toml", {{"k_dextrous", "-1.0"}},
                    "[controller] k_dextrous: must be >= 0"},
        BadScenario{"MacroMiniQ0WrongLength", "planar_macro_mini_circle.toml", {{"q0", "[0, 0]"}},
                    "[robot] q0: has 2 values"},
        BadScenario{"UnknownCoordination", "planar_macro_mini_circle.toml", {{"coordination", "\"sideways\""}},
                    "[controller] coordination: expected \"potential\" or \"decoupled\", got \"sideways\""},
        BadScenario{"DextrousTargetWrongLength", "planar_macro_mini_circle.toml", {{"target", "[0.0, 1.0]"}},
                    "[controller] dextrous coordination: target has 2 values for 3 mini coordinates"},
        BadScenario{"NegativeRamp", "planar_macro_mini_circle.toml", {{"ramp", "-1.0"}},
                    "[controller.trajectory] ramp: must be >= 0"},
        BadScenario{"JointStopsNotABoolean", "planar_macro_mini_circle.toml", {{"output_rate", "200.0\njoint_stops = 3"}},
                    "[run] joint_stops: expected true or false"},
        BadScenario{"EffortLimitsNotABoolean", "puma_track_circle.toml", {{"duration", "4.0\neffort_limits = \"yes\""}},
                    "[run] effort_limits: expected true or false"},
        BadScenario{"NegativeStopFrequency", "planar_macro_mini_circle.toml", {{"output_rate", "200.0\nstop_frequency = -5.0"}},
                    "[run] stop_frequency: must be positive"},
        BadScenario{"HugeStopFrequency", "planar_macro_mini_circle.toml", {{"output_rate", "200.0\nstop_frequency = 1e300"}},
                    "[run] stop_frequency: must be <= 1e6 rad/s"},
        BadScenario{"UnknownMultiArm", "dual_planar_carry.toml", {{"system", "\"four_arms\""}},
                    "[robot] system: 'four_arms' is not a shipped multi-arm system"},
        BadScenario{"AugmentedOnAnArm", "puma_track_circle.toml", {{"type(?= = \"operational)", "\"augmented-object\""}},
                    "[controller] type: \"augmented-object\" needs [robot] type = \"multi-arm\""},
        BadScenario{"BadForceSplit", "dual_planar_carry.toml", {{"split", "\"half\""}},
                    "[controller] split: unknown force split 'half'"},
        BadScenario{"NegativeTensionGain", "dual_planar_carry.toml", {{"squeeze", "10.0\ntension_ki = -5.0"}},
                    "[controller] tension_ki: must be >= 0"},
        BadScenario{"ZeroEstimateMassScale", "dual_planar_carry.toml", {{"squeeze", "10.0\nestimate_mass_scale = 0.0"}},
                    "[controller] estimate_mass_scale: must be positive"}),
    [](const auto& p) { return std::string(p.param.name); });

// The work bounds are stated in the message with the flag that raises them, and the flag does:
// 0.05 s at an output rate of 10 kHz is 501 rows, refused under --max-output-rows 100 and
// written under 1000. Before, `output_rate = 1e9` started writing a ~25 GB file and
// `servo_rate = 1e12` ran for ever.
TEST_F(Simulate, WorkBoundsAreRaisedByTheirFlags) {
  const fs::path sc = variant("puma_joint_pd.toml", {{"duration", "0.05"}, {"output_rate", "1e4"}});
  const std::string base = "simulate " + shellQuote(sc.string()) + " --quiet --out " + shellQuote((dir_ / "run").string());
  const CliResult refused = runCli(OPSPACE_CLI, base + " --max-output-rows 100");
  EXPECT_EQ(refused.code, 2) << refused.err;
  EXPECT_NE(refused.err.find("would have 501 rows"), std::string::npos) << refused.err;
  EXPECT_NE(refused.err.find("give --max-output-rows"), std::string::npos) << refused.err;
  EXPECT_FALSE(fs::exists(dir_ / "run"));
  const CliResult ticks = runCli(OPSPACE_CLI, base + " --max-servo-ticks 49");
  EXPECT_EQ(ticks.code, 2) << ticks.err;
  EXPECT_NE(ticks.err.find("needs 50 servo ticks"), std::string::npos) << ticks.err;
  const CliResult bytes = runCli(OPSPACE_CLI, base + " --max-output-bytes 1000");
  EXPECT_EQ(bytes.code, 2) << bytes.err;
  EXPECT_NE(bytes.err.find("more than --max-output-bytes = 1e+03"), std::string::npos) << bytes.err;
  EXPECT_FALSE(fs::exists(dir_ / "run"));
  const CliResult raised = runCli(OPSPACE_CLI, base + " --max-output-rows 1000 --max-servo-ticks 50");
  ASSERT_EQ(raised.code, 0) << raised.err;
  EXPECT_EQ(readCsv(dir_ / "run" / "trajectory.csv").rows.size(), 501u);
  const CliResult bad = runCli(OPSPACE_CLI, base + "2 --max-output-rows 0");
  EXPECT_EQ(bad.code, 2) << bad.err;
  EXPECT_NE(bad.err.find("--max-output-rows must be a number in [1, 1e15], got 0"), std::string::npos) << bad.err;
  // Counts are compared in double and kept in 64-bit integers: a bound beyond 1e15 is refused, not trusted.
  const CliResult huge = runCli(OPSPACE_CLI, base + "2 --max-servo-ticks 1e16");
  EXPECT_EQ(huge.code, 2) << huge.err;
  EXPECT_NE(huge.err.find("--max-servo-ticks must be a number in [1, 1e15], got 1e+16"), std::string::npos) << huge.err;
  EXPECT_FALSE(fs::exists(dir_ / "run2"));
}

TEST_F(Simulate, StrategyOverrideIsCheckedAndApplied) {
  const fs::path wrist = variant("puma_wrist_line.toml", {{"duration(?= = 2)", "0.05"}}, "wrist.toml");
  const CliResult bogus = runCli(OPSPACE_CLI, "simulate " + shellQuote(wrist.string()) + " --quiet --strategy bogus --out " +
                                                  shellQuote((dir_ / "run").string()));
  EXPECT_EQ(bogus.code, 2);
  EXPECT_NE(bogus.err.find("--strategy: unknown singularity strategy 'bogus'"), std::string::npos) << bogus.err;
  const fs::path pd = variant("puma_joint_pd.toml", {{"duration", "0.01"}});
  const CliResult wrong = runCli(OPSPACE_CLI, "simulate " + shellQuote(pd.string()) + " --quiet --strategy dls --out " +
                                                  shellQuote((dir_ / "run").string()));
  EXPECT_EQ(wrong.code, 2);
  EXPECT_NE(wrong.err.find("--strategy: the scenario's controller is not singularity"), std::string::npos) << wrong.err;
  EXPECT_FALSE(fs::exists(dir_ / "run"));
  const CliResult ok = runCli(OPSPACE_CLI, "simulate " + shellQuote(wrist.string()) + " --quiet --strategy dls --out " +
                                               shellQuote((dir_ / "run").string()));
  ASSERT_EQ(ok.code, 0) << ok.err;
  const std::string manifest = readText(dir_ / "run" / "manifest.json");
  EXPECT_NE(manifest.find("\"strategy\": \"dls\""), std::string::npos);
  EXPECT_NE(manifest.find("\"neighbourhood_events\""), std::string::npos);
}

TEST_F(Simulate, MacroMiniScenarioRunsWithAndWithoutCoordination) {
  const fs::path sc = variant("planar_macro_mini_circle.toml", {{"duration(?= = 8)", "0.5"}}, "mm.toml");
  for (const char* k : {"", "--k-dextrous 0"}) {
    fs::remove_all(dir_ / "run");
    const CliResult r = simulate(sc, k);
    ASSERT_EQ(r.code, 0) << r.err;
    const Csv c = readCsv(dir_ / "run" / "trajectory.csv");
    ASSERT_GT(c.rows.size(), 50u);
    EXPECT_NE(std::find(c.header.begin(), c.header.end(), "ctrl_mini_deviation"), c.header.end());
    const std::string manifest = readText(dir_ / "run" / "manifest.json");
    EXPECT_NE(manifest.find(std::string("\"k_dextrous\": ") + (*k ? "0.0" : "12.5")), std::string::npos) << manifest;
    EXPECT_NE(manifest.find("\"coordination\": \"decoupled\""), std::string::npos) << manifest;
    EXPECT_NE(manifest.find("\"joint_stops\": true"), std::string::npos) << manifest;
    EXPECT_NE(manifest.find("\"effort_limits\": true"), std::string::npos) << manifest;
    EXPECT_NE(manifest.find("\"saturated_ticks\""), std::string::npos) << manifest;
    EXPECT_NE(manifest.find("\"mini_coordinates\""), std::string::npos);
  }
  const CliResult bad = simulate(sc, "--k-dextrous -2");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--k-dextrous must be finite and >= 0"), std::string::npos) << bad.err;
}

TEST_F(Simulate, DualArmCarryRunsOnTheRealClosedChain) {
  const fs::path sc = variant("dual_planar_carry.toml", {{"duration(?= = 3)", "0.5"}}, "carry.toml");
  const CliResult r = simulate(sc);
  ASSERT_EQ(r.code, 0) << r.err;
  const Csv c = readCsv(dir_ / "run" / "trajectory.csv");
  ASSERT_GT(c.rows.size(), 40u);
  double worst_constraint = 0;
  for (size_t i = 0; i < c.rows.size(); ++i) worst_constraint = std::max(worst_constraint, c.at(i, "position_constraint_error"));
  EXPECT_LT(worst_constraint, 1e-8);
  EXPECT_LT(c.at(c.rows.size() - 1, "ctrl_e_norm"), 1e-3);
  const std::string manifest = readText(dir_ / "run" / "manifest.json");
  EXPECT_NE(manifest.find("\"loop_welds\": 2"), std::string::npos) << manifest;
  EXPECT_NE(manifest.find("\"split\": \"minimum-effort\""), std::string::npos);
  // The shipped planar systems move in a vertical plane: the scenario gets their gravity.
  EXPECT_NE(manifest.find("\"gravity\": [\n      0.0,\n      -9.81,\n      0.0\n    ]"), std::string::npos) << manifest;
}

// The internal-force regulation through the CLI: a 30 % heavy estimate on the three-arm carry,
// with the tension integral off and on; the transmitted tension (ctrl_tension_measured) is
// regulated to the 10 N squeeze only with it on. Bad overrides are refused.
TEST_F(Simulate, TensionRegulationOverridesAreCheckedAndApplied) {
  const fs::path sc = variant("three_planar_carry.toml", {{"duration(?= = 3)", "0.6"}}, "three.toml");
  double worst[2] = {0, 0};
  for (int on = 0; on < 2; ++on) {
    fs::remove_all(dir_ / "run");
    const CliResult r = simulate(sc, std::string("--estimate-mass-scale 1.3 --tension-ki ") + (on ? "50" : "0"));
    ASSERT_EQ(r.code, 0) << r.err;
    const Csv c = readCsv(dir_ / "run" / "trajectory.csv");
    for (size_t i = 0; i < c.rows.size(); ++i)
      if (c.at(i, "t") >= 0.4) worst[on] = std::max(worst[on], std::abs(c.at(i, "ctrl_tension_measured") - 10.0));
    const std::string manifest = readText(dir_ / "run" / "manifest.json");
    EXPECT_NE(manifest.find("\"estimate_mass_scale\": 1.3"), std::string::npos) << manifest;
  }
  EXPECT_GT(worst[0], 0.3);
  EXPECT_LT(worst[1], 0.1 * worst[0]);
  for (const auto& [flag, message] : {std::pair{"--tension-ki -1", "--tension-ki must be finite and >= 0"},
                                      std::pair{"--split half", "--split: unknown force split 'half'"},
                                      std::pair{"--estimate-mass-scale -2", "--estimate-mass-scale must be positive"}}) {
    fs::remove_all(dir_ / "run");
    const CliResult bad = simulate(sc, flag);
    EXPECT_EQ(bad.code, 2) << flag;
    EXPECT_NE(bad.err.find(message), std::string::npos) << bad.err;
    EXPECT_FALSE(fs::exists(dir_ / "run")) << flag;
  }
  const fs::path pd = variant("puma_joint_pd.toml", {{"duration", "0.01"}});
  const CliResult wrong = simulate(pd, "--tension-ki 5");
  EXPECT_EQ(wrong.code, 2);
  EXPECT_NE(wrong.err.find("--tension-ki: the scenario's controller is not augmented-object"), std::string::npos) << wrong.err;
}

// The two-rate servo's settings: --parameter-rate and --velocity-terms reach the controller and
// the manifest; bad values and a controller without them are bad input, with nothing written.
TEST_F(Simulate, TwoRateSettingsReachTheManifestAndBadValuesAreRejected) {
  const fs::path sc = variant("panda_track_circle.toml", {{"duration", "0.05"}});
  for (const auto& [extra, rate, terms] : {std::tuple{"", "100.0", "factored"}, std::tuple{"--parameter-rate 50 --velocity-terms held", "50.0", "held"},
                                           std::tuple{"--parameter-rate 0", "0.0", "single rate"}}) {
    fs::remove_all(dir_ / "run");
    const CliResult r = simulate(sc, extra);
    ASSERT_EQ(r.code, 0) << extra << r.err;
    const nlohmann::json m = nlohmann::json::parse(readText(dir_ / "run" / "manifest.json"));
    EXPECT_EQ(m["controller"]["parameter_rate_hz"].dump(), rate) << extra;
    EXPECT_EQ(m["controller"]["velocity_terms"], terms) << extra;
  }
  for (const auto& [extra, message] : {std::pair{"--parameter-rate -1", "--parameter-rate must be finite and >= 0"},
                                       std::pair{"--velocity-terms sometimes", "--velocity-terms: expected factored or held, got 'sometimes'"}}) {
    fs::remove_all(dir_ / "run");
    const CliResult bad = simulate(sc, extra);
    EXPECT_EQ(bad.code, 2) << extra;
    EXPECT_NE(bad.err.find(message), std::string::npos) << bad.err;
    EXPECT_FALSE(fs::exists(dir_ / "run")) << extra;
  }
  const CliResult not_osc = simulate(variant("puma_joint_pd.toml", {{"duration", "0.01"}}), "--velocity-terms held");
  EXPECT_EQ(not_osc.code, 2);
  EXPECT_NE(not_osc.err.find("--velocity-terms: the scenario's controller is not operational-space"), std::string::npos) << not_osc.err;
  const CliResult no_layer = simulate(variant("planar_macro_mini_circle.toml", {{"duration", "0.01"}}), "--parameter-rate 100");
  EXPECT_EQ(no_layer.code, 2);
  EXPECT_NE(no_layer.err.find("--parameter-rate: the scenario's controller (dextrous) has no parameter layer"), std::string::npos)
      << no_layer.err;
  EXPECT_FALSE(fs::exists(dir_ / "run"));
  // Held and factored velocity terms are different controllers: at 20 Hz over 1 s of the circle
  // their trajectories part (the factored mu follows qdot between updates).
  const fs::path longer = variant("panda_track_circle.toml", {{"duration", "1.0"}}, "longer.toml");
  std::vector<double> joint2[2];
  for (int held = 0; held < 2; ++held) {
    fs::remove_all(dir_ / "run");
    const CliResult r = simulate(longer, std::string("--parameter-rate 20 --velocity-terms ") + (held ? "held" : "factored"));
    ASSERT_EQ(r.code, 0) << r.err;
    const Csv c = readCsv(dir_ / "run" / "trajectory.csv");
    for (size_t i = 0; i < c.rows.size(); ++i) joint2[held].push_back(c.at(i, "q_panda_joint2"));
  }
  ASSERT_EQ(joint2[0].size(), joint2[1].size());
  double apart = 0;
  for (size_t i = 0; i < joint2[0].size(); ++i) apart = std::max(apart, std::abs(joint2[0][i] - joint2[1][i]));
  EXPECT_GT(apart, 1e-7) << "held and factored mu gave the same run";
  fs::remove_all(dir_ / "run");
  const CliResult bad_key = simulate(variant("panda_track_circle.toml", {{"velocity_terms", "\"bogus\""}}, "bogus.toml"));
  EXPECT_EQ(bad_key.code, 2);
  EXPECT_NE(bad_key.err.find("velocity_terms"), std::string::npos) << bad_key.err;
  EXPECT_NE(bad_key.err.find("expected \"factored\" or \"held\", got \"bogus\""), std::string::npos) << bad_key.err;
  EXPECT_NE(bad_key.err.find("bogus.toml"), std::string::npos) << bad_key.err;
  EXPECT_FALSE(fs::exists(dir_ / "run"));
}

TEST_F(Simulate, MissingFileAndExistingOutputAreRejected) {
  const CliResult missing = runCli(OPSPACE_CLI, "simulate " + shellQuote((dir_ / "nope.toml").string()) + " --quiet");
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("does not exist"), std::string::npos) << missing.err;
  const fs::path sc = variant("puma_joint_pd.toml", {{"duration", "0.01"}});
  fs::create_directories(dir_ / "run");
  const CliResult exists = simulate(sc);
  EXPECT_EQ(exists.code, 2);
  EXPECT_NE(exists.err.find("already exists"), std::string::npos) << exists.err;
}

// The library route (opspace/studies/scenario_simulation.hpp) is what the command runs: a
// scenario assembled and run from code writes the same trajectory, byte for byte, as
// `opspace simulate` with the same override; the overrides are checked the same way.
TEST_F(Simulate, ScenarioRunFromCodeIsWhatTheCommandRuns) {
  const fs::path file = dataDirectory() / "studies" / "scenarios" / "puma_track_circle.toml";
  studies::Scenario sc = studies::loadScenario(file.string());
  studies::ScenarioOverrides o;
  o.duration = 0.05;
  studies::applyOverrides(sc, o);
  EXPECT_EQ(sc.duration, 0.05);
  studies::ScenarioSimulation sim(sc);
  ASSERT_NE(sim.controller(), nullptr);
  ASSERT_TRUE(sc.q0.has_value());
  EXPECT_EQ(sim.q0(), *sc.q0);
  EXPECT_EQ(sim.model().nq(), 6);
  studies::ScenarioRunOptions ro;
  ro.out = dir_ / "lib";
  ro.quiet = true;
  const studies::ScenarioRunResult res = sim.run(ro);
  EXPECT_TRUE(res.simulation.completed);
  EXPECT_EQ(res.rows, std::lround(0.05 * sc.output_rate) + 1);  // t = 0, 1/rate, ..., 0.05
  EXPECT_THROW(sim.run(ro), BadInput);  // one run per assembly

  const CliResult cli = simulate(file, "--duration 0.05");
  ASSERT_EQ(cli.code, 0) << cli.err;
  EXPECT_EQ(readText(dir_ / "lib" / "trajectory.csv"), readText(dir_ / "run" / "trajectory.csv"));

  // Overrides: a bad value and one the controller does not have are BadInput, as the CLI's exit 2.
  studies::Scenario pd = studies::loadScenario((dataDirectory() / "studies" / "scenarios" / "puma_joint_pd.toml").string());
  studies::ScenarioOverrides bad_duration;
  bad_duration.duration = 0.0;
  EXPECT_THROW(studies::applyOverrides(pd, bad_duration), BadInput);
  studies::ScenarioOverrides not_osc;
  not_osc.null_space = "pseudo-inverse";
  try {
    studies::applyOverrides(pd, not_osc);
    ADD_FAILURE() << "--null-space on a joint-pd scenario was accepted";
  } catch (const BadInput& e) {
    EXPECT_NE(std::string(e.what()).find("--null-space: the scenario's controller is not operational-space"),
              std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace opspace::test
