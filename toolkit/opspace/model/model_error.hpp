#pragma once
// Errors and warnings raised while turning a robot description into a model.

#include <stdexcept>
#include <string>
#include <vector>

#include <opspace/errors.hpp>

namespace opspace {

/// A robot description that cannot be turned into a model. The message always names the
/// source (file or string label), the element, and the problem:
///   "systems/models/puma560.urdf:42: <joint name="j3">: axis is the zero vector"
class ModelError : public BadInput {
 public:
  ModelError(std::string source, int line, std::string element, std::string problem);

  const std::string& source() const { return source_; }
  int line() const { return line_; }  ///< 0 when unknown
  const std::string& element() const { return element_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string source_;
  int line_;
  std::string element_;
  std::string problem_;
};

/// Something suspicious but legal (published parameter sets contain such data).
struct ModelWarning {
  std::string source;
  int line = 0;
  std::string element;
  std::string problem;
  std::string link;  ///< the link whose inertia was repaired (RobotModel appends the repair's effect on A); else empty
  std::string message() const;
};

}  // namespace opspace
