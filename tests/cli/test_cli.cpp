// The `opspace` command line, run as a separate process: JSON keys, option forms, singular
// output, the summary run folder, and every bad input (exit code 2, clear message, no files).

#include <opspace/io/data_directory.hpp>
#include <opspace/compute.hpp>
#include <opspace/systems/shipped_models.hpp>
#include <opspace/systems/shipped_robots.hpp>
#include <gtest/gtest.h>

#include <map>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <Eigen/LU>
#include <string>

#include "support/cli_runner.hpp"
#include "support/matrix_compare.hpp"

namespace opspace::test {
namespace {

using Result = CliResult;

Result run(const std::string& args) { return runCli(OPSPACE_CLI, args); }

Eigen::MatrixXd matrix(const nlohmann::json& j) { return jsonMatrix(j); }

TEST(Cli, InspectJsonHasExactlyTheDocumentedKeys) {
  const Result r = run("inspect puma560 --tip link6 --q 0.3,-0.6,0.9,0.4,0.7,-0.2 --qdot 0.1,0.2,0.3,0.4,0.5,0.6 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  std::vector<std::string> keys;
  for (const auto& [k, v] : j.items()) keys.push_back(k);
  std::vector<std::string> expected = {"joint_names", "q", "qdot", "x", "A", "b", "g", "J", "Jdot_qdot",
                                       "Lambda_inv", "Lambda_inv_eigenvalues", "Lambda",
                                       "Lambda_eigenvalues", "Jbar", "N_T", "mu", "p", "det_JJT",
                                       "cond_Lambda_inv", "singular", "rank", "route", "route_detail"};
  std::sort(keys.begin(), keys.end());
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(keys, expected);
  EXPECT_EQ(j["singular"], false);
  EXPECT_EQ(j["A"].size(), 6u);
  EXPECT_EQ(j["J"][0].size(), 6u);
  // Lambda printed is the inverse of Lambda_inv printed (17 significant digits).
  const Eigen::MatrixXd L = matrix(j["Lambda"]), Linv = matrix(j["Lambda_inv"]);
  EXPECT_TRUE(matricesNear(L * Linv, Eigen::MatrixXd::Identity(6, 6), 0, 1e-9));
  // N^T annihilates J^T (N^T J^T = J^T - J^T (J Jbar)^T = 0): a property of eq. 26's projector.
  const Eigen::MatrixXd NT = matrix(j["N_T"]), J = matrix(j["J"]);
  EXPECT_TRUE(matricesNear(NT * J.transpose(), Eigen::MatrixXd::Zero(6, 6), 0, 1e-9));
  EXPECT_EQ(j["route"], "kernel");
  EXPECT_EQ(j["rank"], 6);
}

// inspect goes through the public API's one route; --route simbody asks for Simbody's operators
// (an independent implementation below A, b, g and J), and both agree to round-off.
TEST(Cli, InspectRoutesAgree) {
  const std::string args = "inspect panda --tip panda_link8 --point 0,0,0.1 --q 0.2,-0.5,0.3,-2.0,0.4,1.2,0.5 "
                           "--qdot 0.3,-0.2,0.1,0.4,-0.5,0.6,-0.1 --json";
  const Result k = run(args), s = run(args + " --route simbody");
  ASSERT_EQ(k.code, 0) << k.err;
  ASSERT_EQ(s.code, 0) << s.err;
  const auto jk = nlohmann::json::parse(k.out), js = nlohmann::json::parse(s.out);
  EXPECT_EQ(jk["route"], "kernel");
  EXPECT_EQ(js["route"], "simbody");
  for (const char* key : {"A", "J", "Lambda_inv", "Lambda", "Jbar", "N_T"})
    EXPECT_TRUE(matricesNear(matrix(jk[key]), matrix(js[key]), 1e-10, 1e-12)) << key;
  const Result bad = run(args + " --route fast");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--route: expected kernel or simbody, got 'fast'"), std::string::npos) << bad.err;
  EXPECT_TRUE(bad.out.empty());
}

TEST(Cli, VersionNamesTheRelease) {
  const Result r = run("--version");
  EXPECT_EQ(r.code, 0);
  EXPECT_EQ(r.out.rfind("opspace 0.", 0), 0u) << r.out;
}

TEST(Cli, PlanarTwoRJsonMatchesClosedForm) {
  const Result r = run("inspect planar_2r --tip tip --q=0.4,1.2 --task vx,vy --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const double l1 = 1.0, l2 = 0.8, m1 = 2.0, m2 = 1.5, w = 0.05, q1 = 0.4, q2 = 1.2;
  const double I1 = m1 * (l1 * l1 + w * w) / 12, I2 = m2 * (l2 * l2 + w * w) / 12;
  Eigen::Matrix2d A, J;
  A(0, 0) = I1 + m1 * l1 * l1 / 4 + I2 + m2 * (l1 * l1 + l2 * l2 / 4 + l1 * l2 * std::cos(q2));
  A(0, 1) = A(1, 0) = I2 + m2 * (l2 * l2 / 4 + l1 * l2 / 2 * std::cos(q2));
  A(1, 1) = I2 + m2 * l2 * l2 / 4;
  J << -l1 * std::sin(q1) - l2 * std::sin(q1 + q2), -l2 * std::sin(q1 + q2),
      l1 * std::cos(q1) + l2 * std::cos(q1 + q2), l2 * std::cos(q1 + q2);
  const Eigen::Matrix2d Lambda = J.inverse().transpose() * A * J.inverse();
  EXPECT_TRUE(matricesNear(matrix(j["Lambda"]), Lambda, 1e-13));
}

TEST(Cli, NegativeNumbersInBothOptionForms) {
  const Result a = run("inspect planar_3r --tip tip --q=-0.5,0.2,-1e-1 --task planar --json");
  const Result b = run("inspect planar_3r --tip tip --q -0.5,0.2,-1e-1 --task planar --json");
  ASSERT_EQ(a.code, 0) << a.err;
  ASSERT_EQ(b.code, 0) << b.err;
  EXPECT_EQ(a.out, b.out);
  EXPECT_DOUBLE_EQ(nlohmann::json::parse(a.out)["q"][0].get<double>(), -0.5);
}

TEST(Cli, SingularConfigurationPrintsNullsNeverNaN) {
  const Result r = run("inspect puma560 --tip link6 --q 0.3,-0.6,0.9,0.4,0,-0.2 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out.find("nan"), std::string::npos);
  EXPECT_EQ(r.out.find("NaN"), std::string::npos);
  EXPECT_EQ(r.out.find("inf"), std::string::npos);
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["singular"], true);
  for (const char* k : {"Lambda", "Lambda_eigenvalues", "Jbar", "mu", "p"}) EXPECT_TRUE(j[k].is_null()) << k;
  EXPECT_EQ(j["Lambda_inv_eigenvalues"].size(), 6u);
  const Result text = run("inspect puma560 --tip link6 --q 0.3,-0.6,0.9,0.4,0,-0.2");
  EXPECT_EQ(text.code, 0);
  EXPECT_NE(text.out.find("singular: yes"), std::string::npos);
  EXPECT_EQ(text.out.find("nan"), std::string::npos);
}

TEST(Cli, ExternalUrdfPath) {
  const Result r = run(std::string("inspect ") + systemsDirectory() +
                       "/models/panda.urdf --tip panda_link8 --point 0,0,0.1 --q 0,-0.785,0,-2.356,0,1.571,0.785 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["J"].size(), 6u);
}

TEST(Cli, InspectOrientationPrintsCoordinatesThatAgreeWithADirectRoute) {
  for (const char* rep : {"euler-zyz", "euler-zyx", "dcm", "quaternion", "rotvec"}) {
    const Result r = run(std::string("inspect panda --tip panda_link8 --point 0,0,0.1 ") +
                         "--q 0.1,-0.5,0.2,-2.0,0.3,1.9,0.5 --qdot 0.3,-0.2,0.1,0.4,-0.5,0.2,0.6 --json --orientation " + rep);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(r.out.find("nan"), std::string::npos);
    const auto j = nlohmann::json::parse(r.out);
    ASSERT_TRUE(j.contains("coordinates")) << rep;
    const auto& c = j["coordinates"];
    EXPECT_EQ(c["representation"], rep);
    EXPECT_EQ(c["representation_singular"], false) << rep;
    EXPECT_EQ(c["invariance"]["status"], "ok") << rep;
    // Independently of eq. (7): from the printed A and J = E J_o, Lambda = (J A^-1 J^T)^-1 for
    // the minimal sets; for the others Lambda (J A^-1 J^T) Lambda = Lambda (pseudo-inverse).
    const Eigen::MatrixXd A = matrix(j["A"]), Jx = matrix(c["J"]), L = matrix(c["Lambda"]);
    const Eigen::MatrixXd Linv = Jx * A.inverse() * Jx.transpose();
    if (Jx.rows() == 6) {
      EXPECT_TRUE(matricesNear(L, Linv.inverse(), 1e-9)) << rep;
    } else {
      EXPECT_TRUE(matricesNear(L * Linv * L, L, 1e-9)) << rep;
    }
    // And J = E J_o with the printed E and basic J.
    EXPECT_TRUE(matricesNear(Jx, matrix(c["E"]) * matrix(j["J"]), 1e-14)) << rep;
  }
}

TEST(Cli, InspectOrientationAtGimbalLockSaysSoWithoutNaN) {
  // The Panda's nominal pose points the flange straight down: ZYZ beta = pi.
  const Result r = run("inspect panda --tip panda_link8 --q 0,-0.785,0,-2.356,0,1.571,0.785 --json --orientation euler-zyz");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out.find("nan"), std::string::npos);
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["singular"], false);
  EXPECT_EQ(j["coordinates"]["representation_singular"], true);
  EXPECT_EQ(j["coordinates"]["invariance"]["status"], "representation-singular");
  for (const char* k : {"E", "J", "Lambda", "mu", "p", "xdot"}) EXPECT_TRUE(j["coordinates"][k].is_null()) << k;
  const Result text = run("inspect panda --tip panda_link8 --q 0,-0.785,0,-2.356,0,1.571,0.785 --orientation euler-zyz");
  EXPECT_NE(text.out.find("not defined at this representation singularity"), std::string::npos);
}

TEST(Cli, InvarianceSweepPassesOnTheSixAndSevenDofArms) {
  for (const char* args : {"invariance puma560 --tip link6 --samples 40",
                           "invariance panda --tip panda_link8 --point 0,0,0.1 --samples 40 --seed 7"}) {
    const Result text = run(args);
    ASSERT_EQ(text.code, 0) << text.out << text.err;
    EXPECT_NE(text.out.find("result: PASSED"), std::string::npos) << text.out;
    const Result r = run(std::string(args) + " --json");
    ASSERT_EQ(r.code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["passed"], true);
    EXPECT_EQ(j["configurations"], 45);
    ASSERT_EQ(j["representations"].size(), 5u);
    for (const auto& row : j["representations"]) {
      EXPECT_EQ(row["failed"], 0) << row["representation"];
      for (const auto& [name, check] : row["checks"].items())
        EXPECT_LE(check["worst_residual_over_tolerance"].get<double>(), 1.0) << row["representation"] << " " << name;
    }
  }
}

TEST(Cli, Theorem1SweepWritesCsvAndPasses) {
  const auto dir = std::filesystem::temp_directory_path() / ("opspace_theorem1_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  const Result r = run("theorem1 --samples 10 --seed 3 --out " + (dir / "run").string());
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("result: PASSED"), std::string::npos);
  std::ifstream csv(dir / "run" / "theorem1.csv");
  std::string line;
  int rows = 0;
  std::getline(csv, line);
  EXPECT_EQ(line.rfind("robot,sample,kind,n,m,", 0), 0u) << line;
  while (std::getline(csv, line)) {
    ++rows;
    EXPECT_EQ(line.find("nan"), std::string::npos) << line;
  }
  EXPECT_EQ(rows, 5 * 12);  // 5 robots x (10 random + 2 limit configurations)
  EXPECT_TRUE(std::filesystem::exists(dir / "run" / "uniqueness.csv"));
  EXPECT_EQ(nlohmann::json::parse(std::ifstream(dir / "run" / "manifest.json"))["passed"], true);
  std::filesystem::remove_all(dir);
}

TEST(Cli, Theorem2ChecksOneConfigurationAndSweepsEverySystem) {
  const Result one = run("theorem2 xy_on_xy --q 0.1,0.2,0.03,-0.04");
  ASSERT_EQ(one.code, 0) << one.err;
  EXPECT_NE(one.out.find("result: HOLDS"), std::string::npos) << one.out;
  EXPECT_NE(one.out.find("1.3"), std::string::npos) << one.out;  // mini carriages 0.8 + 0.5 kg along x
  const auto dir = std::filesystem::temp_directory_path() / ("opspace_theorem2_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  const Result r = run("theorem2 --samples 200 --seed 5 --quiet --out " + (dir / "run").string());
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("result: PASSED"), std::string::npos);
  std::ifstream summary(dir / "run" / "summary.csv");
  std::string line;
  std::getline(summary, line);
  EXPECT_EQ(line.rfind("system,samples,violations,", 0), 0u) << line;
  std::map<std::string, std::string> rows;
  while (std::getline(summary, line)) {
    EXPECT_EQ(line.find("nan"), std::string::npos) << line;
    rows[line.substr(0, line.find(','))] = line;
  }
  ASSERT_EQ(rows.size(), 4u);
  for (const auto& [name, row] : rows) {
    EXPECT_EQ(row.find(name + ",202,0,"), 0u) << row;  // 200 random + 2 limit configurations, no violation
    EXPECT_EQ(row.substr(row.rfind(',') + 1), name == "xy_on_xy" ? "yes" : "no") << row;  // equality only there
  }
  std::ifstream per(dir / "run" / "theorem2_planar_3r_on_3r.csv");
  int n = 0;
  while (std::getline(per, line)) ++n;
  EXPECT_EQ(n, 203);
  EXPECT_EQ(nlohmann::json::parse(std::ifstream(dir / "run" / "manifest.json"))["passed"], true);
  std::filesystem::remove_all(dir);
}

TEST(Cli, Theorem3SweepsEveryMultiArmSystem) {
  const auto dir = std::filesystem::temp_directory_path() / ("opspace_theorem3_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  const Result r = run("theorem3 --samples 20 --seed 4 --quiet --out " + (dir / "run").string());
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("result: PASSED"), std::string::npos);
  std::ifstream csv(dir / "run" / "theorem3.csv");
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line.rfind("system,sample,object_x,", 0), 0u) << line;
  int rows = 0;
  while (std::getline(csv, line)) {
    ++rows;
    EXPECT_EQ(line.find("nan"), std::string::npos) << line;
    EXPECT_EQ(line.substr(line.rfind(',') + 1), "yes") << line;
  }
  EXPECT_EQ(rows, 3 * 20);
  std::filesystem::remove_all(dir);
}

TEST(Cli, SingularitiesClassifiesAndSweeps) {
  const Result r = run("singularities puma560 --tip link6 --q 0.3,-0.6,0.9,0.4,0,-0.2 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out.find("nan"), std::string::npos);
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["rank"], 5);
  bool wrist_inside = false;
  for (const auto& f : j["analytic_factors"]) {
    if (f["name"] == "wrist") wrist_inside = f["inside"].get<bool>();
    else EXPECT_FALSE(f["inside"].get<bool>()) << f["name"];
  }
  EXPECT_TRUE(wrist_inside);
  EXPECT_TRUE(run("singularities panda --tip panda_link8 --q 0,-0.785,0,-2.356,0,1.571,0.785 --json").out.find(
                  "\"analytic_factors\": null") != std::string::npos);
  const auto dir = std::filesystem::temp_directory_path() / ("opspace_sweep_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  const Result sweep = run("singularities puma560 --tip link6 --q 0.3,-0.6,0.9,0.4,0.7,-0.2 --sweep-joint joint5 --from -0.5 "
                           "--to 0.5 --steps 11 --out " + (dir / "run").string());
  ASSERT_EQ(sweep.code, 0) << sweep.err;
  std::ifstream csv(dir / "run" / "singularity_sweep.csv");
  std::string line;
  int rows = 0;
  std::getline(csv, line);
  EXPECT_NE(line.find("s_wrist"), std::string::npos);
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, 11);
  // With --json, stdout is one JSON document naming what was written (no "wrote" line). The joint
  // by its 0-based index is the same joint as by its name.
  const Result sweep_json = run("singularities puma560 --tip link6 --q 0.3,-0.6,0.9,0.4,0.7,-0.2 --sweep-joint 4 --from -0.5 "
                                "--to 0.5 --steps 11 --json --out " + (dir / "json").string());
  ASSERT_EQ(sweep_json.code, 0) << sweep_json.err;
  const auto sj = nlohmann::json::parse(sweep_json.out);
  EXPECT_EQ(sj["rows"].get<int>(), 11);
  EXPECT_EQ(sj["sweep_joint"].get<std::string>(), "joint5");
  EXPECT_EQ(sj["sweep_index"].get<int>(), 4);
  {
    std::ifstream a(dir / "run" / "singularity_sweep.csv"), b(dir / "json" / "singularity_sweep.csv");
    const std::string ta((std::istreambuf_iterator<char>(a)), {}), tb((std::istreambuf_iterator<char>(b)), {});
    EXPECT_EQ(ta, tb);
  }
  EXPECT_TRUE(std::filesystem::exists(sj["csv"].get<std::string>()));
  EXPECT_EQ(sweep_json.out.find("wrote "), std::string::npos);
  std::filesystem::remove_all(dir);
}

struct BadInput {
  const char* name;
  std::string args;
  std::string message;
};
void PrintTo(const BadInput& b, std::ostream* os) { *os << b.args; }

class CliBadInput : public ::testing::TestWithParam<BadInput> {};

TEST_P(CliBadInput, ExitsTwoWithAClearMessage) {
  const BadInput c = GetParam();
  const Result r = run(c.args);
  EXPECT_EQ(r.code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

INSTANTIATE_TEST_SUITE_P(
    All, CliBadInput,
    ::testing::Values(
        BadInput{"WrongQLength", "inspect puma560 --tip link6 --q 0,0,0", "--q has 3 values; puma560 has 6"},
        BadInput{"WrongQdotLength", "inspect planar_2r --tip tip --q 0,1 --qdot 1", "--qdot has 1 values"},
        BadInput{"UnknownLink", "inspect puma560 --tip hand --q 0,0,0,0,0,0", "--tip: unknown link 'hand'"},
        BadInput{"NaN", "inspect planar_2r --tip tip --q 0,nan", "--q: value 2 ('nan') is not finite"},
        BadInput{"Unparsable", "inspect planar_2r --tip tip --q 0,1x", "--q: value 2 ('1x') is not a number"},
        BadInput{"EmptyValue", "inspect planar_2r --tip tip --q 0,,1", "--q: value 2 ('') is not a number"},
        BadInput{"BadPoint", "inspect planar_2r --tip tip --q 0,1 --point 1,2", "--point needs 3 values"},
        BadInput{"BadGravity", "inspect planar_2r --tip tip --q 0,1 --gravity 0,0", "--gravity needs 3 values"},
        BadInput{"BadTask", "inspect planar_2r --tip tip --q 0,1 --task sideways", "unknown task 'sideways'"},
        BadInput{"BadPolicy", "inspect planar_2r --tip tip --q 0,1 --singular-policy ignore", "unknown singularity policy"},
        BadInput{"UnknownRobot", "inspect r2d2 --tip tip --q 0", "'r2d2' is neither a shipped robot"},
        BadInput{"MissingTip", "inspect planar_2r --q 0,1", "--tip is required"},
        BadInput{"UnknownOption", "inspect planar_2r --tip tip --q 0,1 --speed 3", "--speed"},
        BadInput{"NoSubcommand", "", "subcommand"},
        BadInput{"BadOrientation", "inspect puma560 --tip link6 --q 0,0,0,0,0,0 --orientation euler-xyz",
                 "--orientation: unknown orientation representation 'euler-xyz'"},
        BadInput{"OrientationWithoutRotationRows",
                 "inspect puma560 --tip link6 --q 0,0,0,0,0,0 --task position --orientation quaternion",
                 "--orientation needs a task with the rotation rows wx,wy,wz"},
        BadInput{"InvarianceZeroSamples", "invariance puma560 --tip link6 --samples 0", "--samples must be in"},
        BadInput{"InvarianceBadSeed", "invariance puma560 --tip link6 --seed -3", "--seed must be in"},
        BadInput{"InvariancePositionTask", "invariance puma560 --tip link6 --task position",
                 "invariance needs a task with the rotation rows"},
        BadInput{"InvarianceUnknownTip", "invariance puma560 --tip hand", "--tip: unknown link 'hand'"},
        BadInput{"Theorem1ZeroSamples", "theorem1 --samples 0", "--samples must be in"},
        BadInput{"Theorem1BadSeed", "theorem1 --seed -1", "--seed must be in"},
        BadInput{"SweepWithoutOut", "singularities puma560 --tip link6 --q 0,0,0,0,0,0 --sweep-joint joint5 --from 0 --to 1",
                 "--sweep-joint needs --out DIR"},
        BadInput{"SweepBadJoint", "singularities puma560 --tip link6 --q 0,0,0,0,0,0 --sweep-joint 6 --from 0 --to 1 --out x",
                 "--sweep-joint: index 6 is beyond the last coordinate (0-based: 0 joint1, 1 joint2"},
        BadInput{"SweepUnknownJoint", "singularities puma560 --tip link6 --q 0,0,0,0,0,0 --sweep-joint elbow --from 0 --to 1 --out x",
                 "--sweep-joint: 'elbow' is neither a coordinate name nor a 0-based index (0 joint1"},
        BadInput{"SingularitiesBadEta", "singularities puma560 --tip link6 --q 0,0,0,0,0,0 --eta -1", "--eta must be positive"},
        BadInput{"Theorem2UnknownSystem", "theorem2 r2d2_on_r2d2", "'r2d2_on_r2d2' is not a shipped macro/mini system"},
        BadInput{"Theorem2WrongQLength", "theorem2 xy_on_xy --q 0,0", "--q has 2 values; xy_on_xy has 4 coordinates"},
        BadInput{"Theorem2QTwoSystems", "theorem2 xy_on_xy planar_3r_on_xy --q 0,0,0,0", "--q needs exactly one system"},
        BadInput{"Theorem2NegativeSamples", "theorem2 --samples -5", "--samples must be in"},
        BadInput{"Theorem2NoSystem", "theorem2", "give one system"},
        BadInput{"Theorem2NaNQ", "theorem2 xy_on_xy --q 0,nan,0,0", "--q: value 2 ('nan') is not finite"},
        BadInput{"Theorem3UnknownSystem", "theorem3 four_arms", "'four_arms' is not a shipped multi-arm system"},
        BadInput{"Theorem3ZeroSamples", "theorem3 --samples 0", "--samples must be in"}),
    [](const auto& p) { return std::string(p.param.name); });

TEST(Cli, BadUrdfFileIsNamed) {
  const auto dir = std::filesystem::temp_directory_path() / ("opspace_cli_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto path = dir / "broken.urdf";
  std::ofstream(path) << "<robot name=\"r\"><link name=\"a\"><joint></robot>";
  const Result r = run("inspect " + path.string() + " --tip a --q 0");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find(path.string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("malformed XML"), std::string::npos) << r.err;
  std::filesystem::remove_all(dir);
}

// --json on summary and the theorem commands: stdout is one JSON document (no table text), no
// NaN anywhere, and the numbers are those of an independent route: the summary's eigenvalues of
// Lambda against the Model API in this process, Theorem 2's effective masses against the closed
// form of the prismatic system, Theorems 1 and 3 against their pass criteria.
TEST(Cli, JsonOnSummaryAndTheoremsCarriesTheNumbers) {
  const Result s = run("summary --json");
  ASSERT_EQ(s.code, 0) << s.err;
  EXPECT_EQ(s.out.find("nan"), std::string::npos);
  const auto sj = nlohmann::json::parse(s.out);
  EXPECT_EQ(sj["command"], "summary");
  ASSERT_EQ(sj["robots"].size(), loadShippedRobots().size());
  for (const auto& row : sj["robots"]) {
    const ShippedRobot r = findShippedRobot(row["robot"].get<std::string>());
    const Model model = shippedModel(r.name);
    Data data(model);
    Eigen::VectorXd qdot(model.nv());
    for (Eigen::Index i = 0; i < qdot.size(); ++i) qdot(i) = i % 2 ? -0.5 : 0.5;  // the summary's velocity
    compute(model, data, r.nominal_q, qdot);
    const OperationalSpaceModel& osm = data.result();
    ASSERT_FALSE(osm.singular) << r.name;
    const Eigen::VectorXd& eig = *osm.Lambda_eigenvalues;
    EXPECT_NEAR(row["Lambda_eig_min"].get<double>(), eig(0), 1e-12 * eig.maxCoeff()) << r.name;
    EXPECT_NEAR(row["Lambda_eig_max"].get<double>(), eig(eig.size() - 1), 1e-12 * eig.maxCoeff()) << r.name;
    EXPECT_LT(row["J_Ainv_NT"].get<double>(), 1e-9) << r.name;
  }

  const Result t1 = run("theorem1 --samples 4 --seed 7 --json");
  ASSERT_EQ(t1.code, 0) << t1.err;
  const auto j1 = nlohmann::json::parse(t1.out);
  EXPECT_EQ(j1["passed"], true);
  for (const auto& row : j1["robots"]) {
    EXPECT_EQ(row["passed"].get<int>() + row["singular"].get<int>(), 6) << row;  // 4 random + 2 limit configurations
    EXPECT_LT(row["max_eq20_Jbar"].get<double>(), 1e-9) << row;
    if (row["n"] > row["m"])
      EXPECT_GT(row["min_eq20_pseudo_inverse"].get<double>(), 1e-6) << row;  // J+ leaks on a redundant arm
    else
      EXPECT_TRUE(row["min_eq20_pseudo_inverse"].is_null()) << row;  // n = m: J^-1 is the only inverse
  }

  // xy_on_xy: the mini's x carriage carries its y carriage (0.8 + 0.5 kg along x, 0.5 kg along y),
  // and a purely prismatic mini isolates the effector from the macro (equality in eq. 29).
  const Result t2 = run("theorem2 xy_on_xy --q 0.1,0.2,0.03,-0.04 --json");
  ASSERT_EQ(t2.code, 0) << t2.err;
  const auto j2 = nlohmann::json::parse(t2.out);
  EXPECT_EQ(j2["holds"], true);
  for (const char* key : {"lambda_combined", "lambda_mini"}) {
    EXPECT_NEAR(j2[key][0].get<double>(), 1.3, 1e-12) << key;
    EXPECT_NEAR(j2[key][1].get<double>(), 0.5, 1e-12) << key;
  }
  EXPECT_LT(j2["free_mini_jacobian_norm"].get<double>(), 1e-12);

  const Result t3 = run("theorem3 two_planar_3r --samples 3 --seed 4 --quiet --json");
  ASSERT_EQ(t3.code, 0) << t3.err;
  const auto j3 = nlohmann::json::parse(t3.out);
  ASSERT_EQ(j3["systems"].size(), 1u);
  EXPECT_EQ(j3["systems"][0]["passed"].get<int>() + j3["systems"][0]["unreached"].get<int>(), 3);
  EXPECT_LT(j3["systems"][0]["max_lambda_error"].get<double>(), 1e-9);
}

TEST(Cli, SummaryWritesCsvAndManifestAndRefusesToOverwrite) {
  const auto dir = std::filesystem::temp_directory_path() / ("opspace_summary_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  const auto out = dir / "run1";
  const Result r = run("summary --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_TRUE(std::filesystem::exists(out / "summary.csv"));
  ASSERT_TRUE(std::filesystem::exists(out / "manifest.json"));
  std::ifstream csv(out / "summary.csv");
  std::string header, line;
  std::getline(csv, header);
  int rows = 0;
  while (std::getline(csv, line)) {
    ++rows;
    EXPECT_EQ(line.find("nan"), std::string::npos) << line;
  }
  EXPECT_EQ(rows, 5);
  const auto manifest = nlohmann::json::parse(std::ifstream(out / "manifest.json"));
  EXPECT_EQ(manifest["inputs"].size(), 5u);
  EXPECT_TRUE(manifest.contains("opspace_version"));
  const Result again = run("summary --out " + out.string());
  EXPECT_EQ(again.code, 2);
  EXPECT_NE(again.err.find("already exists"), std::string::npos) << again.err;
  for (const auto& e : std::filesystem::directory_iterator(dir))  // no staging folder left behind
    EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos) << e.path();
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace opspace::test
