// Robots and systems of the user's own (issue #20): a registry file (--systems FILE.toml, a spec's
// or a scenario's `systems` key), the one-shot forms (theorem1 --urdf, theorem2 --urdf
// --mini-first-joint, theorem3 --object-pose), and ROS-style descriptions whose root is `world`.
// The fixtures are tests/data/user_systems (docs/systems.md walks through them). Each claim is
// checked against a second route: the registry's two-file composition against the same system
// written as one file and split at a joint, the printed parts of Theorem 3 summed here, a study
// split in shards and merged against one run.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <unistd.h>

#include <opspace/errors.hpp>
#include <opspace/systems/system_registry.hpp>

#include "support/cli_runner.hpp"
#include "support/matrix_compare.hpp"

namespace opspace::test {
namespace {

namespace fs = std::filesystem;

const std::string kData = std::string(OPSPACE_TEST_DATA) + "/user_systems";
const std::string kRegistry = kData + "/my_systems.toml";

CliResult run(const std::string& args) { return runCli(OPSPACE_CLI, args); }

nlohmann::json runJson(const std::string& args, int expected_code = 0) {
  const CliResult r = run(args);
  EXPECT_EQ(r.code, expected_code) << args << "\n" << r.err;
  return nlohmann::json::parse(r.out.empty() ? "{}" : r.out);
}

Eigen::VectorXd vec(const nlohmann::json& j) {
  Eigen::VectorXd v(static_cast<Eigen::Index>(j.size()));
  for (size_t i = 0; i < j.size(); ++i) v(static_cast<Eigen::Index>(i)) = j[i].is_null() ? std::numeric_limits<double>::quiet_NaN() : j[i].get<double>();
  return v;
}

struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& tag)
      : path(fs::temp_directory_path() / ("opspace_user_systems_" + std::to_string(::getpid()) + "_" + tag)) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  fs::path write(const std::string& name, const std::string& text) const {
    std::ofstream(path / name) << text;
    return path / name;
  }
};

// --- the registry (library) ---

TEST(SystemRegistry, AUserFileAddsOneEntryOfEachKind) {
  const SystemRegistry shipped = SystemRegistry::shipped();
  const SystemRegistry reg = SystemRegistry::withFiles({kRegistry});
  EXPECT_EQ(reg.robots().size(), shipped.robots().size() + 1);
  EXPECT_EQ(reg.macroMiniSystems().size(), shipped.macroMiniSystems().size() + 1);
  EXPECT_EQ(reg.multiArmSystems().size(), shipped.multiArmSystems().size() + 1);
  EXPECT_EQ(reg.robots().back().name, "my_ros_arm");
  ASSERT_EQ(reg.userRobots().size(), 1u);
  EXPECT_EQ(reg.userRobots()[0].name, "my_ros_arm");
  EXPECT_EQ(reg.userMacroMiniSystems().at(0).name, "ros_arm_on_xy_base");
  EXPECT_EQ(reg.userMultiArmSystems().at(0).name, "two_ros_arms");
  EXPECT_TRUE(shipped.userRobots().empty());
  EXPECT_EQ(reg.macroMini("ros_arm_on_xy_base").spec.mount_link, "carriage_y");
  EXPECT_EQ(reg.multiArm("two_ros_arms").spec.arms.size(), 2u);
  EXPECT_TRUE(fs::path(reg.robot("my_ros_arm").urdf_path).is_absolute());
  ASSERT_EQ(reg.userFiles().size(), 1u);
  EXPECT_TRUE(fs::equivalent(reg.userFiles().front(), kRegistry));
  // The same file twice is read once.
  SystemRegistry twice = reg;
  twice.addFile(kRegistry);
  EXPECT_EQ(twice.robots().size(), reg.robots().size());
  // Shipped names still resolve, and an unknown name lists both.
  EXPECT_EQ(reg.macroMini("planar_3r_on_3r").name, "planar_3r_on_3r");
  try {
    (void)reg.macroMini("nope");
    FAIL() << "no error";
  } catch (const BadInput& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("'nope' is not a macro/mini system shipped or in"), std::string::npos) << m;
    EXPECT_NE(m.find("ros_arm_on_xy_base"), std::string::npos) << m;
    EXPECT_NE(m.find("planar_3r_on_3r"), std::string::npos) << m;
  }
}

