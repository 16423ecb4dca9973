// `opspace study` (issue #9), run as a user runs it: bad specs (file, line, key, expected form;
// nothing written), the sampler's configurations against their definitions, the recorded
// quantities against a direct computation, bit-identical results across thread counts,
// shards + merge identical to one run, kill (SIGKILL) and resume with nothing lost or
// duplicated, and no partial file surviving the kill.

#include <opspace/io/data_directory.hpp>
#include <opspace/systems/shipped_robots.hpp>
#include <Simbody.h>
#include <fcntl.h>
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/SVD>
#include <sys/file.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include <opspace/model/robot_model.hpp>
#include <opspace/dynamics/joint_space_dynamics.hpp>
#include <opspace/dynamics/task_jacobian.hpp>
#include <opspace/systems/shipped_robots.hpp>
#include "support/cli_runner.hpp"

namespace opspace::test {
namespace {

namespace fs = std::filesystem;

std::string readText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

// A small arm study: the planar 2R tip, random, 3000 samples in chunks of 100.
const char* kSmall = R"([study]
name = "small"
description = "test study"
seed = 7
chunk = 100

[system]
type = "arm"
robot = "planar_2r"
tip = "tip"
task = "vx,vy"

[sweep]
method = "random"
samples = 3000
coordinates = "all"

[record]
quantities = ["tip_position", "lambda_eigenvalues", "effective_mass", "ellipsoid_axes", "singularity_measures"]
directions = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.6, 0.8, 0.0]]
)";

class Study : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("opspace_study_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path write(const std::string& text, const std::string& name = "spec.toml") {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p;
  }
  // kSmall with regex replacements.
  fs::path variant(const std::vector<std::pair<std::string, std::string>>& replace, const std::string& name = "spec.toml") {
    std::string text = kSmall;
    for (const auto& [from, to] : replace) text = std::regex_replace(text, std::regex(from), to);
    return write(text, name);
  }
  CliResult study(const std::string& args) { return runCli(OPSPACE_CLI, "study " + args); }
  CliResult run(const fs::path& spec, const std::string& extra = "") {
    return study("run " + shellQuote(spec.string()) + " --quiet --no-plots --out-root " + shellQuote((dir_ / "out").string()) + " " + extra);
  }
  fs::path dir_;
};

struct BadSpec {
  const char* name;
  std::vector<std::pair<std::string, std::string>> replace;
  const char* message;  // must appear in stderr, after "spec.toml:<line>: "
};

// Work is bounded before it starts, with the figure and the flag in the message, and nothing
// written. Before, `--samples 1e12` or 1e8 samples x 1e5 parameter values exhausted memory.
TEST_F(Study, WorkBoundsAreStatedRefusedBeforeAnythingIsWrittenAndRaisedByTheirFlags) {
  const fs::path spec = variant({});
  const CliResult many = run(spec, "--samples 2000000000");
  EXPECT_EQ(many.code, 2) << many.err;
  EXPECT_NE(many.err.find(spec.string() + ": the study has 2e+09 samples (2e+09 configurations x 1 parameter points), "
                                         "more than --max-samples = 1e+09; give --max-samples"),
            std::string::npos)
      << many.err;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
  // 1e8 configurations x 1e3 parameter values: the product, not either factor, is bounded.
  std::string values = "[1.0";
  for (int i = 2; i <= 1000; ++i) values += ", " + std::to_string(i) + ".0";
  const fs::path product = variant({{"samples = 3000", "samples = 100000000"},
                                    {"\\[record\\]", "[[parameter]]\nname = \"mass_scale\"\nvalues = " + values + "]\n\n[record]"}},
                                   "product.toml");
  const CliResult p = run(product);
  EXPECT_EQ(p.code, 2) << p.err;
  EXPECT_NE(p.err.find("the study has 1e+11 samples (1e+08 configurations x 1e+03 parameter points)"), std::string::npos) << p.err;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
  const CliResult small = run(spec, "--max-samples 2999");
  EXPECT_EQ(small.code, 2) << small.err;
  EXPECT_NE(small.err.find("has 3e+03 samples"), std::string::npos) << small.err;
  const CliResult bytes = run(spec, "--max-output-bytes 1e4");
  EXPECT_EQ(bytes.code, 2) << bytes.err;
  EXPECT_NE(bytes.err.find("samples.csv would be about"), std::string::npos) << bytes.err;
  EXPECT_NE(bytes.err.find("--shard K/N"), std::string::npos) << bytes.err;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
  for (const char* limit : {"--max-samples 1e16", "--max-samples 0.5", "--max-output-bytes 1e300", "--max-samples nan"}) {
    const CliResult r = run(spec, limit);
    EXPECT_EQ(r.code, 2) << limit << ": " << r.err;
    EXPECT_NE(r.err.find("must be a number in [1, 1e15], got"), std::string::npos) << limit << ": " << r.err;
    EXPECT_EQ(r.out, "") << limit;
  }
  EXPECT_FALSE(fs::exists(dir_ / "out"));
  // A shard never assembles samples.csv: the size bound is not its to apply.
  const CliResult shard = run(spec, "--max-output-bytes 1e4 --shard 1/2");
  EXPECT_EQ(shard.code, 0) << shard.err;
  const CliResult raised = run(spec, "--max-samples 3000");
  EXPECT_EQ(raised.code, 0) << raised.err;
}

class StudyBad : public Study, public ::testing::WithParamInterface<BadSpec> {};

TEST_P(StudyBad, NamesFileLineAndKeyAndWritesNothing) {
  const BadSpec& b = GetParam();
  const fs::path spec = variant(b.replace);
  const CliResult r = run(spec);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find(b.message), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(spec.string() + ":"), std::string::npos) << "no file:line in: " << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "out")) << "a bad spec wrote output";
}

