#pragma once
// Errors inside the library are exceptions; each tool's main has the one catch.
#include <sstream>
#include <stdexcept>
#include <string>

namespace bc {

// An input or runtime failure whose message names the input (file, key) and the cause.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

template <typename... Parts>
[[noreturn]] void fail(const Parts&... parts)
{
  std::ostringstream out;
  (out << ... << parts);
  throw Error(out.str());
}

}  // namespace bc
