#include <opspace/dynamics/regularized_inverse.hpp>
#include <opspace/io/detail/enum_names.hpp>

#include <algorithm>
#include <cmath>
#include <charconv>

#include <opspace/errors.hpp>

namespace opspace {

namespace {
constexpr detail::EnumName<RegularizedInverse::Method> kMethodNames[] = {
    {RegularizedInverse::Method::Exact, "exact"}, {RegularizedInverse::Method::Truncate, "truncate"},
    {RegularizedInverse::Method::Damp, "damp"}};
}  // namespace

const char* toString(RegularizedInverse::Method method) { return detail::nameOf(kMethodNames, method); }

RegularizedInverse RegularizedInverse::parse(const std::string& text) {
  const auto colon = text.find(':');
  const std::string name = text.substr(0, colon);
  RegularizedInverse r;
  if (name == "exact" || name == "report") r = exact();
  else if (name == "truncate") r = truncate();
  else if (name == "damp") r = damp();
  else
    throw BadInput("unknown singularity policy '" + text + "' (expected exact, truncate[:threshold] or damp[:rho]; "
                   "report is exact)");
  if (colon != std::string::npos) {
    if (r.method == Method::Exact) throw BadInput("singularity policy '" + text + "': exact takes no parameter");
    const std::string value = text.substr(colon + 1);
    size_t used = 0;
    try {
      r.parameter = std::stod(value, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != value.size()) throw BadInput("singularity policy '" + text + "': '" + value + "' is not a number");
  }
  r.validate("singularity policy '" + text + "'");
  return r;
}

std::string RegularizedInverse::describe() const {
  std::string text = toString(method);
  if (method == Method::Damp || (method == Method::Truncate && parameter > 0)) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, parameter);  // shortest text that parses back exactly
    text += ":" + std::string(buf, r.ptr);
  }
  return text;
}

void RegularizedInverse::validate(const std::string& where) const {
  if (!std::isfinite(parameter) || parameter < 0)
    throw BadInput(where + ": the parameter must be finite and >= 0, got " + std::to_string(parameter));
  if (method == Method::Damp && !(parameter > 0)) throw BadInput(where + ": damp needs a positive rho");
}

double RegularizedInverse::invert(double l, double l_max, double rank_tolerance) const {
  switch (method) {
    case Method::Exact: return 1.0 / l;
    case Method::Truncate: {
      const double cut = (parameter > 0 ? parameter : rank_tolerance) * std::max(l_max, 0.0);
      return l > cut && l > 0 ? 1.0 / l : 0.0;
    }
    case Method::Damp: {
      const double rho = parameter * std::max(l_max, 0.0);
      return std::max(l, 0.0) / (l * l + rho * rho);
    }
  }
  return 0.0;
}

}  // namespace opspace