TEST(SystemRegistry, BadFilesAreNamedWithTheirLine) {
  const TempDir dir("bad_registry");
  fs::copy(kData + "/ros_planar_arm.urdf", dir.path / "ros_planar_arm.urdf");
  struct Case {
    std::string text, words;
  };
  const std::vector<Case> cases = {
      {"[panda]\nurdf = \"ros_planar_arm.urdf\"\ntip = \"tip\"\nnominal_q = [0, 0, 0]\n",
       "bad.toml:1: [panda]: the name 'panda' is already registered"},
      {"[thing]\ncolour = \"red\"\n", "bad.toml:1: [thing]: of no known kind"},
      {"[both]\nurdf = \"ros_planar_arm.urdf\"\nmacro = \"x.urdf\"\n", "[both]: mixes the keys of different kinds"},
      {"[arm]\nurdf = \"missing.urdf\"\ntip = \"tip\"\nnominal_q = [0]\n", "bad.toml:2: [arm] urdf: '"},
      {"[arm]\nurdf = \"ros_planar_arm.urdf\"\ntip = \"tip\"\nnominal_q = [0, 0, 0]\ntask = \"sideways\"\n",
       "bad.toml:5: [arm] task:"},
      {"", "bad.toml:1: top level: no entries"},
      {"[arm\n", "bad.toml:1: TOML syntax"},
  };
  for (const auto& c : cases) {
    const fs::path f = dir.write("bad.toml", c.text);
    SystemRegistry reg = SystemRegistry::shipped();
    const size_t before = reg.robots().size();
    try {
      reg.addFile(f.string());
      ADD_FAILURE() << "no error for:\n" << c.text;
    } catch (const BadInput& e) {
      EXPECT_NE(std::string(e.what()).find(c.words), std::string::npos) << e.what();
    }
    EXPECT_EQ(reg.robots().size(), before) << "a bad file left entries behind";
  }
  EXPECT_THROW(SystemRegistry::withFiles({(dir.path / "none.toml").string()}), BadInput);
}

// --- theorem2: the registry route against the one-file route ---

// The user's macro/mini system, composed from two files by the registry, against the same
// system written as one file and split at its mini's first joint: every number agrees, and the
// split is checked against the file loaded whole.
TEST(UserSystems, Theorem2RegistryAndSplitFileAgree) {
  const std::string q = "--q=0.2,-0.3,0.3,0.6,-0.4";
  const auto a = runJson("theorem2 --systems " + kRegistry + " ros_arm_on_xy_base " + q + " --json");
  const auto b = runJson("theorem2 --urdf " + kData + "/xy_base_with_arm.urdf --mini-first-joint j1 --tip tip --task planar " +
                         q + " --json");
  for (const char* key : {"lambda_combined", "lambda_mini", "relative_margin"})
    EXPECT_TRUE(matricesNear(vec(a[key]), vec(b[key]), 1e-12, 1e-14)) << key;
  EXPECT_TRUE(a["holds"].get<bool>());
  EXPECT_TRUE(b["passed"].get<bool>());
  EXPECT_LE(b["split"]["A_residual"].get<double>(), 1e-12);
  EXPECT_LE(b["split"]["J_residual"].get<double>(), 1e-12);
  // The prismatic macro under a revolute mini: the mini's inertia is not the whole story (a
  // strict margin somewhere), and the JSON carries the effective masses per axis.
  EXPECT_GT(vec(a["relative_margin"]).maxCoeff(), 1e-3);
  ASSERT_EQ(a["effective_masses"].size(), 3u);
  EXPECT_EQ(a["effective_masses"][2]["axis"], "wz");
  for (const auto& m : a["effective_masses"])
    EXPECT_LE(m["combined"].get<double>(), m["mini_alone"].get<double>() * (1 + 1e-12));  // eq. 29 along an axis
  EXPECT_EQ(a["coordinates"].size(), 5u);
  // A different split (the mini starting one joint later) is a different system: the split
  // check would not hide a wrong cut.
  const CliResult later = run("theorem2 --urdf " + kData + "/xy_base_with_arm.urdf --mini-first-joint j2 --tip tip --task planar " +
                              q + " --json");
  ASSERT_FALSE(later.out.empty()) << later.err;
  const auto c = nlohmann::json::parse(later.out);
  EXPECT_TRUE(c["split"]["passed"].get<bool>());
  EXPECT_FALSE(matricesNear(vec(a["lambda_mini"]), vec(c["lambda_mini"]), 1e-6, 1e-9));
}

