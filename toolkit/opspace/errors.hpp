#pragma once
// The errors opspace throws on purpose: one small hierarchy (docs/api.md, "Errors").
//
//   opspace::Error          catch this to catch every one of them (a mix-in, not a
//   │                       std::exception itself: each class below is also exactly one
//   │                       standard exception, so `catch (const std::exception&)` still works)
//   ├── BadInput            the input is wrong: a file, a field, an argument, a value, a size,
//   │                       a NaN. Also a std::invalid_argument. The CLI exits with 2.
//   │   └── ModelError      a robot description that cannot become a model (file:line: element)
//   ├── Singular            a matrix that must be invertible is not (A not positive definite).
//   │                       Also a std::runtime_error. The CLI exits with 1.
//   ├── Unsupported         valid input outside what a route covers (the kernel on a closed
//   │                       chain, mimic joints, too many joints). Also a std::runtime_error;
//   │                       Model falls back and records why instead of throwing it.
//   └── IoError             a file that could not be written, flushed, synced or renamed (a
//                           full disk, no permission), naming the path. Also a
//                           std::runtime_error. The CLI exits with 1 and claims nothing.
//
// Anything else that escapes (std::bad_alloc, a Simbody exception) is a failure (exit 1).

#include <stdexcept>
#include <string>

namespace opspace {

enum class ErrorKind { BadInput, Singular, Unsupported, Io };
const char* toString(ErrorKind kind);

class Error {
 public:
  virtual ~Error();
  virtual ErrorKind kind() const noexcept = 0;
  virtual const char* what() const noexcept = 0;

 protected:
  Error() = default;
  Error(const Error&) = default;
  Error& operator=(const Error&) = default;
};

class BadInput : public std::invalid_argument, public Error {
 public:
  explicit BadInput(const std::string& message) : std::invalid_argument(message) {}
  ErrorKind kind() const noexcept override { return ErrorKind::BadInput; }
  const char* what() const noexcept override { return std::invalid_argument::what(); }
};

class Singular : public std::runtime_error, public Error {
 public:
  explicit Singular(const std::string& message) : std::runtime_error(message) {}
  ErrorKind kind() const noexcept override { return ErrorKind::Singular; }
  const char* what() const noexcept override { return std::runtime_error::what(); }
};

class Unsupported : public std::runtime_error, public Error {
 public:
  explicit Unsupported(const std::string& message) : std::runtime_error(message) {}
  ErrorKind kind() const noexcept override { return ErrorKind::Unsupported; }
  const char* what() const noexcept override { return std::runtime_error::what(); }
};

class IoError : public std::runtime_error, public Error {
 public:
  explicit IoError(const std::string& message) : std::runtime_error(message) {}
  ErrorKind kind() const noexcept override { return ErrorKind::Io; }
  const char* what() const noexcept override { return std::runtime_error::what(); }
};

/// The process exit code the command line uses for an error: 2 for bad input, 1 otherwise.
int exitCode(const std::exception& e) noexcept;

}  // namespace opspace
