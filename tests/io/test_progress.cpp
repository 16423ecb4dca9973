// The one progress display (toolkit/opspace/io/progress): a bar on a terminal, plain periodic
// lines elsewhere, and a final line whose rate is the real average over the run. The clock is
// injected, so the test is exact and takes no time.
#include <gtest/gtest.h>

#include <sstream>

#include <opspace/io/progress.hpp>

namespace opspace::test {
namespace {

TEST(ProgressDisplay, PlainLinesAtTheirPeriodAndTheRealFinalRate) {
  std::ostringstream out;
  double now = 100.0;
  ProgressDisplay::Options o;
  o.terminal = false;
  o.line_period = 10.0;
  o.out = &out;
  o.clock = [&now] { return now; };
  ProgressDisplay p("study x", "samples", 1000, o);
  p.update(0);  // the first line at once
  now = 101.0;
  p.update(100);  // within the period: nothing
  now = 110.5;
  p.update(800);  // the period passed: a line, 800 in 10.5 s
  now = 112.0;
  p.update(900);
  now = 120.0;
  p.finish(1000);  // 1000 samples in 20 s: 50 samples/s, whatever the last interval's rate
  const std::string s = out.str();
  EXPECT_EQ(s.find('\r'), std::string::npos) << "a bar was drawn into a log";
  EXPECT_EQ(std::count(s.begin(), s.end(), '\n'), 3) << s;
  EXPECT_NE(s.find("study x: 0/1000 samples (0.0%)"), std::string::npos) << s;
  EXPECT_NE(s.find("800/1000 samples (80.0%), 76.19 samples/s"), std::string::npos) << s;
  EXPECT_NE(s.find("1000/1000 samples (100.0%), 50.00 samples/s, 20 s"), std::string::npos) << s;
  EXPECT_EQ(s.find("900/1000"), std::string::npos) << s;
}

TEST(ProgressDisplay, ABarOnATerminalAndNothingWhenQuiet) {
  std::ostringstream out;
  double now = 0.0;
  ProgressDisplay::Options o;
  o.terminal = true;
  o.out = &out;
  o.clock = [&now] { return now; };
  ProgressDisplay p("simulate a", "s simulated", 2.0, o);
  p.update(0.5);
  now = 1.0;
  p.update(1.0);
  now = 2.0;
  p.finish(2.0);
  const std::string s = out.str();
  EXPECT_EQ(std::count(s.begin(), s.end(), '\r'), 3) << s;
  EXPECT_NE(s.find("[###############               ] 1/2 s simulated (50.0%)"), std::string::npos) << s;
  EXPECT_EQ(s.back(), '\n');
  std::ostringstream silent;
  o.quiet = true;
  o.out = &silent;
  ProgressDisplay q("x", "samples", 10, o);
  q.update(5);
  q.finish(10);
  EXPECT_TRUE(silent.str().empty());
}

}  // namespace
}  // namespace opspace::test