// A macro joint written after the mini in the file (a branch of the base): the composed order
// differs from the file's, --q is taken in the file's order, and the split still reproduces the
// file loaded whole.
TEST(UserSystems, Theorem2SplitOfABranchedMacroMapsTheFilesOrder) {
  const TempDir dir("branched");
  std::ifstream in(kData + "/xy_base_with_arm.urdf");
  std::string text((std::istreambuf_iterator<char>(in)), {});
  text.replace(text.rfind("</robot>"), 8, R"(<link name="mast"><inertial><origin xyz="0 0 0.2"/><mass value="3"/>
<inertia ixx="0.05" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.01"/></inertial></link>
<joint name="mast_joint" type="revolute"><parent link="carriage_x"/><child link="mast"/><origin xyz="0 0.1 0"/>
<axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="10" velocity="1"/></joint>
</robot>
)");
  const fs::path urdf = dir.write("branched.urdf", text);
  const auto j = runJson("theorem2 --urdf " + urdf.string() + " --mini-first-joint j1 --tip tip --task planar " +
                         "--q=0.11,0.22,0.33,0.44,0.55,0.66 --json");
  ASSERT_TRUE(j["passed"].get<bool>()) << j.dump();
  EXPECT_LE(j["split"]["A_residual"].get<double>(), 1e-12);
  const std::vector<std::string> names = j["coordinates"];
  const std::vector<std::string> expected = {"macro/x_joint", "macro/y_joint", "macro/mast_joint", "mini/j1", "mini/j2", "mini/j3"};
  EXPECT_EQ(names, expected);
  // File order x, y, j1, j2, j3, mast_joint -> composed order x, y, mast_joint, j1, j2, j3.
  EXPECT_TRUE(matricesNear(vec(j["q"]), (Eigen::VectorXd(6) << 0.11, 0.22, 0.66, 0.33, 0.44, 0.55).finished(), 0, 0));
}

// The shipped planar pair as one 6R file (tests/data) split at joint4 gives the shipped
// registry entry's numbers (composed from macro_planar_3r.urdf and mini_planar_3r.urdf).
TEST(UserSystems, Theorem2SplitOfTheShippedPairMatchesItsRegistryEntry) {
  const std::string q = "--q=0.3,0.9,0.6,0.4,0.8,0.6";
  const auto a = runJson("theorem2 planar_3r_on_3r " + q + " --json");
  const auto b = runJson("theorem2 --urdf " + std::string(OPSPACE_TEST_DATA) +
                         "/planar_3r_on_3r.urdf --mini-first-joint joint4 --tip tip --task planar " + q + " --json");
  for (const char* key : {"lambda_combined", "lambda_mini", "relative_margin"})
    EXPECT_TRUE(matricesNear(vec(a[key]), vec(b[key]), 1e-10, 1e-12)) << key;
  EXPECT_EQ(b["coordinates"][3], "mini/joint4");
}

// --- theorem3: one pose, every part printed, summed here ---

TEST(UserSystems, Theorem3ObjectPosePartsAddUpToTheConstrainedDynamics) {
  const auto j = runJson("theorem3 --systems " + kRegistry + " two_ros_arms --object-pose=0.62,0.03,0,0,0,0.1 --json");
  ASSERT_TRUE(j["passed"].get<bool>()) << j.dump();
  const Eigen::MatrixXd L_obj = jsonMatrix(j["object"]["Lambda"]);
  Eigen::MatrixXd sum = L_obj;
  Eigen::VectorXd mu = vec(j["object"]["mu"]), p = vec(j["object"]["p"]);
  ASSERT_EQ(j["arms"].size(), 2u);
  for (const auto& arm : j["arms"]) {
    sum += jsonMatrix(arm["Lambda"]);
    mu += vec(arm["mu"]);
    p += vec(arm["p"]);
  }
  const Eigen::MatrixXd L_con = jsonMatrix(j["constrained"]["Lambda"]);
  EXPECT_TRUE(matricesNear(sum, jsonMatrix(j["sum"]["Lambda"]), 1e-12, 1e-12));
  EXPECT_TRUE(matricesNear(sum, L_con, 1e-9, 1e-9));
  EXPECT_TRUE(matricesNear(mu, vec(j["constrained"]["mu"]), 1e-9, 1e-9));
  EXPECT_TRUE(matricesNear(p, vec(j["constrained"]["p"]), 1e-9, 1e-9));
  // Each arm matters: the sum without one arm is far from the closed chain.
  const Eigen::MatrixXd without = sum - jsonMatrix(j["arms"][0]["Lambda"]);
  EXPECT_GT((without - L_con).cwiseAbs().maxCoeff(), 1e-2 * L_con.cwiseAbs().maxCoeff());
  EXPECT_EQ(vec(j["object_pose"]).size(), 6);
}

// ROS-style arms (root link `world`) compose into a closed chain; the sweep holds.
TEST(UserSystems, Theorem3SweepOfArmsWithWorldRoots) {
  const auto j = runJson("theorem3 --systems " + kRegistry + " --samples 6 --quiet --json");
  ASSERT_EQ(j["systems"].size(), 1u);  // --systems without names: the user's systems only
  const auto& s = j["systems"][0];
  EXPECT_EQ(s["system"], "two_ros_arms");
  EXPECT_GE(s["passed"].get<int>(), 3);
  EXPECT_EQ(s["passed"].get<int>() + s["unreached"].get<int>(), 6);
  EXPECT_TRUE(j["passed"].get<bool>());
}

// --- theorem1: the one-shot form is the registry's robot ---

