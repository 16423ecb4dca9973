// What a command claims to have written is there (issue #22): a full disk is an error naming
// the run folder and the cause, with nothing committed and nothing left behind; two runs given
// one --out never mix their files (each stages in its own folder, and the second to commit is
// refused); stagings left by dead processes are cleaned up.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <random>
#include <filesystem>
#include <fstream>
#include <thread>

#include <nlohmann/json.hpp>
#include <opspace/io/data_directory.hpp>

#include "support/cli_runner.hpp"

namespace opspace::test {
namespace {

namespace fs = std::filesystem;

std::string readText(const fs::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

class OutputFaults : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("opspace_faults_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (mounted_) ::umount(full_.c_str());
    fs::remove_all(dir_);
  }
  /// The shipped puma_joint_pd scenario with another duration.
  fs::path scenario(double duration, const std::string& name) {
    std::string text = readText(dataDirectory() / "studies" / "scenarios" / "puma_joint_pd.toml");
    const std::string key = "\nduration = ";
    const size_t at = text.find(key);
    text.replace(at + key.size(), text.find('\n', at + 1) - at - key.size(), std::to_string(duration));
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p;
  }
  /// A tmpfs of 64 KiB at dir_/full, filled to the last byte; false (the test skips) when this
  /// process may not mount one (not root).
  bool fullDisk() {
    full_ = dir_ / "full";
    fs::create_directories(full_);
    if (::mount("tmpfs", full_.c_str(), "tmpfs", 0, "size=64k") != 0) return false;
    mounted_ = true;
    const int fd = ::open((full_ / "filler").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd < 0) return false;
    const std::string block(4096, 'x');
    while (::write(fd, block.data(), block.size()) > 0) {
    }
    while (::write(fd, block.data(), 1) > 0) {  // the last bytes of a partial page
    }
    ::close(fd);
    return true;
  }
  /// Every entry of `dir`, for the "nothing left behind" checks.
  static std::vector<std::string> entries(const fs::path& dir) {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
    std::sort(out.begin(), out.end());
    return out;
  }
  fs::path dir_, full_;
  bool mounted_ = false;
};

TEST_F(OutputFaults, FullDiskIsAnErrorAndNothingIsCommitted) {
  if (!fullDisk()) GTEST_SKIP() << "cannot mount a tmpfs (needs root): the full-disk case is not run here";
  const fs::path sc = scenario(0.5, "pd.toml");
  const std::vector<std::pair<std::string, std::string>> commands = {
      {"simulate", "simulate " + shellQuote(sc.string()) + " --quiet --out "},
      {"summary", "summary --out "},
      {"theorem1", "theorem1 --samples 2 --out "},
      {"singularities", "singularities puma560 --tip link6 --q 0.3,-0.6,0.9,0.4,0.7,-0.2 --sweep-joint joint5 --from -0.5 --to 0.5 "
                        "--steps 11 --out "}};
  for (const auto& [name, args] : commands) {
    const fs::path out = full_ / ("run_" + name);
    const CliResult r = runCli(OPSPACE_CLI, args + shellQuote(out.string()));
    EXPECT_EQ(r.code, 1) << name << ": " << r.err;
    EXPECT_NE(r.err.find(out.string() + ": "), std::string::npos) << name << ": the run folder is named: " << r.err;
    EXPECT_NE(r.err.find("No space left on device"), std::string::npos) << name << ": " << r.err;
    EXPECT_NE(r.err.find("nothing was committed"), std::string::npos) << name << ": " << r.err;
    EXPECT_EQ(r.out.find("wrote"), std::string::npos) << name << ": claims a write: " << r.out;
    EXPECT_EQ(entries(full_), std::vector<std::string>{"filler"}) << name << ": left something behind";
  }
  // The same commands write their folders once there is room: the failure was the disk.
  fs::remove(full_ / "filler");
  const CliResult ok = runCli(OPSPACE_CLI, commands[0].second + shellQuote((full_ / "run_simulate").string()));
  ASSERT_EQ(ok.code, 0) << ok.err;
  EXPECT_TRUE(fs::exists(full_ / "run_simulate" / "manifest.json"));
}

// Two runs given one --out: each stages in its own folder, the first to finish commits, and the
// other is refused at its commit; the committed folder holds one run's trajectory and manifest.
TEST_F(OutputFaults, TwoRunsOnOneOutNeverMixTheirFiles) {
  const fs::path out = dir_ / "run";
  const fs::path slow = scenario(3.0, "slow.toml"), fast = scenario(0.05, "fast.toml");
  const std::string slow_cmd = std::string(OPSPACE_CLI) + " simulate " + shellQuote(slow.string()) + " --quiet --out " +
                               shellQuote(out.string()) + " > " + shellQuote((dir_ / "slow.out").string()) + " 2> " +
                               shellQuote((dir_ / "slow.err").string()) + "; echo $? > " + shellQuote((dir_ / "slow.rc").string());
  ASSERT_EQ(std::system(("(" + slow_cmd + ") &").c_str()), 0);
  auto staging = [&] {
    for (const auto& e : fs::directory_iterator(dir_))
      if (e.path().filename().string().rfind("run.partial-", 0) == 0) return true;
    return false;
  };
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!staging() && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_TRUE(staging()) << "the slow run never staged its folder";
  const CliResult first = runCli(OPSPACE_CLI, "simulate " + shellQuote(fast.string()) + " --quiet --out " + shellQuote(out.string()));
  ASSERT_EQ(first.code, 0) << first.err;
  while (!fs::exists(dir_ / "slow.rc") && std::chrono::steady_clock::now() < deadline + std::chrono::seconds(120))
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // the rc line is written whole
  EXPECT_EQ(std::stoi(readText(dir_ / "slow.rc")), 1);
  const std::string slow_err = readText(dir_ / "slow.err");
  EXPECT_NE(slow_err.find("was created by another run while this one ran"), std::string::npos) << slow_err;
  EXPECT_EQ(readText(dir_ / "slow.out").find("wrote"), std::string::npos);
  // The folder is the fast run's, whole: its manifest's duration and its trajectory's last time.
  const auto manifest = nlohmann::json::parse(readText(out / "manifest.json"));
  EXPECT_DOUBLE_EQ(manifest["duration"].get<double>(), 0.05);
  const Csv traj = readCsv((out / "trajectory.csv").string());
  ASSERT_FALSE(traj.rows.empty());
  EXPECT_NEAR(traj.at(traj.rows.size() - 1, "t"), 0.05, 1e-9);
  for (const auto& e : fs::directory_iterator(dir_))
    EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos) << "left behind: " << e.path();
  // An --out that names no new folder is refused before anything runs.
  for (const std::string& bad : {(dir_ / ".").string(), (dir_ / "run" / "..").string()}) {
    const CliResult r = runCli(OPSPACE_CLI, "simulate " + shellQuote(fast.string()) + " --quiet --out " + shellQuote(bad));
    EXPECT_EQ(r.code, 2) << bad << ": " << r.err;
  }
}

// A run killed before its commit leaves `<out>.partial-<pid>-<random>-<host>`; the next run on
// the same host into the same parent folder removes it (its process is gone), and never touches
// a live run's or another host's.
TEST_F(OutputFaults, StagingsOfDeadRunsAreRemoved) {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ASSERT_GT(child, 0);
  ::waitpid(child, nullptr, 0);  // a pid that no longer runs
  char host[256] = {0};
  ASSERT_EQ(::gethostname(host, sizeof host - 1), 0);
  const fs::path dead = dir_ / ("run.partial-" + std::to_string(child) + "-0badf00d-" + host);
  const fs::path live = dir_ / ("run.partial-" + std::to_string(::getpid()) + "-0badf00d-" + host);
  // A pid on another machine sharing the folder says nothing about that run: never removed.
  const fs::path elsewhere = dir_ / ("run.partial-" + std::to_string(child) + "-0badf00d-" + host + "-other");
  fs::create_directories(dead);
  fs::create_directories(live);
  fs::create_directories(elsewhere);
  std::ofstream(dead / "trajectory.csv") << "t\n0\n";
  const CliResult r = runCli(OPSPACE_CLI, "simulate " + shellQuote(scenario(0.02, "pd.toml").string()) + " --quiet --out " +
                                              shellQuote((dir_ / "run").string()));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(fs::exists(dead));
  EXPECT_TRUE(fs::exists(live)) << "a live process's staging was removed";
  EXPECT_TRUE(fs::exists(elsewhere)) << "another host's staging was removed";
}

// SIGKILL at seeded points of a simulation (before the staging folder exists, while the
// trajectory is written, near the commit): the run folder is never seen half-written (it is
// either absent or whole), a rerun into the same --out succeeds, its trajectory.csv is
// byte-identical to an uninterrupted run's, and no staging folder is left once the rerun ends.
TEST_F(OutputFaults, KilledSimulationsLeaveNothingHalfWrittenAndARerunGivesIdenticalBytes) {
  const fs::path sc = scenario(0.4, "pd.toml");
  const fs::path reference = dir_ / "reference";
  const CliResult ref = runCli(OPSPACE_CLI, "simulate " + shellQuote(sc.string()) + " --quiet --out " + shellQuote(reference.string()));
  ASSERT_EQ(ref.code, 0) << ref.err;
  const std::string expected = readText(reference / "trajectory.csv");
  ASSERT_FALSE(expected.empty());
  // The kill points are spread over a warm run's time: the first run also pays for loading the
  // executable and the data, and timing that one put most kill points after the end of the
  // trials' (warm) runs on a loaded machine (CI, 2026-12-22: 2 of 6 killed).
  const fs::path warm = dir_ / "warm";
  const auto started = std::chrono::steady_clock::now();
  const CliResult again = runCli(OPSPACE_CLI, "simulate " + shellQuote(sc.string()) + " --quiet --out " + shellQuote(warm.string()));
  const double run_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count();
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_EQ(readText(warm / "trajectory.csv"), expected);
  fs::remove_all(warm);
  std::mt19937 rng(22);
  int killed = 0;
  for (int trial = 0; trial < 6; ++trial) {
    const fs::path out = dir_ / ("run" + std::to_string(trial));
    // Kill points spread over the whole run: 0 (at once) to 1.2 run times (often after the commit).
    const double delay_ms = trial == 0 ? 0.0 : std::uniform_real_distribution<double>(0.0, 1.2 * run_ms)(rng);
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      const std::string cmd = "exec " + std::string(OPSPACE_CLI) + " simulate " + shellQuote(sc.string()) + " --quiet --out " +
                              shellQuote(out.string()) + " > /dev/null 2>&1";
      ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(delay_ms));
    ::kill(pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
    killed += WIFSIGNALED(status) ? 1 : 0;
    if (fs::exists(out)) {  // the kill came after the commit: the folder must be whole
      EXPECT_FALSE(WIFSIGNALED(status) && !fs::exists(out / "manifest.json")) << "trial " << trial << ": a half-written run folder";
      EXPECT_EQ(readText(out / "trajectory.csv"), expected) << "trial " << trial;
      fs::remove_all(out);
    }
    const CliResult rerun = runCli(OPSPACE_CLI, "simulate " + shellQuote(sc.string()) + " --quiet --out " + shellQuote(out.string()));
    ASSERT_EQ(rerun.code, 0) << "trial " << trial << " (killed after " << delay_ms << " ms): " << rerun.err;
    EXPECT_EQ(readText(out / "trajectory.csv"), expected) << "trial " << trial;
    for (const auto& e : fs::directory_iterator(dir_))
      EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos) << "trial " << trial << ": left " << e.path();
  }
  EXPECT_GE(killed, 3) << "too few trials killed the run mid-way to test anything";
}

}  // namespace
}  // namespace opspace::test