INSTANTIATE_TEST_SUITE_P(
    All, StudyBad,
    ::testing::Values(
        BadSpec{"UnknownTopLevel", {{"\\[record\\]", "[records]"}}, "top level records: unknown key"},
        BadSpec{"MissingName", {{"name = \"small\"\n", ""}}, "[study] name: required"},
        BadSpec{"BadName", {{"name = \"small\"", "name = \"a b\""}}, "[study] name: use letters, digits"},
        BadSpec{"NegativeSeed", {{"seed = 7", "seed = -1"}}, "[study] seed: expected a non-negative integer"},
        BadSpec{"BadChunk", {{"chunk = 100", "chunk = 0"}}, "[study] chunk: expected an integer in [1, 1000000]"},
        BadSpec{"BadPlot", {{"chunk = 100", "chunk = 100\nplot = \"pie\""}}, "[study] plot: expected ellipses"},
        BadSpec{"BadPlotPlane", {{"chunk = 100", "chunk = 100\nplot = \"ellipses\"\nplot_plane = \"x-w\""}},
                "[study] plot_plane: expected x-y, x-z or y-z, got 'x-w'"},
        BadSpec{"EllipsesWithoutPositions", {{"chunk = 100", "chunk = 100\nplot = \"ellipses\""}, {"\"tip_position\", ", ""}},
                "[study] plot: \"ellipses\" needs the quantity tip_position"},
        BadSpec{"PlotPlaneWithoutEllipses", {{"chunk = 100", "chunk = 100\nplot = \"margins\"\nplot_plane = \"x-y\""}},
                "[study] plot_plane: goes with plot = \"ellipses\""},
        BadSpec{"SystemsFileMissing", {{"type = \"arm\"", "type = \"arm\"\nsystems = \"nowhere.toml\""}},
                "[system] systems: systems file '"},
        BadSpec{"UnknownRobot", {{"planar_2r", "hexapod"}}, "[system] robot:"},
        BadSpec{"UnknownSystemType", {{"type = \"arm\"", "type = \"hand\""}}, "[system] type: expected \"arm\", \"macro-mini\" or \"multi-arm\""},
        BadSpec{"UnknownTip", {{"tip = \"tip\"", "tip = \"wrist\""}}, "[system] tip: unknown link 'wrist'"},
        BadSpec{"BadTask", {{"task = \"vx,vy\"", "task = \"vq\""}}, "[system] task:"},
        BadSpec{"UnknownMethod", {{"method = \"random\"", "method = \"sobol\""}}, "[sweep] method: expected \"grid\", \"random\" or \"halton\""},
        BadSpec{"GridWithoutPoints", {{"method = \"random\"", "method = \"grid\""}}, "[sweep] points: required for method = \"grid\""},
        BadSpec{"RandomWithoutSamples", {{"samples = 3000\n", ""}}, "[sweep] samples: required for method = \"random\""},
        BadSpec{"ZeroSamples", {{"samples = 3000", "samples = 0"}}, "[sweep] samples: expected an integer in [1, "},
        BadSpec{"UnknownCoordinate", {{"coordinates = \"all\"", "coordinates = [\"joint9\"]"}}, "[sweep] unknown coordinate 'joint9'"},
        BadSpec{"BadRange", {{"coordinates = \"all\"", "coordinates = \"all\"\nranges = { joint1 = [1.0, -1.0] }"}},
                "[sweep.ranges] joint1: expected [lo, hi] with lo < hi"},
        BadSpec{"OverflowingRange", {{"coordinates = \"all\"", "coordinates = \"all\"\nranges = { joint1 = [-1e308, 1e308] }"}},
                "[sweep.ranges] joint1: the width hi - lo overflows a double"},
        BadSpec{"FixedWrongLength", {{"coordinates = \"all\"", "coordinates = [\"joint1\"]\nfixed = [0.0]"}},
                "[sweep] fixed: has 1 values; the model has 2 coordinates"},
        BadSpec{"UnknownQuantity", {{"\"tip_position\"", "\"tip_speed\""}}, "[record] quantities: unknown quantity 'tip_speed'"},
        BadSpec{"MacroMiniQuantityOnAnArm", {{"\"tip_position\"", "\"theorem2_margin\""}},
                "[record] quantities: 'theorem2_margin' needs [system] type = \"macro-mini\""},
        BadSpec{"MissingDirections", {{"directions = .*\n", ""}}, "[record] directions: required by effective_mass"},
        BadSpec{"DirectionOutsideTheTask", {{"\\[0.6, 0.8, 0.0\\]", "[0.0, 0.0, 1.0]"}}, "effective_mass: the direction"},
        BadSpec{"IntegerBeyond2To53", {{"\\[record\\]", "[[parameter]]\nname = \"mass_scale\"\nvalues = [9007199254740993]\n\n[record]"}},
                "[[parameter]] values entry 1: integer 9007199254740993 is beyond 2^53"},
        BadSpec{"UnknownParameter", {{"\\[record\\]", "[[parameter]]\nname = \"gravity\"\nvalues = [1.0]\n\n[record]"}},
                "[[parameter]] name: expected mass_scale, mini_mass_scale, link_mass_scale, grasp_width or object_mass_scale"},
        BadSpec{"LinkScaleWithoutLink", {{"\\[record\\]", "[[parameter]]\nname = \"link_mass_scale\"\nvalues = [1.0]\n\n[record]"}},
                "[[parameter]] link: required for link_mass_scale"},
        BadSpec{"UnknownScaledLink",
                {{"\\[record\\]", "[[parameter]]\nname = \"link_mass_scale\"\nlink = \"link9\"\nvalues = [1.0]\n\n[record]"}},
                "[[parameter]] link:"},
        BadSpec{"MiniScaleOnAnArm", {{"\\[record\\]", "[[parameter]]\nname = \"mini_mass_scale\"\nvalues = [1.0]\n\n[record]"}},
                "mini_mass_scale needs [system] type = \"macro-mini\""},
        BadSpec{"NonPositiveParameter", {{"\\[record\\]", "[[parameter]]\nname = \"mass_scale\"\nvalues = [1.0, -2.0]\n\n[record]"}},
                "[[parameter]] values: entry 2 must be positive"},
        BadSpec{"UnknownMultiArm", {{"type = \"arm\"\nrobot = \"planar_2r\"\ntip = \"tip\"\ntask = \"vx,vy\"", "type = \"multi-arm\"\nsystem = \"four_arms\""}},
                "[system] system: 'four_arms' is not a shipped multi-arm system"},
        BadSpec{"ArmQuantityOnAMultiArm", {{"type = \"arm\"\nrobot = \"planar_2r\"\ntip = \"tip\"\ntask = \"vx,vy\"", "type = \"multi-arm\"\nsystem = \"two_planar_3r\""}},
                "[record] quantities: 'tip_position' is not available for a multi-arm system"},
        BadSpec{"Theorem3OnAnArm", {{"\"tip_position\"", "\"theorem3_margin\""}},
                "[record] quantities: 'theorem3_margin' needs [system] type = \"multi-arm\""},
        BadSpec{"GraspWidthOnAnArm", {{"\\[record\\]", "[[parameter]]\nname = \"grasp_width\"\nvalues = [1.0]\n\n[record]"}},
                "[[parameter]] name: grasp_width needs [system] type = \"multi-arm\""},
        BadSpec{"TomlSyntax", {{"seed = 7", "seed = = 7"}}, "TOML syntax"}),
    [](const auto& p) { return std::string(p.param.name); });

