#pragma once
#include <stdexcept>

namespace opspace::cli {
/// A bad command-line argument; the CLI prints it and exits with code 2.
class UsageError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};
}  // namespace opspace::cli
