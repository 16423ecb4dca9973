#pragma once
#include <opspace/errors.hpp>

namespace opspace::studies {
/// A bad command-line argument; the CLI prints it and exits with code 2.
class UsageError : public BadInput {
 public:
  using BadInput::BadInput;
};
}  // namespace opspace::studies