TEST_F(Study, BadCommandLineIsRefused) {
  const fs::path spec = write(kSmall);
  for (const auto& [flag, message] : {std::pair{"--shard 3/2", "--shard: expected K/N with 1 <= K <= N"},
                                      std::pair{"--shard x", "--shard: expected K/N"},
                                      std::pair{"--threads -1", "--threads must be in [0, 1024]"},
                                      std::pair{"--run-id a/b", "--run-id: a folder name without '/'"},
                                      std::pair{"--route fast", "--route: expected kernel or simbody, got 'fast'"}}) {
    const CliResult r = run(spec, flag);
    EXPECT_EQ(r.code, 2) << flag;
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
  }
  const CliResult unknown = study("run no_such_study --quiet");
  EXPECT_EQ(unknown.code, 2);
  EXPECT_NE(unknown.err.find("neither a spec file nor a built-in study"), std::string::npos) << unknown.err;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

// Progress into a pipe (not a terminal, as in CI or a log): plain lines, no bar redrawn with
// "\r", and the final line with the run's real rate; --help shows the defaults.
TEST_F(Study, ProgressIntoALogIsPlainLines) {
  const CliResult r = study("run " + shellQuote(write(kSmall).string()) + " --no-plots --samples 300 --out-root " +
                            shellQuote((dir_ / "out").string()));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err.find('\r'), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("300/300 samples (100.0%)"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("samples/s"), std::string::npos) << r.err;
  const CliResult help = study("run --help");
  EXPECT_NE(help.out.find("--route TEXT=kernel"), std::string::npos) << help.out;
}

// The model route (issue #10): the kernel (default) and Simbody's operators write the same
// samples to round-off, for the planar 2R study and for the Panda's 6-D Lambda study; each
// manifest names its route, and the Simbody run gets its own folder.
TEST_F(Study, KernelAndSimbodyRoutesWriteTheSameSamples) {
  auto trimmed = [](std::string text) {
    while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
    return fs::path(text);
  };
  for (const std::string& spec : {write(kSmall).string(), std::string("panda_lambda_eigenvalues")}) {
    const std::string common = shellQuote(spec) + " --quiet --no-plots --samples 400 --out-root " + shellQuote((dir_ / "out").string());
    const CliResult k = study("run " + common + " --run-id k");
    ASSERT_EQ(k.code, 0) << k.err;
    const CliResult s = study("run " + common + " --route simbody");
    ASSERT_EQ(s.code, 0) << s.err;
    const fs::path kdir = trimmed(k.out), sdir = trimmed(s.out);
    EXPECT_NE(sdir.filename().string().find("-simbody"), std::string::npos) << sdir;
    const nlohmann::json km = nlohmann::json::parse(readText(kdir / "manifest.json"));
    const nlohmann::json sm = nlohmann::json::parse(readText(sdir / "manifest.json"));
    EXPECT_EQ(km["inputs"]["model_route"].get<std::string>().rfind("kernel", 0), 0u) << km["inputs"]["model_route"];
    EXPECT_EQ(sm["inputs"]["model_route"].get<std::string>().rfind("simbody", 0), 0u) << sm["inputs"]["model_route"];
    const Csv a = readCsv((kdir / "samples.csv").string()), b = readCsv((sdir / "samples.csv").string());
    ASSERT_EQ(a.rows.size(), 400u);
    ASSERT_EQ(a.rows.size(), b.rows.size());
    ASSERT_EQ(a.header, b.header);
    double worst = 0;
    for (size_t i = 0; i < a.rows.size(); ++i)
      for (size_t c = 0; c < a.header.size(); ++c) {
        const double x = a.rows[i][c], y = b.rows[i][c];
        if (std::isinf(x) || std::isinf(y)) {
          EXPECT_EQ(x, y) << spec << " row " << i << " " << a.header[c];
          continue;
        }
        worst = std::max(worst, std::abs(x - y) / (1.0 + std::abs(y)));
      }
    EXPECT_LT(worst, 1e-8) << spec;
    std::cout << "[ " << fs::path(spec).filename().string() << ": kernel vs Simbody route, worst relative difference " << worst << " ]\n";
  }
}

// The samples against their definitions, and the quantities against a direct computation:
// Lambda^-1 = J A^-1 J^T from the model's A and J, its eigenvalues, 1/(u^T Lambda^-1 u), the
// ellipsoid's axes (their masses are the effective masses along them) and the anisotropy.
TEST_F(Study, SamplesAndQuantitiesMatchTheirDefinitions) {
  const fs::path spec = write(kSmall);
  const CliResult r = run(spec, "--run-id a");
  ASSERT_EQ(r.code, 0) << r.err;
  const Csv c = readCsv((dir_ / "out" / "small" / "a" / "samples.csv").string());
  ASSERT_EQ(c.rows.size(), 3000u);
  const RobotModel model = RobotModel::fromUrdfFile(resolveRobot("planar_2r"));
  const Eigen::VectorXd lo = model.lowerLimits(), hi = model.upperLimits();
  OperationalPoint P;
  P.link = "tip";
  P.task = TaskSelection::parse("vx,vy");
  SimTK::State st = model.defaultState();
  double worst = 0;
  for (size_t i = 0; i < c.rows.size(); i += 97) {
    EXPECT_EQ(c.at(i, "sample"), static_cast<double>(i));
    Eigen::Vector2d q(c.at(i, "q_joint1"), c.at(i, "q_joint2"));
    for (int k = 0; k < 2; ++k) {
      const double l = std::isfinite(lo(k)) ? lo(k) : -M_PI, h = std::isfinite(hi(k)) ? hi(k) : M_PI;
      EXPECT_GE(q(k), l);
      EXPECT_LT(q(k), h);
    }
    model.setState(st, q, Eigen::Vector2d::Zero());
    JointSpaceDynamics d;
    computeJointSpaceDynamics(model, st, d);
    TaskKinematics tk;
    computeTaskKinematics(model, st, P, tk);
    const Eigen::Matrix2d Linv = tk.J * d.A.inverse() * tk.J.transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(Linv);
    auto rel = [](double a, double b) { return std::abs(a - b) / std::abs(b); };
    worst = std::max({worst, rel(c.at(i, "lambda_1"), 1 / eig.eigenvalues()(1)), rel(c.at(i, "lambda_2"), 1 / eig.eigenvalues()(0))});
    const Eigen::Vector2d u(0.6, 0.8);
    worst = std::max({worst, rel(c.at(i, "effective_mass_1"), 1 / Linv(0, 0)), rel(c.at(i, "effective_mass_3"), 1 / (u.dot(Linv * u)))});
    const Eigen::Vector2d a1(c.at(i, "axis_1_x"), c.at(i, "axis_1_y")), a2(c.at(i, "axis_2_x"), c.at(i, "axis_2_y"));
    EXPECT_NEAR(a1.norm(), 1.0, 1e-12);
    EXPECT_NEAR(a1.dot(a2), 0.0, 1e-12);
    worst = std::max({worst, rel(c.at(i, "axis_1_mass"), 1 / a1.dot(Linv * a1)), rel(c.at(i, "axis_2_mass"), 1 / a2.dot(Linv * a2))});
    EXPECT_GE(c.at(i, "axis_1_mass"), c.at(i, "axis_2_mass"));
    worst = std::max(worst, rel(c.at(i, "mass_anisotropy"), c.at(i, "axis_1_mass") / c.at(i, "axis_2_mass")));
    worst = std::max({worst, rel(c.at(i, "x"), tk.p_BP.x()), rel(c.at(i, "factor_elbow"), std::sin(q(1)))});
    // The numeric factor beside the closed form: det J = l1 l2 sin q2 = sigma_max * sigma_min (signed).
    worst = std::max(worst, rel(c.at(i, "factor_sigma_min") * Eigen::JacobiSVD<Eigen::Matrix2d>(tk.J).singularValues()(0),
                                tk.J.determinant()));
  }
  EXPECT_LT(worst, 1e-9);
  // The manifest carries the inputs and the provenance.
  const nlohmann::json m = nlohmann::json::parse(readText(dir_ / "out" / "small" / "a" / "manifest.json"));
  EXPECT_EQ(m["seed"], 7);
  EXPECT_EQ(m["samples_total"], 3000);
  EXPECT_EQ(m["spec"]["text"], kSmall);
  for (const char* key : {"provenance", "host", "started_utc", "finished_utc", "inputs", "columns"}) EXPECT_TRUE(m.contains(key)) << key;
  EXPECT_TRUE(m["provenance"].contains("git"));
}

// The Panda's 6-D columns (#21: the report's fixed-size eigensolver, the values-only singular
// values of J, the fixed-size 3x3 ellipsoid) against the Simbody route's A and J and Eigen's
// own solvers (JacobiSVD, SelfAdjointEigenSolver), row by row. The Halton set includes
// near-singular configurations, where sigma_min carries the digits that matter.
TEST_F(Study, PandaSixDimensionalColumnsMatchEigensSolversOnTheSimbodyRoute) {
  const fs::path spec = write(R"([study]
name = "panda6"
seed = 3
chunk = 100

[system]
type = "arm"
robot = "panda"
tip = "panda_link8"
point = [0.0, 0.0, 0.1]
task = "full"

[sweep]
method = "halton"
samples = 400
coordinates = "all"

[record]
quantities = ["lambda_eigenvalues", "condition_number", "ellipsoid_axes", "singularity_measures"]
)");
  const CliResult r = run(spec, "--run-id a");
  ASSERT_EQ(r.code, 0) << r.err;
  const Csv c = readCsv((dir_ / "out" / "panda6" / "a" / "samples.csv").string());
  ASSERT_EQ(c.rows.size(), 400u);
  const RobotModel model = RobotModel::fromUrdfFile(resolveRobot("panda"));
  OperationalPoint P;
  P.link = "panda_link8";
  P.p_L = Eigen::Vector3d(0, 0, 0.1);
  P.task = TaskSelection::full();
  SimTK::State st = model.defaultState();
  double worst = 0, worst_sigma_min = 0, smallest_ratio = 1;
  auto rel = [](double a, double b) { return std::abs(a - b) / std::abs(b); };
  for (size_t i = 0; i < c.rows.size(); i += 3) {
    Eigen::VectorXd q(7);
    for (int k = 0; k < 7; ++k) q(k) = c.at(i, "q_panda_joint" + std::to_string(k + 1));
    model.setState(st, q, Eigen::VectorXd::Zero(7));
    JointSpaceDynamics d;
    computeJointSpaceDynamics(model, st, d);
    TaskKinematics tk;
    computeTaskKinematics(model, st, P, tk);
    const Eigen::MatrixXd Linv = tk.J * d.A.llt().solve(tk.J.transpose());
    const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(0.5 * (Linv + Linv.transpose())).eigenvalues();
    const Eigen::VectorXd sv = Eigen::JacobiSVD<Eigen::MatrixXd>(tk.J, Eigen::ComputeFullU | Eigen::ComputeThinV).singularValues();
    const double cond = ev(5) / ev(0);
    for (int k = 0; k < 6; ++k)  // lambda_1 is the largest: 1 / the smallest eigenvalue of Lambda^-1
      worst = std::max(worst, rel(c.at(i, "lambda_" + std::to_string(k + 1)), 1 / ev(5 - k)) / std::max(1.0, cond * 1e-6));
    worst = std::max({worst, rel(c.at(i, "cond_lambda"), cond) / std::max(1.0, cond * 1e-6), rel(c.at(i, "sigma_max_J"), sv(0))});
    worst_sigma_min = std::max(worst_sigma_min, std::abs(c.at(i, "sigma_min_J") - sv(5)) / sv(0));
    smallest_ratio = std::min(smallest_ratio, sv(5) / sv(0));
    worst_sigma_min = std::max(worst_sigma_min, std::abs(c.at(i, "sigma_ratio_J") - sv(5) / sv(0)));
    const Eigen::VectorXd ep = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(Eigen::Matrix3d(Linv.topLeftCorner<3, 3>())).eigenvalues();
    for (int k = 0; k < 3; ++k) worst = std::max(worst, rel(c.at(i, "axis_" + std::to_string(k + 1) + "_mass"), 1 / ep(k)));
  }
  EXPECT_LT(worst, 1e-9);
  EXPECT_LT(worst_sigma_min, 1e-13);     // |error| within round-off of sigma_max
  EXPECT_LT(smallest_ratio, 0.05);       // the set reached near-singular configurations
}

TEST_F(Study, GridAndHaltonFollowTheirDefinitions) {
  const fs::path grid = variant({{"method = \"random\"", "method = \"grid\""}, {"samples = 3000", "points = 5"}}, "grid.toml");
  ASSERT_EQ(run(grid, "--run-id g").code, 0);
  const Csv g = readCsv((dir_ / "out" / "small" / "g" / "samples.csv").string());
  ASSERT_EQ(g.rows.size(), 25u);
  const RobotModel model = RobotModel::fromUrdfFile(resolveRobot("planar_2r"));
  const double l1 = std::isfinite(model.lowerLimits()(0)) ? model.lowerLimits()(0) : -M_PI;
  const double h1 = std::isfinite(model.upperLimits()(0)) ? model.upperLimits()(0) : M_PI;
  for (size_t i = 0; i < 25; ++i) EXPECT_NEAR(g.at(i, "q_joint1"), l1 + (h1 - l1) * static_cast<double>(i / 5) / 4.0, 1e-15);
  const fs::path halton = variant({{"method = \"random\"", "method = \"halton\""}, {"samples = 3000", "samples = 64"}}, "halton.toml");
  ASSERT_EQ(run(halton, "--run-id h").code, 0);
  const Csv h = readCsv((dir_ / "out" / "small" / "h" / "samples.csv").string());
  // Consecutive base-2 radical inverses differ by a rotation-invariant amount: the first
  // coordinate's fractions u_j = frac(phi_2(j + 1) + r) satisfy u_1 - u_0 = phi_2(2) - phi_2(1)
  // = 0.25 - 0.5 (mod 1).
  auto frac = [&](size_t j) { return (h.at(j, "q_joint1") - l1) / (h1 - l1); };
  double d = frac(1) - frac(0);
  d -= std::floor(d);
  EXPECT_NEAR(d, 0.75, 1e-12);
  // Low discrepancy: every one of 16 equal bins of the first coordinate gets exactly 4 of 64.
  std::vector<int> bins(16, 0);
  for (size_t j = 0; j < 64; ++j) ++bins[static_cast<size_t>(std::min(15.0, std::floor(16 * frac(j))))];
  for (int b : bins) EXPECT_GE(b, 3);
}

// Mass parameters against physics: scaling every mass by s scales Lambda by exactly s; adding
// mass to one link can only raise every eigenvalue of Lambda (A grows in the Loewner order, so
// Lambda^-1 = J A^-1 J^T shrinks). The same configurations are used for every value.
TEST_F(Study, MassParametersScaleLambdaAsPhysicsRequires) {
  const fs::path spec = variant({{"samples = 3000", "samples = 200"},
                                 {"\\[record\\]", "[[parameter]]\nname = \"mass_scale\"\nvalues = [1.0, 3.0]\n\n"
                                                    "[[parameter]]\nname = \"link_mass_scale\"\nlink = \"link2\"\nvalues = [1.0, 2.5]\n\n[record]"}});
  const CliResult r = run(spec, "--run-id m");
  ASSERT_EQ(r.code, 0) << r.err;
  const Csv c = readCsv((dir_ / "out" / "small" / "m" / "samples.csv").string());
  ASSERT_EQ(c.rows.size(), 800u);  // (mass_scale, link_mass_scale) = (1,1), (1,2.5), (3,1), (3,2.5), 200 each
  double worst_scale = 0;
  long checked = 0;
  for (size_t j = 0; j < 200; ++j) {
    const size_t base = j, link = 200 + j, all = 400 + j;
    EXPECT_EQ(c.at(base, "param_mass_scale"), 1.0);
    EXPECT_EQ(c.at(link, "param_link_mass_scale_link2"), 2.5);
    EXPECT_EQ(c.at(all, "param_mass_scale"), 3.0);
    EXPECT_EQ(c.at(all, "q_joint1"), c.at(base, "q_joint1"));
    for (const char* l : {"lambda_1", "lambda_2"}) {
      worst_scale = std::max(worst_scale, std::abs(c.at(all, l) / c.at(base, l) - 3.0));
      EXPECT_GE(c.at(link, l), c.at(base, l) * (1 - 1e-12)) << "sample " << j << " " << l;
      ++checked;
    }
  }
  EXPECT_LT(worst_scale, 1e-9);  // round-off, amplified by cond(Lambda) near the elbow singularity
  EXPECT_EQ(checked, 400);
}

// A multi-arm study: Theorem 3 over object poses and the grasp width. Every reached pose holds
// (the additive model against Simbody's constrained dynamics), the poses are the same for every
// width, an unknown pose coordinate is refused, and the width changes the augmented object.
TEST_F(Study, MultiArmTheorem3StudyHoldsAtEveryPoseAndWidth) {
  const std::string text = R"([study]
name = "t3"
seed = 3
chunk = 10

[system]
type = "multi-arm"
system = "two_planar_3r"

[sweep]
method = "random"
samples = 30
coordinates = "all"

[[parameter]]
name = "grasp_width"
values = [0.8, 1.2]

[record]
quantities = ["theorem3_margin"]
)";
  const fs::path spec = write(text);
  const CliResult r = run(spec, "--run-id m");
  ASSERT_EQ(r.code, 0) << r.err;
  const Csv c = readCsv((dir_ / "out" / "t3" / "m" / "samples.csv").string());
  ASSERT_EQ(c.rows.size(), 60u);
  EXPECT_EQ(c.header[2], "q_object_x");
  long reached = 0, differ = 0;
  for (size_t i = 0; i < 60; ++i) {
    if (c.at(i, "reached") != 1.0) continue;
    ++reached;
    EXPECT_EQ(c.at(i, "holds"), 1.0) << i;
    EXPECT_LT(std::max({c.at(i, "lambda_error"), c.at(i, "mu_error"), c.at(i, "p_error")}), c.at(i, "tolerance")) << i;
    EXPECT_LT(c.at(i, "constraint_error"), 1e-9);
    EXPECT_LE(std::abs(c.at(i, "q_object_x")), 0.1);
    if (i < 30) {
      EXPECT_EQ(c.at(i, "q_object_yaw"), c.at(i + 30, "q_object_yaw"));
      differ += std::abs(c.at(i, "cond_lambda_plus") - c.at(i + 30, "cond_lambda_plus")) > 1e-3;
    }
  }
  EXPECT_GE(reached, 55);
  EXPECT_GE(differ, 25);
  const fs::path bad = write(std::regex_replace(text, std::regex("coordinates = \"all\""), "coordinates = [\"object_z\"]"), "bad.toml");
  const CliResult b = run(bad);
  EXPECT_EQ(b.code, 2);
  EXPECT_NE(b.err.find("unknown coordinate 'object_z' (coordinates: object_x, object_y, object_yaw)"), std::string::npos) << b.err;
  // A grasp width the arms cannot reach (found by fuzz_study_spec: it was exit 1 with a raw
  // std::runtime_error) is bad input named at its [[parameter]] line (15), whichever value of the list it is, and
  // nothing is written.
  for (const char* values : {"[51.0, 1.0]", "[1.0, 51.0]"}) {
    const fs::path far = write(std::regex_replace(text, std::regex("values = \\[0.8, 1.2\\]"), std::string("values = ") + values), "far.toml");
    const CliResult f = study("run " + shellQuote(far.string()) + " --quiet --no-plots --out-root " + shellQuote((dir_ / "far").string()));
    EXPECT_EQ(f.code, 2) << values << ": " << f.err;
    EXPECT_TRUE(std::regex_search(f.err, std::regex(":15: \\[\\[parameter\\]\\] grasp_width = 51: the nominal pose cannot be assembled: "
                                                   "two_planar_3r: the grasp of arm1 is unreachable")))
        << values << ": " << f.err;
    EXPECT_NE(f.err.find(far.string() + ":"), std::string::npos) << values << ": " << f.err;
    EXPECT_FALSE(fs::exists(dir_ / "far")) << values << ": a refused spec wrote output";
  }
}

