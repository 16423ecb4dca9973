#include <opspace/io/progress.hpp>

#include <unistd.h>

#include <cmath>
#include <iomanip>
#include <iostream>
#include <sstream>

namespace opspace {
namespace {
double steadySeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
std::string duration(double s) {
  if (!(s >= 0) || !std::isfinite(s)) return "?";
  std::ostringstream os;
  if (s < 60) os << std::fixed << std::setprecision(0) << s << " s";
  else if (s < 3600) os << static_cast<long>(s / 60) << " min " << static_cast<long>(std::fmod(s, 60)) << " s";
  else os << static_cast<long>(s / 3600) << " h " << static_cast<long>(std::fmod(s, 3600) / 60) << " min";
  return os.str();
}
std::string amount(double v) {
  std::ostringstream os;
  if (v == std::floor(v) && std::abs(v) < 1e15) os << static_cast<long long>(v);
  else os << std::fixed << std::setprecision(3) << v;
  return os.str();
}
}  // namespace

bool ProgressDisplay::stderrIsTerminal() { return ::isatty(STDERR_FILENO) == 1; }

ProgressDisplay::ProgressDisplay(std::string label, std::string unit, double total, bool quiet)
    : ProgressDisplay(std::move(label), std::move(unit), total, Options{quiet, std::nullopt, 10.0, nullptr, {}}) {}

ProgressDisplay::ProgressDisplay(std::string label, std::string unit, double total, Options options)
    : label_(std::move(label)), unit_(std::move(unit)), total_(total), options_(std::move(options)) {
  if (!options_.clock) options_.clock = steadySeconds;
  if (!options_.out) options_.out = &std::cerr;
  terminal_ = options_.terminal ? *options_.terminal : stderrIsTerminal();
  start_ = options_.clock();
}

std::string ProgressDisplay::line(double done, double elapsed) const {
  const double rate = elapsed > 0 ? done / elapsed : 0.0;
  const double frac = total_ > 0 ? std::min(1.0, done / total_) : 1.0;
  std::ostringstream os;
  os << label_ << ": ";
  if (terminal_) {
    const int width = 30, filled = static_cast<int>(frac * width);
    os << "[" << std::string(static_cast<size_t>(filled), '#') << std::string(static_cast<size_t>(width - filled), ' ') << "] ";
  }
  os << amount(done) << "/" << amount(total_) << " " << unit_ << " (" << std::fixed << std::setprecision(1) << 100.0 * frac
     << "%), " << std::setprecision(rate >= 100 ? 0 : 2) << rate << " " << unit_ << "/s";
  if (done < total_) os << ", ETA " << duration(rate > 0 ? (total_ - done) / rate : -1.0);
  else os << ", " << duration(elapsed);
  return os.str();
}

void ProgressDisplay::emit(double done, bool final) {
  const double now = options_.clock();
  const double period = terminal_ ? 0.25 : options_.line_period;
  if (!final && now - last_ < period) return;
  last_ = now;
  std::ostream& out = *options_.out;
  if (terminal_) out << "\r" << line(done, now - start_) << "   " << (final ? "\n" : "") << std::flush;
  else out << line(done, now - start_) << "\n" << std::flush;
}

void ProgressDisplay::update(double done) {
  if (options_.quiet || finished_) return;
  emit(done, false);
}

void ProgressDisplay::finish(double done) {
  if (options_.quiet || finished_) return;
  finished_ = true;
  emit(done, true);
}

}  // namespace opspace
