#include <opspace/model/model_error.hpp>

#include <utility>

namespace opspace {
namespace {
std::string format(const std::string& source, int line, const std::string& element,
                   const std::string& problem) {
  std::string s = source;
  if (line > 0) s += ":" + std::to_string(line);
  if (!element.empty()) s += ": " + element;
  s += ": " + problem;
  return s;
}
}  // namespace

ModelError::ModelError(std::string source, int line, std::string element, std::string problem)
    : BadInput(format(source, line, element, problem)),
      source_(std::move(source)),
      line_(line),
      element_(std::move(element)),
      problem_(std::move(problem)) {}

std::string ModelWarning::message() const { return format(source, line, element, problem); }

}  // namespace opspace