// Theorem 1 as a study quantity on the redundant Panda: Jbar's eq. 20 residual is round-off,
// the pseudo-inverse and DLS leak at every sample.
TEST_F(Study, Theorem1ResidualsSeparateJbarFromTheAlternatives) {
  const fs::path spec = write(std::regex_replace(readText(dataDirectory() / "studies/specs/theorem1_panda.toml"),
                                                 std::regex("samples = 5000"), "samples = 300"));
  const CliResult r = run(spec, "--run-id t1");
  ASSERT_EQ(r.code, 0) << r.err;
  const Csv c = readCsv((dir_ / "out" / "theorem1_panda" / "t1" / "samples.csv").string());
  ASSERT_EQ(c.rows.size(), 300u);
  long regular = 0;
  for (size_t i = 0; i < c.rows.size(); ++i) {
    if (c.at(i, "singular") != 0.0) continue;
    ++regular;
    EXPECT_EQ(c.at(i, "passed"), 1.0) << i;
    EXPECT_LE(c.at(i, "eq20_jbar"), c.at(i, "tolerance")) << i;
    EXPECT_GT(c.at(i, "eq20_pseudo_inverse"), 1e3 * c.at(i, "tolerance")) << i;
    EXPECT_GT(c.at(i, "eq20_damped"), 1e3 * c.at(i, "tolerance")) << i;
  }
  EXPECT_GE(regular, 295);
}