TEST(UserSystems, Theorem1OneShotEqualsTheRegistryRobot) {
  const auto a = runJson("theorem1 --systems " + kRegistry + " --samples 8 --json");
  const auto b = runJson("theorem1 --urdf " + kData + "/ros_planar_arm.urdf --tip tip --task planar --samples 8 --json");
  ASSERT_EQ(a["robots"].size(), 1u);
  ASSERT_EQ(b["robots"].size(), 1u);
  EXPECT_EQ(a["robots"][0]["robot"], "my_ros_arm");
  EXPECT_EQ(b["robots"][0]["robot"], "ros_planar_arm");
  for (const char* key : {"max_J_Jbar_minus_I", "max_eq20_Jbar", "max_minimum_energy"})
    EXPECT_EQ(a["robots"][0][key], b["robots"][0][key]) << key;
  EXPECT_EQ(a["robots"][0]["n"], 3);
  EXPECT_EQ(a["robots"][0]["passed"], 10);
  EXPECT_TRUE(b["passed"].get<bool>());
}

// --- study: a spec naming its registry, in two shards merged elsewhere, equals one run ---

TEST(UserSystems, StudyOfAUserSystemShardsMergeAndRecordTheRegistry) {
  const TempDir dir("study");
  for (const char* f : {"my_systems.toml", "ros_planar_arm.urdf", "xy_base.urdf"}) fs::copy(kData + "/" + f, dir.path / f);
  const fs::path spec = dir.write("spec.toml", R"([study]
name = "user_margins"
seed = 7
chunk = 10

[system]
type = "macro-mini"
system = "ros_arm_on_xy_base"
systems = "my_systems.toml"

[sweep]
method = "random"
samples = 40

[record]
quantities = ["theorem2_margin"]
)");
  const std::string common = " --no-plots --quiet --out-root " + (dir.path / "out").string();
  const CliResult one = run("study run " + spec.string() + common + " --run-id one");
  ASSERT_EQ(one.code, 0) << one.err;
  for (const char* k : {"1/2", "2/2"}) {
    const CliResult s = run("study run " + spec.string() + common + " --shard " + k + " --run-id shard" + std::string(1, k[0]));
    ASSERT_EQ(s.code, 0) << s.err;
  }
  const fs::path root = dir.path / "out" / "user_margins";
  // The merge reads the shards' copy of the spec, from another folder: the registry and its
  // relative path are found through the manifest.
  const CliResult merged = runCli("/bin/sh", "-c " + shellQuote("cd / && " + shellQuote(OPSPACE_CLI) + " study merge --no-plots --quiet --out " +
                                                                  shellQuote((root / "merged").string()) + " " +
                                                                  shellQuote((root / "shard1").string()) + " " +
                                                                  shellQuote((root / "shard2").string())));
  ASSERT_EQ(merged.code, 0) << merged.err;
  const Csv a = readCsv((root / "one" / "samples.csv").string()), b = readCsv((root / "merged" / "samples.csv").string());
  EXPECT_EQ(a.rows.size(), 40u);
  EXPECT_EQ(a.header, b.header);
  EXPECT_EQ(a.rows, b.rows);
  std::ifstream in(root / "one" / "manifest.json");
  const nlohmann::json m = nlohmann::json::parse(in);
  ASSERT_EQ(m["inputs"]["systems_files"].size(), 1u);
  EXPECT_TRUE(fs::equivalent(m["inputs"]["systems_files"][0]["file"].get<std::string>(), dir.path / "my_systems.toml"));
  EXPECT_EQ(m["inputs"]["systems_files"][0]["fnv1a64"].get<std::string>().size(), 16u);
  // Every margin is within [0, 1] (Theorem 2 holds at every sample).
  for (double w : a.values("worst_margin")) EXPECT_GE(w, -1e-9);
  for (double h : a.values("holds")) EXPECT_EQ(h, 1.0);
  // The same spec without its systems key, the registry given by --systems instead: same rows.
  std::string text;
  {
    std::ifstream s(spec);
    text.assign(std::istreambuf_iterator<char>(s), {});
  }
  text.replace(text.find("systems = \"my_systems.toml\"\n"), std::string("systems = \"my_systems.toml\"\n").size(), "");
  const fs::path spec2 = dir.write("spec2.toml", text);
  const CliResult via = run("study run " + spec2.string() + " --systems " + (dir.path / "my_systems.toml").string() + common +
                            " --run-id via");
  ASSERT_EQ(via.code, 0) << via.err;
  EXPECT_EQ(readCsv((root / "via" / "samples.csv").string()).rows, a.rows);
  // Without the registry the name is unknown: exit 2, the names listed.
  const CliResult unknown = run("study run " + spec2.string() + common + " --run-id none");
  EXPECT_EQ(unknown.code, 2);
  EXPECT_NE(unknown.err.find("'ros_arm_on_xy_base' is not a shipped macro/mini system"), std::string::npos) << unknown.err;
  EXPECT_FALSE(fs::exists(root / "none"));
}

