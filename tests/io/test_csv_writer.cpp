// The one CSV writer (opspace/io/csv_writer.hpp): numbers read back bit for bit, non-finite
// numbers never become "nan", text is quoted only when it must be, and a row with the wrong
// number of cells is refused. Read back by a plain strtod and by readCsvTable.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>

#include <opspace/errors.hpp>
#include <opspace/io/csv_writer.hpp>
#include <opspace/studies/csv_table.hpp>

namespace opspace::test {
namespace {

TEST(CsvWriter, NumbersRoundTripAndNonFiniteIsNeverNan) {
  std::mt19937_64 rng(20261216);
  std::ostringstream os;
  CsvWriter csv(os, {"a", "b"});
  std::vector<double> written;
  for (int i = 0; i < 2000; ++i) {
    const double exponent = std::uniform_real_distribution<double>(-300, 300)(rng);
    const double v = std::uniform_real_distribution<double>(-1, 1)(rng) * std::pow(10.0, exponent);
    written.push_back(v);
    csv.cell(v).cell(i).endRow();
  }
  EXPECT_EQ(csv.rows(), 2000);
  std::istringstream in(os.str());
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "a,b");
  for (double v : written) {
    ASSERT_TRUE(std::getline(in, line));
    const double back = std::strtod(line.substr(0, line.find(',')).c_str(), nullptr);
    EXPECT_EQ(back, v) << line;  // bit for bit
  }

  std::ostringstream special;
  CsvWriter s(special, {"x", "y", "z", "w"});
  s.cell(std::numeric_limits<double>::quiet_NaN()).cell(std::numeric_limits<double>::infinity()).cell(-std::numeric_limits<double>::infinity()).empty().endRow();
  s.cell("plain").cell("a,b").cell("say \"hi\"").cell(0.5).endRow();
  EXPECT_EQ(special.str(), "x,y,z,w\n,inf,-inf,\nplain,\"a,b\",\"say \"\"hi\"\"\",0.5\n");
  EXPECT_EQ(special.str().find("nan"), std::string::npos);
}

TEST(CsvWriter, RowsMustMatchTheHeaderAndReadBack) {
  std::ostringstream os;
  CsvWriter csv(os, {"t", "q"});
  csv.cell(0.0);
  EXPECT_THROW(csv.endRow(), std::logic_error);
  EXPECT_THROW(CsvWriter(os, {}), BadInput);
  EXPECT_THROW(CsvWriter(os, {"a,b"}), BadInput);

  const auto path = std::filesystem::temp_directory_path() / ("opspace_csv_" + std::to_string(::getpid()) + ".csv");
  {
    std::ofstream file(path);
    CsvWriter w(file, {"t", "q", "f"});
    w.cell(0.1).cell(1.0 / 3.0).cell(std::numeric_limits<double>::infinity()).endRow();
    w.cell(0.2).cell(-2.5e-300).cell(-std::numeric_limits<double>::infinity()).endRow();
  }
  const studies::CsvTable t = studies::readCsvTable(path.string());
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.at(0, "q"), 1.0 / 3.0);
  EXPECT_EQ(t.at(1, "q"), -2.5e-300);
  EXPECT_EQ(t.at(0, "f"), std::numeric_limits<double>::infinity());
  EXPECT_EQ(t.at(1, "f"), -std::numeric_limits<double>::infinity());
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace opspace::test