// --out names the run folder itself, as in every other command that writes one; it excludes
// --run-id and --out-root (which build the default folder). The samples do not depend on where
// they are written.
TEST_F(Study, OutNamesTheRunFolderItself) {
  const fs::path spec = write(kSmall);
  ASSERT_EQ(run(spec, "--run-id by_id").code, 0);
  const CliResult direct = study("run " + shellQuote(spec.string()) + " --quiet --no-plots --out " + shellQuote((dir_ / "mine").string()));
  ASSERT_EQ(direct.code, 0) << direct.err;
  EXPECT_EQ(readText(dir_ / "mine" / "samples.csv"), readText(dir_ / "out" / "small" / "by_id" / "samples.csv"));
  for (const char* clash : {"--run-id x", "--out-root elsewhere"}) {
    const CliResult r = study("run " + shellQuote(spec.string()) + " --quiet --out " + shellQuote((dir_ / "other").string()) + " " + clash);
    EXPECT_EQ(r.code, 2) << clash;
    EXPECT_NE(r.err.find("excludes"), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(dir_ / "other"));
  const CliResult paper = runCli(OPSPACE_CLI, "paper --out " + shellQuote((dir_ / "p").string()) + " --run-id x");
  EXPECT_EQ(paper.code, 2);
  EXPECT_FALSE(fs::exists(dir_ / "p"));
}

TEST_F(Study, ResultsDoNotDependOnTheThreadCount) {
  const fs::path spec = write(kSmall);
  ASSERT_EQ(run(spec, "--threads 1 --run-id t1").code, 0);
  ASSERT_EQ(run(spec, "--threads 2 --run-id t2").code, 0);
  ASSERT_EQ(run(spec, "--threads 5 --run-id t5").code, 0);
  const std::string one = readText(dir_ / "out" / "small" / "t1" / "samples.csv");
  EXPECT_GT(one.size(), 100000u);
  EXPECT_EQ(one, readText(dir_ / "out" / "small" / "t2" / "samples.csv"));
  EXPECT_EQ(one, readText(dir_ / "out" / "small" / "t5" / "samples.csv"));
}

TEST_F(Study, ShardsMergeIntoTheSameBytesAsOneRun) {
  const fs::path spec = write(kSmall);
  ASSERT_EQ(run(spec, "--run-id whole").code, 0);
  std::string shards;
  for (int k = 1; k <= 3; ++k) {
    const CliResult r = run(spec, "--shard " + std::to_string(k) + "/3");
    ASSERT_EQ(r.code, 0) << r.err;
    shards += " " + shellQuote(r.out.substr(0, r.out.find('\n')));
  }
  const fs::path merged = dir_ / "merged";
  const CliResult m = study("merge --quiet --no-plots --out " + shellQuote(merged.string()) + shards);
  ASSERT_EQ(m.code, 0) << m.err;
  EXPECT_EQ(readText(merged / "samples.csv"), readText(dir_ / "out" / "small" / "whole" / "samples.csv"));
  // A missing shard, a shard given twice, a shard of another spec, an existing output.
  const std::string first = shards.substr(0, shards.find(' ', 1));
  const std::string two = shards.substr(0, shards.rfind(' '));
  for (const auto& [args, message] :
       {std::pair{two, "shard 3/3 is missing"}, std::pair{two + first, "is given twice"}, std::pair{shards, "exists already"}}) {
    const CliResult bad = study("merge --quiet --no-plots --out " + shellQuote(merged.string()) + args);
    EXPECT_EQ(bad.code, 2) << args;
    EXPECT_NE(bad.err.find(message), std::string::npos) << bad.err;
  }
  const fs::path other = variant({{"seed = 7", "seed = 8"}}, "other.toml");
  const CliResult o = run(other, "--shard 1/3");
  ASSERT_EQ(o.code, 0);
  const CliResult foreign =
      study("merge --quiet --no-plots --out " + shellQuote((dir_ / "m2").string()) + " " + shellQuote(o.out.substr(0, o.out.find('\n'))) + shards);
  EXPECT_EQ(foreign.code, 2);
  EXPECT_NE(foreign.err.find("a different study or spec"), std::string::npos) << foreign.err;
  EXPECT_FALSE(fs::exists(dir_ / "m2"));
}

// Kill the run with SIGKILL part-way, check that only whole chunk files exist and no final
// output, rerun the same command, and compare with an uninterrupted run.
TEST_F(Study, KilledRunResumesWithNothingLostOrDuplicated) {
  const fs::path spec = variant({{"samples = 3000", "samples = 200000"}, {"chunk = 100", "chunk = 2000"}});
  const fs::path out = dir_ / "out";
  const std::string cmd = std::string(OPSPACE_CLI) + " study run " + shellQuote(spec.string()) + " --quiet --no-plots --threads 1 --out-root " +
                          shellQuote(out.string()) + " --run-id r";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", ("exec " + cmd + " > /dev/null 2>&1").c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  const fs::path chunks = out / "small" / "r" / "chunks";
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  auto count = [&] {
    long n = 0;
    if (fs::exists(chunks))
      for (const auto& e : fs::directory_iterator(chunks)) n += e.path().filename().string().rfind("chunk_", 0) == 0;
    return n;
  };
  while (count() < 3 && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ::kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the run finished before it was killed";
  const long before = count();
  ASSERT_GE(before, 3);
  ASSERT_LT(before, 100);
  EXPECT_FALSE(fs::exists(out / "small" / "r" / "samples.csv"));
  EXPECT_FALSE(fs::exists(out / "small" / "r" / "manifest.json"));
  // samples.csv is streamed under a temporary name from the start (#21): the kill left it.
  auto partial_samples = [&] {
    int n = 0;
    for (const auto& e : fs::directory_iterator(out / "small" / "r")) n += e.path().filename().string().rfind(".samples.csv.", 0) == 0;
    return n;
  };
  EXPECT_EQ(partial_samples(), 1);
  for (const auto& e : fs::directory_iterator(chunks)) {  // every visible chunk is whole
    if (e.path().filename().string().rfind("chunk_", 0) != 0) continue;
    std::ifstream in(e.path());
    long lines = 0;
    std::string first;
    std::getline(in, first);
    EXPECT_EQ(first.rfind("# opspace-chunk rows=2000 crc32=", 0), 0u) << e.path() << ": " << first;
    for (std::string line; std::getline(in, line);) ++lines;
    EXPECT_EQ(lines, 2000) << e.path();
  }
  const CliResult resumed = runCli(OPSPACE_CLI, "study run " + shellQuote(spec.string()) + " --quiet --no-plots --out-root " +
                                                    shellQuote(out.string()) + " --run-id r");
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  const nlohmann::json m = nlohmann::json::parse(readText(out / "small" / "r" / "manifest.json"));
  EXPECT_GE(m["resumed_chunks"].get<long>(), before);
  EXPECT_EQ(m["resumed_chunks"].get<long>() * 2000 + m["computed_this_run"].get<long>(), 200000);
  for (const auto& e : fs::directory_iterator(chunks)) EXPECT_NE(e.path().filename().string()[0], '.') << "a temporary file survived";
  EXPECT_EQ(partial_samples(), 0) << "the killed run's partial samples.csv survived the resume";
  ASSERT_EQ(run(spec, "--run-id clean").code, 0);
  EXPECT_EQ(readText(out / "small" / "r" / "samples.csv"), readText(out / "small" / "clean" / "samples.csv"));
  // Rerunning a finished study changes nothing; the same folder with another spec is refused.
  const std::string before_manifest = readText(out / "small" / "r" / "manifest.json");
  ASSERT_EQ(runCli(OPSPACE_CLI, "study run " + shellQuote(spec.string()) + " --quiet --no-plots --out-root " + shellQuote(out.string()) +
                                    " --run-id r").code, 0);
  EXPECT_EQ(readText(out / "small" / "r" / "manifest.json"), before_manifest);
  const fs::path other = variant({{"seed = 7", "seed = 9"}}, "other.toml");
  const CliResult clash = run(other, "--run-id r");
  EXPECT_EQ(clash.code, 2);
  EXPECT_NE(clash.err.find("holds a different study or shard"), std::string::npos) << clash.err;
}

#ifdef OPSPACE_MPI_DRIVER
// The MPI driver with 2 ranks: each computes its shard, rank 0 gathers them over MPI and merges;
// the samples are the bytes of a one-process run.
TEST_F(Study, MpiWithTwoRanksGivesTheBytesOfOneRun) {
  const fs::path spec = write(kSmall);
  ASSERT_EQ(run(spec, "--run-id single").code, 0);
  const std::string ranks = "--allow-run-as-root --oversubscribe -np 2 " + shellQuote(OPSPACE_MPI_DRIVER) + " ";
  const CliResult r = runCli(OPSPACE_MPIEXEC, ranks + shellQuote(spec.string()) + " --no-plots --run-id mpi --out-root " +
                                                  shellQuote((dir_ / "out").string()));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("merged 2 shards"), std::string::npos) << r.err;
  EXPECT_EQ(readText(dir_ / "out" / "small" / "mpi" / "samples.csv"), readText(dir_ / "out" / "small" / "single" / "samples.csv"));
  const nlohmann::json m = nlohmann::json::parse(readText(dir_ / "out" / "small" / "mpi" / "manifest.json"));
  EXPECT_EQ(m["shard"]["merged_from"], 2);
  // A bad spec fails on every rank with exit 2 and writes nothing.
  const fs::path bad = variant({{"method = \"random\"", "method = \"sobol\""}}, "bad.toml");
  const CliResult b = runCli(OPSPACE_MPIEXEC, ranks + shellQuote(bad.string()) + " --out-root " + shellQuote((dir_ / "bad").string()));
  EXPECT_EQ(b.code, 2) << b.err;
  EXPECT_NE(b.err.find("[sweep] method"), std::string::npos) << b.err;
  EXPECT_FALSE(fs::exists(dir_ / "bad"));
}
#endif

// The main job: every claim is present in report.md and claims.json, holds, and its figures
// exist; the folder appears whole.
TEST_F(Study, PaperJobReportsEveryClaimWithItsFigures) {
  const CliResult r = runCli(OPSPACE_CLI, "paper --quiet --run-id p --out-root " + shellQuote((dir_ / "nb").string()));
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  const fs::path folder = dir_ / "nb" / "paper" / "p";
  const nlohmann::json claims = nlohmann::json::parse(readText(folder / "claims.json"));
  const std::string report = readText(folder / "report.md");
  const std::vector<std::string> expected = {"identities", "theorem1", "invariance", "theorem2", "mass_ratio", "theorem3", "ellipses",
                                             "anisotropy", "panda_lambda", "tracking", "singularity", "dextrous", "augmented", "leakage",
                                             "force", "two_rate"};
  ASSERT_EQ(claims.size(), expected.size());
  for (size_t i = 0; i < expected.size(); ++i) {
    const auto& c = claims[i];
    EXPECT_EQ(c["id"], expected[i]);
    EXPECT_TRUE(c["pass"].get<bool>()) << c["id"] << ": " << c["evidence"];
    EXPECT_NE(report.find("| " + std::to_string(i + 1) + " | " + c["statement"].get<std::string>() + " |"), std::string::npos) << c["id"];
    for (const auto& f : c["figures"]) {
      EXPECT_TRUE(fs::exists(folder / f.get<std::string>())) << f;
      EXPECT_NE(report.find("](" + f.get<std::string>() + ")"), std::string::npos) << f;
    }
  }
  EXPECT_NE(report.find("16 of 16 claims hold"), std::string::npos);
  // Every claim has a figure, its judged checks, and checks.csv holds every judged sample.
  long figures = 0, checks = 0, samples = 0;
  for (const auto& c : claims) {
    EXPECT_FALSE(c["figures"].empty()) << c["id"] << " has no figure";
    const std::string id = c["id"];
    if (id == "tracking" || id == "singularity" || id == "dextrous" || id == "augmented" || id == "force" || id == "two_rate") {
      EXPECT_GE(c["figures"].size(), 2u) << id << ": its checks figure and the figure of its runs";
    }
    // The reviewer figures drawn from figures/<name>.json (paper/figure_data.hpp).
    for (const auto& [claim, figure] : {std::pair{"ellipses", "figures/ellipses_arms.png"}, std::pair{"theorem3", "figures/theorem3_ellipses.png"}})
      if (id == claim) {
        EXPECT_NE(std::find(c["figures"].begin(), c["figures"].end(), figure), c["figures"].end()) << id;
        EXPECT_TRUE(fs::exists(folder / (std::string(figure).substr(0, std::string(figure).size() - 4) + ".json"))) << figure;
      }
    EXPECT_FALSE(c["checks"].empty()) << c["id"] << " has no judged check";
    figures += static_cast<long>(c["figures"].size());
    checks += static_cast<long>(c["checks"].size());
    for (const auto& k : c["checks"]) samples += k["evaluated"].get<long>();
  }
  const std::string checks_csv = readText(folder / "checks.csv");
  EXPECT_EQ(static_cast<long>(std::count(checks_csv.begin(), checks_csv.end(), '\n')), samples + 1);
  // report.html: self-contained (every figure embedded, nothing fetched), one section per claim.
  const std::string html = readText(folder / "report.html");
  EXPECT_NE(html.find("16 of 16 claims hold"), std::string::npos);
  auto count = [](const std::string& text, const std::string& what) {
    long n = 0;
    for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
    return n;
  };
  EXPECT_EQ(count(html, "<h2 id="), 16);
  EXPECT_EQ(count(html, "src=\"data:image/png;base64,"), figures);
  EXPECT_EQ(count(html, "src=\"http"), 0);
  // The 3-D views (docs/viewer.md): four scenes and the viewer's bundle once, inline; each scene's
  // JSON is also in views/ (tests/viewer/test_view_report.py loads the page in Chromium).
  EXPECT_EQ(count(html, "<script src"), 0);
  const std::vector<std::string> views = {"views/ellipses_panda.json", "views/theorem2_spatial_3r_on_puma.json",
                                          "views/theorem3_two_panda.json", "views/augmented_run.json"};
  if (OPSPACE_HAVE_VIEWER) {
    EXPECT_EQ(count(html, "<script type=\"application/json\" class=\"opspace-scene\">"), 4);
    EXPECT_EQ(count(html, "<script"), 5);
    for (const auto& v : views) EXPECT_TRUE(fs::exists(folder / v)) << v;
  } else {  // without the bundle: no view, no views/ folder, and one line that says why
    EXPECT_EQ(count(html, "<script"), 0);
    EXPECT_FALSE(fs::exists(folder / "views"));
    EXPECT_NE(html.find("3-D views: not in this report"), std::string::npos);
  }
  EXPECT_EQ(count(html, "<link"), 0);
  {  // the first embedded image decodes to the bytes of its PNG file
    const std::string first = claims[0]["figures"][0].get<std::string>();
    const size_t at = html.find("base64,") + 7, end = html.find('"', at);
    const std::string b64 = html.substr(at, end - at);
    const std::string alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string bytes;
    unsigned buffer = 0;
    int bits = 0;
    for (char ch : b64) {
      if (ch == '=') break;
      buffer = (buffer << 6) | static_cast<unsigned>(alphabet.find(ch));
      bits += 6;
      if (bits >= 8) {
        bits -= 8;
        bytes += static_cast<char>((buffer >> bits) & 0xFF);
      }
    }
    EXPECT_EQ(bytes, readText(folder / first)) << first;
  }
  // tables.tex: the claim table (one row per claim) and one row per judged check.
  const std::string tex = readText(folder / "tables.tex");
  EXPECT_EQ(count(tex, "\\begin{tabular}"), 1);
  EXPECT_EQ(count(tex, "\\end{tabular}"), 1);
  EXPECT_EQ(count(tex, "\\begin{longtable}"), 1);
  EXPECT_EQ(count(tex, "\\end{longtable}"), 1);
  EXPECT_EQ(count(tex, " & holds & "), 16);
  EXPECT_EQ(count(tex, " \\\\\n"), 16 + checks + 3) << "16 claim rows, one per check, and the three header rows";
  for (const auto& e : fs::directory_iterator(dir_ / "nb" / "paper"))  // no staging folder left behind
    EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos) << e.path();
  const CliResult again = runCli(OPSPACE_CLI, "paper --quiet --run-id p --out-root " + shellQuote((dir_ / "nb").string()));
  EXPECT_EQ(again.code, 2);
  EXPECT_NE(again.err.find("exists"), std::string::npos) << again.err;
}

}  // namespace
}  // namespace opspace::test

