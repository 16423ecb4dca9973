#include <opspace/io/number_list.hpp>
#include <opspace/errors.hpp>

#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace opspace {

Eigen::VectorXd parseNumberList(const std::string& text, const std::string& what) {
  std::vector<double> values;
  std::stringstream ss(text);
  std::string tok;
  int index = 0;
  if (text.empty()) throw BadInput(what + ": empty list");
  while (std::getline(ss, tok, ',')) {
    ++index;
    const auto b = tok.find_first_not_of(" \t");
    const auto e = tok.find_last_not_of(" \t");
    const std::string t = b == std::string::npos ? "" : tok.substr(b, e - b + 1);
    char* end = nullptr;
    const double x = t.empty() ? 0.0 : std::strtod(t.c_str(), &end);
    if (t.empty() || end != t.c_str() + t.size())
      throw BadInput(what + ": value " + std::to_string(index) + " ('" + t +
                                  "') is not a number");
    if (!std::isfinite(x))
      throw BadInput(what + ": value " + std::to_string(index) + " ('" + t +
                                  "') is not finite");
    values.push_back(x);
  }
  if (!text.empty() && text.back() == ',')
    throw BadInput(what + ": trailing comma");
  return Eigen::Map<Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
}

}  // namespace opspace