// --- study ranges from real descriptions' limits ---

// A mobile base's placeholder travel (+-999999 m) and a joint with zero-width limits are not
// ranges to sweep: exit 2 asking for [sweep.ranges]; a revolute joint of more than a turn is
// swept over [-pi, pi] with a warning on stderr and in the manifest; an explicit range is taken.
TEST(UserSystems, StudyRangesFromPlaceholderLimitsAreRefusedOrClamped) {
  const TempDir dir("ranges");
  auto link = [](const std::string& n) {
    return "<link name=\"" + n + "\"><inertial><mass value=\"1\"/><inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"/></inertial></link>\n";
  };
  auto joint = [](const std::string& n, const std::string& type, const std::string& p, const std::string& c, const std::string& axis,
                  const std::string& lo, const std::string& hi) {
    return "<joint name=\"" + n + "\" type=\"" + type + "\"><parent link=\"" + p + "\"/><child link=\"" + c +
           "\"/><origin xyz=\"0.3 0 0\"/><axis xyz=\"" + axis + "\"/><limit lower=\"" + lo + "\" upper=\"" + hi +
           "\" effort=\"10\" velocity=\"1\"/></joint>\n";
  };
  dir.write("base.urdf", "<robot name=\"base\"><link name=\"world\"/>" + link("cart") + link("arm") + link("hand") +
                             joint("x", "prismatic", "world", "cart", "1 0 0", "-999999", "999999") +
                             joint("turn", "revolute", "cart", "arm", "0 0 1", "-6.5", "6.5") +
                             joint("wrist", "revolute", "arm", "hand", "0 1 0", "0", "7") + "</robot>\n");
  dir.write("stuck.urdf", "<robot name=\"stuck\"><link name=\"world\"/>" + link("a") + link("b") +
                              joint("j1", "revolute", "world", "a", "0 0 1", "-1", "1") +
                              joint("j2", "revolute", "a", "b", "0 0 1", "0", "0") + "</robot>\n");
  auto spec = [&](const std::string& urdf, const std::string& ranges) {
    return dir.write("spec.toml", "[study]\nname = \"r\"\n\n[system]\ntype = \"arm\"\nrobot = \"" + urdf +
                                      "\"\ntip = \"arm\"\ntask = \"position\"\n\n[sweep]\nmethod = \"random\"\nsamples = 40\n" +
                                      ranges + "\n[record]\nquantities = [\"lambda_eigenvalues\"]\n");
  };
  const std::string common = " --no-plots --quiet --out-root " + (dir.path / "out").string();
  const CliResult placeholder = run("study run " + spec("base.urdf", "").string() + common);
  EXPECT_EQ(placeholder.code, 2);
  EXPECT_NE(placeholder.err.find("[sweep] coordinate 'x': its joint limits [-999999.000000, 999999.000000] m look like placeholders"),
            std::string::npos) << placeholder.err;
  EXPECT_NE(placeholder.err.find("[sweep.ranges] x = [lo, hi]"), std::string::npos) << placeholder.err;
  EXPECT_FALSE(fs::exists(dir.path / "out"));
  std::string stuck_spec;
  {
    std::ifstream in(spec("stuck.urdf", ""));
    stuck_spec.assign(std::istreambuf_iterator<char>(in), {});
  }
  stuck_spec.replace(stuck_spec.find("tip = \"arm\""), 11, "tip = \"b\"");
  dir.write("spec.toml", stuck_spec);
  const CliResult zero = run("study run " + (dir.path / "spec.toml").string() + common);
  EXPECT_EQ(zero.code, 2);
  EXPECT_NE(zero.err.find("[sweep] coordinate 'j2': its joint limits [0.000000, 0.000000] have zero width"), std::string::npos)
      << zero.err;
  // With the travel given, the revolute joint's two turns are clamped to one, with a warning.
  const CliResult ok = run("study run " + spec("base.urdf", "[sweep.ranges]\nx = [-2.0, 2.0]\n").string() + common + " --run-id ok");
  ASSERT_EQ(ok.code, 0) << ok.err;
  EXPECT_NE(ok.err.find("opspace: warning: [sweep] coordinate 'turn': its joint limits [-6.5, 6.5] rad span more than a "
                        "turn; swept over one turn, [-3.14159, 3.14159], instead"),
            std::string::npos) << ok.err;
  // Limits that do not hold [-pi, pi]: one turn from the lower limit, still within the limits.
  EXPECT_NE(ok.err.find("[sweep] coordinate 'wrist': its joint limits [0, 7] rad span more than a turn; swept over one turn, "
                        "[0, 6.28319], instead"),
            std::string::npos) << ok.err;
  const fs::path folder = dir.path / "out" / "r" / "ok";
  const Csv rows = readCsv((folder / "samples.csv").string());
  for (double t : rows.values("q_turn")) {
    EXPECT_GE(t, -M_PI);
    EXPECT_LE(t, M_PI);
  }
  for (double x : rows.values("q_x")) EXPECT_LE(std::abs(x), 2.0);
  double wrist_min = 1e9, wrist_max = -1e9;
  for (double w : rows.values("q_wrist")) wrist_min = std::min(wrist_min, w), wrist_max = std::max(wrist_max, w);
  EXPECT_GE(wrist_min, 0.0);
  EXPECT_LE(wrist_max, 2 * M_PI);
  EXPECT_GT(wrist_max, M_PI);  // the upper half of the turn is swept too
  std::ifstream in(folder / "manifest.json");
  const nlohmann::json m = nlohmann::json::parse(in);
  ASSERT_EQ(m["warnings"].size(), 2u);
  EXPECT_NE(m["warnings"][0].get<std::string>().find("'turn'"), std::string::npos);
}