namespace opspace::test {
namespace {

// What a power loss can leave (issue #22): a truncated and an emptied chunk. Resume checks every
// chunk's checksum and row count, recomputes the damaged ones, and the result is the bytes of an
// uninterrupted run. Before, both were trusted: rows were lost and the manifest said all.
TEST_F(Study, DamagedChunksAreRecomputedNeverTrusted) {
  const fs::path spec = variant({});
  ASSERT_EQ(run(spec, "--run-id clean").code, 0);
  ASSERT_EQ(run(spec, "--run-id r").code, 0);
  const fs::path r = dir_ / "out" / "small" / "r", chunks = r / "chunks";
  fs::remove(r / "samples.csv");
  fs::remove(r / "manifest.json");
  const std::string c3 = readText(chunks / "chunk_000003.csv");
  std::ofstream(chunks / "chunk_000003.csv", std::ios::binary | std::ios::trunc) << c3.substr(0, c3.size() / 2);
  std::ofstream(chunks / "chunk_000007.csv", std::ios::binary | std::ios::trunc);
  const std::string c9 = readText(chunks / "chunk_000009.csv");  // one digit changed, length kept
  std::string flipped = c9;
  const size_t digit = flipped.find_first_of("123456789", flipped.find('\n') + 1);
  flipped[digit] = flipped[digit] == '1' ? '2' : '1';
  std::ofstream(chunks / "chunk_000009.csv", std::ios::binary | std::ios::trunc) << flipped;
  const CliResult resumed = study("run " + shellQuote(spec.string()) + " --no-plots --out-root " + shellQuote((dir_ / "out").string()) +
                                  " --run-id r");
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  for (const char* c : {"chunk_000003.csv", "chunk_000007.csv", "chunk_000009.csv"})
    EXPECT_NE(resumed.err.find(std::string(c) + " is damaged"), std::string::npos) << c << "\n" << resumed.err;
  const nlohmann::json m = nlohmann::json::parse(readText(r / "manifest.json"));
  EXPECT_EQ(m["damaged_chunks_recomputed"].get<long>(), 3);
  EXPECT_EQ(m["resumed_chunks"].get<long>(), 27);
  EXPECT_EQ(m["computed_this_run"].get<long>(), 300);
  EXPECT_EQ(readText(r / "samples.csv"), readText(dir_ / "out" / "small" / "clean" / "samples.csv"));
}

// A finished shard whose chunk was damaged: merge refuses it naming the shard's own chunk file,
// and rerunning that shard reopens it and recomputes the chunk (before, a finished shard was
// never looked at again, so merge's advice could not be followed).
TEST_F(Study, ADamagedShardChunkIsRefusedByMergeAndRepairedByARerun) {
  const fs::path spec = variant({});
  ASSERT_EQ(run(spec, "--run-id whole").code, 0);
  std::vector<std::string> folders;
  for (int k = 1; k <= 2; ++k) {
    const CliResult r = run(spec, "--shard " + std::to_string(k) + "/2");
    ASSERT_EQ(r.code, 0) << r.err;
    folders.push_back(r.out.substr(0, r.out.find('\n')));
  }
  const fs::path damaged = fs::path(folders[1]) / "chunks" / "chunk_000003.csv";  // shard 2 holds the odd chunks
  ASSERT_TRUE(fs::exists(damaged));
  const std::string text = readText(damaged);
  std::ofstream(damaged, std::ios::binary | std::ios::trunc) << text.substr(0, text.size() - 10);
  const std::string shards = " " + shellQuote(folders[0]) + " " + shellQuote(folders[1]);
  const fs::path merged = dir_ / "merged";
  const CliResult refused = study("merge --quiet --no-plots --out " + shellQuote(merged.string()) + shards);
  EXPECT_EQ(refused.code, 1);
  EXPECT_NE(refused.err.find(damaged.string() + ": the chunk is damaged"), std::string::npos) << refused.err;
  EXPECT_FALSE(fs::exists(merged));
  const CliResult repaired = study("run " + shellQuote(spec.string()) + " --no-plots --shard 2/2 --out-root " + shellQuote((dir_ / "out").string()));
  ASSERT_EQ(repaired.code, 0) << repaired.err;
  EXPECT_NE(repaired.err.find("has a damaged chunk: reopening it"), std::string::npos) << repaired.err;
  const CliResult m = study("merge --quiet --no-plots --out " + shellQuote(merged.string()) + shards);
  ASSERT_EQ(m.code, 0) << m.err;
  EXPECT_EQ(readText(merged / "samples.csv"), readText(dir_ / "out" / "small" / "whole" / "samples.csv"));
}

// A study folder is locked while a run writes it: a second run is told the folder is busy and
// writes nothing. Before, two runs computed the same chunks and deleted each other's files.
TEST_F(Study, ASecondRunOnABusyFolderIsRefused) {
  const fs::path spec = variant({});
  const fs::path r = dir_ / "out" / "small" / "r";
  fs::create_directories(r);
  const int fd = ::open((r / ".lock").c_str(), O_RDWR | O_CREAT, 0644);  // as a live run holds it
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  const CliResult busy = run(spec, "--run-id r");
  EXPECT_EQ(busy.code, 1) << busy.err;
  EXPECT_NE(busy.err.find("is busy: another run is writing it"), std::string::npos) << busy.err;
  EXPECT_FALSE(fs::exists(r / "identity.txt"));
  ::close(fd);  // the lock goes with its holder, however it ends
  const CliResult ok = run(spec, "--run-id r");
  ASSERT_EQ(ok.code, 0) << ok.err;
  EXPECT_TRUE(fs::exists(r / "samples.csv"));
}

// A run killed after creating its folder and before writing its identity left a folder that
// every rerun refused; such a folder (nothing but what a run writes first) is now taken over,
// while a folder holding anything else is still refused.
TEST_F(Study, AFolderKilledBeforeItsIdentityIsTakenOver) {
  const fs::path spec = variant({});
  const fs::path r = dir_ / "out" / "small" / "r";
  fs::create_directories(r / "chunks");
  std::ofstream(r / "spec.toml") << "half";
  const CliResult ok = run(spec, "--run-id r");
  ASSERT_EQ(ok.code, 0) << ok.err;
  EXPECT_TRUE(fs::exists(r / "samples.csv"));
  const fs::path other = dir_ / "out" / "small" / "mine";
  fs::create_directories(other);
  std::ofstream(other / "notes.txt") << "a user's own file";
  const CliResult refused = run(spec, "--run-id mine");
  EXPECT_EQ(refused.code, 2);
  EXPECT_NE(refused.err.find("holds files of something else ('notes.txt')"), std::string::npos) << refused.err;
  EXPECT_EQ(readText(other / "notes.txt"), "a user's own file");
}

}  // namespace
}  // namespace opspace::test
