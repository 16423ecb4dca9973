#include <opspace/errors.hpp>

namespace opspace {

Error::~Error() = default;

const char* toString(ErrorKind kind) {
  switch (kind) {
    case ErrorKind::BadInput: return "bad input";
    case ErrorKind::Singular: return "singular";
    case ErrorKind::Unsupported: return "unsupported";
    case ErrorKind::Io: return "i/o";
  }
  return "unknown";
}

int exitCode(const std::exception& e) noexcept {
  if (const auto* err = dynamic_cast<const Error*>(&e)) return err->kind() == ErrorKind::BadInput ? 2 : 1;
  // Code outside opspace (CLI11, the standard library) reports bad arguments this way.
  if (dynamic_cast<const std::invalid_argument*>(&e)) return 2;
  return 1;
}

}  // namespace opspace
