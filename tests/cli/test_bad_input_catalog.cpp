// The bad-input catalog (tests/bad_inputs/catalog.tsv, docs/reliability.md "Bad input"): every
// case runs the real command line in an empty folder and must exit with its stated code, name
// the file, line and element with the stated words on stderr, print nothing on stdout and
// leave nothing behind.

#include <algorithm>
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "support/cli_runner.hpp"

namespace opspace::test {
namespace {

namespace fs = std::filesystem;

struct CatalogCase {
  std::string name, args, words;
  int exit = 0;
  int line = 0;
  std::string problem;  ///< what is wrong with the catalog line itself (the case then fails)
};
void PrintTo(const CatalogCase& c, std::ostream* os) { *os << c.name; }

std::string substitute(std::string s) {
  const std::string key = "{dir}";
  for (size_t at; (at = s.find(key)) != std::string::npos;) s.replace(at, key.size(), OPSPACE_BAD_INPUTS);
  return s;
}

std::vector<CatalogCase> loadCatalog() {
  std::ifstream in(std::string(OPSPACE_BAD_INPUTS) + "/catalog.tsv");
  std::vector<CatalogCase> cases;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> f;
    std::stringstream s(line);
    for (std::string cell; std::getline(s, cell, '\t');) f.push_back(cell);
    CatalogCase c;
    c.line = n;
    // A bad line becomes a case that fails with the problem, never an exception or a duplicate
    // name at registration (either would stop gtest before any test runs).
    const bool good_exit = f.size() == 4 && !f[1].empty() && f[1].size() < 4 &&
                           f[1].find_first_not_of("0123456789") == std::string::npos;
    const bool good_name = !f.empty() && !f[0].empty() &&
                           f[0].find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_") == std::string::npos;
    const bool unique = good_name && std::none_of(cases.begin(), cases.end(), [&](const CatalogCase& o) { return o.name == f[0]; });
    if (good_exit && unique) {
      c = {f[0], substitute(f[2]), substitute(f[3]), std::stoi(f[1]), n, ""};
    } else {
      c.name = "catalog_line_" + std::to_string(n);
      c.problem = !good_exit ? "expected 4 tab-separated fields, the second an exit code"
                  : !good_name ? "a case name is letters, digits and '_'"
                               : "the name '" + f[0] + "' is used twice";
    }
    cases.push_back(c);
  }
  return cases;
}

class BadInputCatalog : public ::testing::TestWithParam<CatalogCase> {};

TEST_P(BadInputCatalog, ExitsWithItsCodeNamesTheProblemAndWritesNothing) {
  const CatalogCase& c = GetParam();
  ASSERT_TRUE(c.problem.empty()) << "catalog.tsv:" << c.line << ": " << c.problem;
  const fs::path dir = fs::temp_directory_path() / ("opspace_catalog_" + std::to_string(::getpid()) + "_" + c.name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  const CliResult r = runCli("/bin/sh", "-c " + shellQuote("cd " + shellQuote(dir.string()) + " && " + shellQuote(OPSPACE_CLI) + " " + c.args));
  EXPECT_EQ(r.code, c.exit) << r.err;
  EXPECT_NE(r.err.find(c.words), std::string::npos) << "expected: " << c.words << "\ngot: " << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_EQ(r.err.find("nan\n"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::is_empty(dir)) << "a bad input left files in " << dir;
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(All, BadInputCatalog, ::testing::ValuesIn(loadCatalog()),
                         [](const auto& p) { return p.param.name; });

// The catalog cannot shrink unnoticed: every description in urdf/ is used by exactly one case,
// and the names are unique.
TEST(BadInputCatalogItself, EveryDescriptionHasItsCaseAndNamesAreUnique) {
  const std::vector<CatalogCase> cases = loadCatalog();
  EXPECT_GE(cases.size(), 46u);
  std::set<std::string> names;
  for (const auto& c : cases) {
    EXPECT_TRUE(names.insert(c.name).second) << "twice: " << c.name;
    EXPECT_EQ(c.problem, "") << "catalog.tsv:" << c.line;
  }
  for (const auto& e : fs::directory_iterator(std::string(OPSPACE_BAD_INPUTS) + "/urdf")) {
    const std::string file = e.path().filename().string();
    int uses = 0;
    for (const auto& c : cases) uses += c.args.find("/urdf/" + file + " ") != std::string::npos ? 1 : 0;
    EXPECT_EQ(uses, 1) << file;
  }
}

}  // namespace
}  // namespace opspace::test
