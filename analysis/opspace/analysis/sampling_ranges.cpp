#include <opspace/analysis/sampling_ranges.hpp>

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

namespace opspace {

SamplingRanges samplingRanges(const RobotModel& model) {
  SamplingRanges r;
  r.lo = model.lowerLimits();
  r.hi = model.upperLimits();
  std::set<int> prismatic;
  for (const JointInfo& j : model.joints())
    if (j.nq == 1 && j.type == JointType::Prismatic) prismatic.insert(j.q_index);
  const std::vector<std::string> names = model.coordinateNames();
  for (int i = 0; i < model.nq(); ++i) {
    const bool slide = prismatic.count(i) > 0;
    double& lo = r.lo(i);
    double& hi = r.hi(i);
    const double default_half = slide ? 1.0 : M_PI;
    if (!std::isfinite(lo)) lo = std::min(-default_half, std::isfinite(hi) ? hi : 0.0);
    if (!std::isfinite(hi)) hi = std::max(default_half, lo);
    const double width = hi - lo;
    std::ostringstream note;
    note << "coordinate '" << names[static_cast<size_t>(i)] << "': its limits [" << lo << ", " << hi << "] ";
    if (slide && width > kPlaceholderTravel) {
      const double centre = std::clamp(0.0, lo + 1.0, hi - 1.0);
      note << "m look like placeholders (over " << kPlaceholderTravel << " m of travel); sampled in [" << centre - 1.0
           << ", " << centre + 1.0 << "] m instead";
      lo = centre - 1.0, hi = centre + 1.0;
      r.notes.push_back(note.str());
    } else if (!slide && width > 4 * M_PI + 1e-9) {
      const double start = lo <= -M_PI && hi >= M_PI ? -M_PI : lo;
      note << "rad span more than two turns; sampled over one turn, [" << start << ", " << start + 2 * M_PI << "], instead";
      lo = start, hi = start + 2 * M_PI;
      r.notes.push_back(note.str());
    } else if (!(width > 0)) {
      note << "have zero width; the coordinate is held at " << lo;
      hi = lo;
      r.notes.push_back(note.str());
    }
  }
  return r;
}

}  // namespace opspace
