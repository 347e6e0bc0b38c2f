#pragma once
// The one command-line parser of every subcommand (render, devices, sim, view, fit, bench): an
// option table per command. `--opt value` and `--opt=value`; -h / --help prints the command's
// usage. A malformed command line throws UsageError (exit status 2); every other failure is a
// bc::Error (exit status 1). Only this layer and tools/ know flag names: the library names
// settings (camera.width, render.tile).
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/error.h"

namespace bc {

class UsageError : public Error {
 public:
  using Error::Error;
};

template <typename... Parts>
[[noreturn]] void usage_fail(const Parts&... parts)
{
  std::ostringstream out;
  (out << ... << parts);
  throw UsageError(out.str());
}

// Runs a value parser of the library (parse_kernel_name, parse_frame_range ...) on a command-line
// value: its failure is a usage error.
template <typename Parse>
auto as_usage(Parse&& parse)
{
  try {
    return parse();
  } catch (const UsageError&) {
    throw;
  } catch (const Error& e) {
    throw UsageError(e.what());
  }
}

// The exit status for an exception that reached a tool's main: 2 for usage errors, else 1.
int exit_status_of(const std::exception& e);

// A value's form, checked: an integer in lo..hi, a finite or infinite number.
long parse_integer(const std::string& option, const std::string& value, long lo, long hi);
double parse_number(const std::string& option, const std::string& value);

class OptionTable {
 public:
  // `command` for messages ("render", "bench scale"); `usage` is printed by --help.
  OptionTable(std::string command, std::string usage);

  // `names` is one name or several separated by '|' ("-o|--output").
  OptionTable& value(const std::string& names, std::function<void(const std::string& value)> set);
  OptionTable& flag(const std::string& names, std::function<void()> set);
  // Typed values: each checks the form and stores it.
  OptionTable& integer(const std::string& names, int& out, long lo, long hi);
  OptionTable& integer(const std::string& names, std::optional<int>& out, long lo, long hi);
  OptionTable& number(const std::string& names, double& out);
  OptionTable& number(const std::string& names, std::optional<double>& out);
  OptionTable& text(const std::string& names, std::string& out);
  // Positional arguments in order; without, one is a usage error.
  OptionTable& positional(std::function<void(const std::string& argument)> take);

  // False when --help printed the usage (the command then exits 0).
  bool parse(const std::vector<std::string>& args) const;
  const std::string& usage() const { return usage_; }

 private:
  OptionTable& add(const std::string& names, std::function<void(const std::string&)> set, bool takes_value);
  struct Option {
    std::function<void(const std::string&)> set;
    bool takes_value;
  };
  std::string command_, usage_;
  std::map<std::string, Option> options_;
  std::function<void(const std::string&)> positional_;
};

}  // namespace bc