// The ellipse plot of any arm: the Panda's 3-D ellipsoids cut by the plane the spec names.
TEST(UserSystems, EllipsePlotInTheSpecsPlane) {
  const TempDir dir("ellipses");
  const fs::path spec = dir.write("spec.toml", R"([study]
name = "panda_top"
plot = "ellipses"
plot_plane = "x-y"

[system]
type = "arm"
robot = "panda"
tip = "panda_link8"
task = "position"

[sweep]
method = "grid"
points = 4
coordinates = ["panda_joint1", "panda_joint2"]

[record]
quantities = ["tip_position", "ellipsoid_axes", "condition_number"]
)");
  const CliResult r = run("study run " + spec.string() + " --quiet --out " + (dir.path / "run").string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_GT(fs::file_size(dir.path / "run" / "panda_top.png"), 10000u);
}

// --- inspect: what it used, said ---

// q outside the joint limits is computed, with a warning naming the coordinate; a floating
// joint's quaternion of norm 2 is normalised and echoed as used (the numbers are those of the
// unit quaternion), and the kernel route falls back to Simbody for the floating joint.
TEST(UserSystems, InspectSaysWhatItUsed) {
  const CliResult out = run("inspect panda --tip panda_link8 --q 0,0,0,-0.01,0,1,0 --json");
  ASSERT_EQ(out.code, 0) << out.err;
  EXPECT_NE(out.err.find("opspace: warning: --q: panda_joint4 = -0.01 is outside its joint limits [-3.0718, -0.0698]"),
            std::string::npos) << out.err;
  const CliResult in = run("inspect panda --tip panda_link8 --q 0,0,0,-1,0,1,0 --json");
  EXPECT_EQ(in.err.find("warning"), std::string::npos) << in.err;
  const TempDir dir("floating");
  const fs::path urdf = dir.write("free.urdf", R"(<robot name="free"><link name="world"/>
<link name="body"><inertial><origin xyz="0.1 0 0"/><mass value="2"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.3"/></inertial></link>
<joint name="free" type="floating"><parent link="world"/><child link="body"/></joint></robot>)");
  const CliResult twice = run("inspect " + urdf.string() + " --tip body --q 0,1.2,0,1.6,0.1,0.2,0.3 --json");
  const CliResult unit = run("inspect " + urdf.string() + " --tip body --q 0,0.6,0,0.8,0.1,0.2,0.3 --json");
  ASSERT_EQ(twice.code, 0) << twice.err;
  ASSERT_EQ(unit.code, 0) << unit.err;
  EXPECT_NE(twice.err.find("quaternion is not of unit norm; it is normalised"), std::string::npos) << twice.err;
  EXPECT_EQ(unit.err.find("warning"), std::string::npos) << unit.err;
  const auto a = nlohmann::json::parse(twice.out), b = nlohmann::json::parse(unit.out);
  EXPECT_TRUE(matricesNear(vec(a["q"]), vec(b["q"]), 1e-15, 1e-15));
  EXPECT_NEAR(a["q"][1].get<double>(), 0.6, 1e-15);
  EXPECT_TRUE(matricesNear(jsonMatrix(a["Lambda_inv"]), jsonMatrix(b["Lambda_inv"]), 1e-14, 1e-14));
  EXPECT_EQ(a["route"], "simbody");
}

// --- simulate: a scenario naming the user's robot through --systems ---

TEST(UserSystems, SimulateFindsTheRegistryRobotAndRecordsTheRegistry) {
  const TempDir dir("simulate");
  const fs::path scenario = dir.write("pd.toml", R"([scenario]
name = "user_pd"

[robot]
name = "my_ros_arm"
q0 = [0.4, 0.5, -0.3]
qdot0 = [0, 0, 0]

[controller]
type = "joint-pd"
q_desired = [0.3, 0.6, -0.4]
kp = [40.0, 20.0, 5.0]
kd = [8.0, 4.0, 1.0]
gravity_compensation = true
servo_rate = 1000.0

[integrator]
type = "cvode-bdf"
rtol = 1e-8
atol = 1e-10

[run]
duration = 0.05
output_rate = 100.0
seed = 1
record_link = "tip"
)");
  const CliResult r = run("simulate " + scenario.string() + " --systems " + kRegistry + " --quiet --out " + (dir.path / "run").string());
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream in(dir.path / "run" / "manifest.json");
  const nlohmann::json m = nlohmann::json::parse(in);
  EXPECT_TRUE(fs::equivalent(m["system"]["urdf"].get<std::string>(), kData + "/ros_planar_arm.urdf"));
  ASSERT_EQ(m["system"]["systems_files"].size(), 1u);
  const CliResult without = run("simulate " + scenario.string() + " --quiet --out " + (dir.path / "run2").string());
  EXPECT_EQ(without.code, 2);
  EXPECT_NE(without.err.find("'my_ros_arm' is neither a shipped robot"), std::string::npos) << without.err;
  EXPECT_FALSE(fs::exists(dir.path / "run2"));
}


// Section 5.3 on a user's own robot (#20 item 2): `opspace singularities` gives the numeric
// factor of any URDF, and its sweep follows the sign; `opspace simulate` runs the controller
// on a URDF with no closed form, through its wrist singularity.
TEST(UserSystems, SingularitiesAndTheControllerWorkOnAUrdfWithoutAClosedForm) {
  const std::string ur = std::string(OPSPACE_TEST_DATA) + "/ur_style_6dof.urdf";
  const auto j = runJson("singularities " + shellQuote(ur) + " --tip tool0 --q 0.3,-1.2,1.4,-1.7,0,0.3 --json");
  EXPECT_TRUE(j["analytic_factors"].is_null());
  ASSERT_EQ(j["factors"].size(), 1u);
  EXPECT_EQ(j["factors"][0]["name"], "sigma_min");
  EXPECT_EQ(j["factors"][0]["kind"], "numeric");
  EXPECT_LT(std::abs(j["factors"][0]["value"].get<double>()), 1e-12);  // wrist_2 = 0
  EXPECT_TRUE(j["factors"][0]["inside"].get<bool>());
  EXPECT_EQ(j["factors"][0]["gradient"].size(), 6u);
  EXPECT_EQ(j["rank"], 5);
  const CliResult text = run("singularities " + shellQuote(ur) + " --tip tool0 --q 0.3,-1.2,1.4,-1.7,0.4,0.3");
  ASSERT_EQ(text.code, 0) << text.err;
  EXPECT_NE(text.out.find("sigma_min"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("no closed form"), std::string::npos) << text.out;
  // The PUMA: its closed forms and the numeric factor side by side.
  const auto puma = runJson("singularities puma560 --tip link6 --q 0.3,-0.6,0.9,0.4,0.7,-0.2 --json");
  ASSERT_EQ(puma["factors"].size(), 4u);
  EXPECT_EQ(puma["analytic_factors"].size(), 3u);
  // A sweep of the Panda's flange task (redundant) through its stretched elbow: followed, the
  // factor changes sign once.
  TempDir dir("sing_sweep");
  const CliResult sweep = run("singularities panda --tip panda_link8 --q 0,-0.785,0,-0.767,0,1.571,0.785 --sweep-joint "
                              "panda_joint4 --from -0.767 --to -0.167 --steps 61 --out " + shellQuote((dir.path / "run").string()));
  ASSERT_EQ(sweep.code, 0) << sweep.err;
  const Csv csv = readCsv((dir.path / "run" / "singularity_sweep.csv").string());
  int changes = 0;
  for (size_t i = 1; i < csv.rows.size(); ++i)
    changes += (csv.at(i - 1, "s_sigma_min") > 0) != (csv.at(i, "s_sigma_min") > 0) && std::abs(csv.at(i, "s_sigma_min")) > 1e-12;
  EXPECT_EQ(changes, 1);
  EXPECT_LT(csv.at(csv.rows.size() - 1, "s_sigma_min"), -0.03);
  for (size_t i = 0; i < csv.rows.size(); ++i) EXPECT_NEAR(std::abs(csv.at(i, "s_sigma_min")), csv.at(i, "sigma_min"), 1e-12);
  // The controller on the UR-style arm's scenario (a URDF path, factor "sigma_min").
  const CliResult sim = run("simulate " + shellQuote(std::string(OPSPACE_TEST_DATA) + "/ur_style_wrist_line.toml") +
                            " --quiet --out " + shellQuote((dir.path / "sim").string()));
  ASSERT_EQ(sim.code, 0) << sim.err;
  const Csv traj = readCsv((dir.path / "sim" / "trajectory.csv").string());
  double min_sigma = 1e9, peak_step = 0;
  for (size_t i = 0; i < traj.rows.size(); ++i) {
    min_sigma = std::min(min_sigma, traj.at(i, "ctrl_sigma_min"));
    peak_step = std::max(peak_step, traj.at(i, "ctrl_peak_torque_step"));
  }
  EXPECT_LT(min_sigma, 1e-3);
  EXPECT_LT(traj.at(0, "ctrl_s"), -0.05);
  EXPECT_GT(traj.at(traj.rows.size() - 1, "ctrl_s"), 0.05);  // crossed
  EXPECT_LE(peak_step, 1.0);
  // The shipped scenario of the Panda's 6-D flange task (numeric factor) crosses within the bound.
  const CliResult flange = run("simulate " + shellQuote(std::string(OPSPACE_TEST_DATA) +
                                                        "/../../studies/scenarios/panda_flange_elbow_stretch.toml") +
                               " --quiet --out " + shellQuote((dir.path / "flange").string()));
  ASSERT_EQ(flange.code, 0) << flange.err;
  const Csv ft = readCsv((dir.path / "flange" / "trajectory.csv").string());
  double flange_min = 1e9, flange_step = 0;
  for (size_t i = 0; i < ft.rows.size(); ++i) {
    flange_min = std::min(flange_min, ft.at(i, "ctrl_sigma_min"));
    flange_step = std::max(flange_step, ft.at(i, "ctrl_peak_torque_step"));
  }
  EXPECT_LT(flange_min, 1e-3);
  EXPECT_GT(ft.at(0, "ctrl_s"), 0.03);
  EXPECT_LT(ft.at(ft.rows.size() - 1, "ctrl_s"), -0.03);  // crossed
  EXPECT_NEAR(ft.at(ft.rows.size() - 1, "q_panda_joint4"), -0.167, 0.05);
  EXPECT_LE(flange_step, 1.0);
  // A factor the robot does not have: exit 2, naming it and the ones it has.
  TempDir bad("sing_bad");
  std::ifstream in(std::string(OPSPACE_TEST_DATA) + "/ur_style_wrist_line.toml");
  std::string text_sc((std::istreambuf_iterator<char>(in)), {});
  text_sc.replace(text_sc.find("factor = \"sigma_min\""), 20, "factor = \"wrist\"    ");
  text_sc.replace(text_sc.find("urdf = \"ur_style_6dof.urdf\""), 27, "urdf = " + nlohmann::json(ur).dump());
  const CliResult r = run("simulate " + shellQuote(bad.write("s.toml", text_sc).string()) + " --quiet --out " +
                          shellQuote((bad.path / "run").string()));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("no singularity factor 'wrist' (it has sigma_min)"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(bad.path / "run"));
}


// theorem1 and theorem2 --samples draw from the joint limits with the study rules for limits
// that are not a range: placeholders, over a turn, zero width (warned, and in the manifest).
TEST(UserSystems, VerifierSamplesFollowTheStudyRangeRules) {
  TempDir dir("sampling");
  const fs::path urdf = dir.write("base_arm.urdf", R"(<robot name="base_arm">
  <link name="world"/>
  <joint name="base_x" type="prismatic"><parent link="world"/><child link="b"/><axis xyz="1 0 0"/><limit lower="-999999" upper="999999" effort="1" velocity="1"/></joint>
  <link name="b"><inertial><mass value="5"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="b"/><child link="l1"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/><limit lower="-10" upper="10" effort="1" velocity="1"/></joint>
  <link name="l1"><inertial><origin xyz="0.2 0 0"/><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="tip"/><origin xyz="0.4 0 0"/><axis xyz="0 0 1"/><limit lower="0.3" upper="0.3" effort="1" velocity="1"/></joint>
  <link name="tip"><inertial><origin xyz="0.1 0 0"/><mass value="0.5"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
</robot>)");
  const CliResult r = run("theorem1 --urdf " + shellQuote(urdf.string()) + " --tip tip --task vx,vy --samples 20 --out " +
                          shellQuote((dir.path / "t1").string()));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("'base_x': its limits [-999999, 999999] m look like placeholders"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("sampled in [-1, 1] m instead"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("'j1': its limits [-10, 10] rad span more than two turns; sampled over one turn"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("'j2': its limits [0.3, 0.3] have zero width; the coordinate is held at 0.3"), std::string::npos) << r.err;
  std::ifstream in(dir.path / "t1" / "manifest.json");
  const auto manifest = nlohmann::json::parse(in);
  ASSERT_TRUE(manifest["inputs"].is_array()) << manifest.dump();
  EXPECT_EQ(manifest["inputs"][0]["sampling_notes"].size(), 3u) << manifest.dump();
}

}  // namespace
}  // namespace opspace::test
