// The one error type of aquavis. Every failure names what failed; backend failures also name the API
// call, its result code by name, and the source file and line (see AQV_VK_CHECK / AQV_CL_CHECK).
#pragma once
#include <stdexcept>
#include <string>

namespace aquavis {

enum class ErrorKind {
  invalid_argument,     // a caller's mistake: bad parameters, shapes, options
  io,                   // files, folders, videos that are missing, unreadable or unwritable
  backend_unavailable,  // the requested backend or device does not exist on this machine
  device,               // an API call on a device failed
  timeout,              // a wait on a device exceeded its timeout
};

const char* to_string(ErrorKind kind);

class Error : public std::runtime_error {
 public:
  Error(ErrorKind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
  ErrorKind kind() const noexcept { return kind_; }

 private:
  ErrorKind kind_;
};

// Builds "call failed: CODE (file:line)".
std::string api_failure(const char* call, const char* code, const char* file, int line);

}  // namespace aquavis
