#pragma once
// Strict parsing of "v1,v2,...": every token must be a finite number, nothing else.

#include <Eigen/Core>
#include <string>

namespace opspace {

/// Throws std::invalid_argument naming `what`, the position and the token.
Eigen::VectorXd parseNumberList(const std::string& text, const std::string& what);

}  // namespace opspace
