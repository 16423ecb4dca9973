#pragma once
// One progress display for the long runs (studies, sweeps, simulations), on stderr by default.
//   * On a terminal: a bar redrawn in place ("\r"), at most every 0.25 s.
//   * Otherwise (a log file, a pipe, CI): a plain line at most every `line_period` seconds, so a
//     log is readable and small.
//   * finish() prints the last line with the real average rate: the units this run did over its
//     whole wall time (not the rate of the last interval, nor counting work resumed from disk).

#include <chrono>
#include <functional>
#include <iosfwd>
#include <optional>
#include <string>

namespace opspace {

class ProgressDisplay {
 public:
  struct Options {
    bool quiet = false;               ///< print nothing
    std::optional<bool> terminal;     ///< default: whether stderr is a terminal
    double line_period = 10.0;        ///< s between plain lines
    std::ostream* out = nullptr;      ///< default: std::cerr
    std::function<double()> clock;    ///< seconds, monotonic (tests inject one); default steady_clock
  };
  /// `label` names the run ("study theorem2_mass_ratio"), `unit` what is counted ("samples",
  /// "s simulated"); `total` is how many units this run will do.
  ProgressDisplay(std::string label, std::string unit, double total, Options options);
  ProgressDisplay(std::string label, std::string unit, double total, bool quiet = false);

  void update(double done);
  void finish(double done);

  static bool stderrIsTerminal();

 private:
  std::string line(double done, double elapsed) const;
  void emit(double done, bool final);
  std::string label_, unit_;
  double total_;
  Options options_;
  bool terminal_ = false;
  double start_ = 0, last_ = -1e300;
  bool finished_ = false;
};

}  // namespace opspace
