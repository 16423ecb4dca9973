#include <opspace/dynamics/operational_point.hpp>
#include <opspace/errors.hpp>

#include <algorithm>
#include <sstream>
#include <stdexcept>

namespace opspace {
namespace {
const char* kRowNames[6] = {"vx", "vy", "vz", "wx", "wy", "wz"};
}

TaskSelection TaskSelection::fromRows(const std::vector<int>& rows) {
  if (rows.empty()) throw BadInput("task selection is empty");
  std::vector<int> seen;
  for (int r : rows) {
    if (r < 0 || r > 5)
      throw BadInput("task row " + std::to_string(r) + " is outside 0..5");
    if (std::find(seen.begin(), seen.end(), r) != seen.end())
      throw BadInput(std::string("task row '") + kRowNames[r] + "' is repeated");
    seen.push_back(r);
  }
  return {rows};
}

TaskSelection TaskSelection::parse(const std::string& text) {
  if (text == "full") return full();
  if (text == "position") return position();
  if (text == "orientation") return orientation();
  if (text == "planar") return planar();
  std::vector<int> rows;
  std::stringstream ss(text);
  std::string tok;
  while (std::getline(ss, tok, ',')) {
    int found = -1;
    for (int i = 0; i < 6; ++i)
      if (tok == kRowNames[i] || tok == std::to_string(i)) found = i;
    if (found < 0)
      throw BadInput("unknown task '" + tok +
                                  "' (expected full, position, orientation, planar, or a list "
                                  "of vx,vy,vz,wx,wy,wz)");
    rows.push_back(found);
  }
  return fromRows(rows);
}

std::string TaskSelection::describe() const {
  std::string s;
  for (int r : rows) s += (s.empty() ? "" : ",") + std::string(kRowNames[r]);
  return s;
}

}  // namespace opspace
