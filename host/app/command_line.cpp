#include "app/command_line.h"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace bc {

int exit_status_of(const std::exception& e) { return dynamic_cast<const UsageError*>(&e) ? 2 : 1; }

long parse_integer(const std::string& option, const std::string& value, long lo, long hi)
{
  char* end = nullptr;
  errno = 0;
  long x = std::strtol(value.c_str(), &end, 10);
  if (value.empty() || *end || errno) usage_fail(option, ": '", value, "' is not an integer");
  if (x < lo || x > hi) usage_fail(option, ": ", x, " is outside ", lo, "..", hi);
  return x;
}

double parse_number(const std::string& option, const std::string& value)
{
  char* end = nullptr;
  double x = std::strtod(value.c_str(), &end);
  if (value.empty() || *end || std::isnan(x)) usage_fail(option, ": '", value, "' is not a number");
  return x;
}

OptionTable::OptionTable(std::string command, std::string usage) : command_(std::move(command)), usage_(std::move(usage))
{
}

OptionTable& OptionTable::add(const std::string& names, std::function<void(const std::string&)> set, bool takes_value)
{
  size_t start = 0;
  while (start <= names.size()) {
    size_t bar = names.find('|', start);
    std::string name = names.substr(start, bar == std::string::npos ? std::string::npos : bar - start);
    options_[name] = {set, takes_value};
    if (bar == std::string::npos) break;
    start = bar + 1;
  }
  return *this;
}

OptionTable& OptionTable::value(const std::string& names, std::function<void(const std::string&)> set)
{
  return add(names, std::move(set), true);
}

OptionTable& OptionTable::flag(const std::string& names, std::function<void()> set)
{
  return add(names, [set](const std::string&) { set(); }, false);
}

OptionTable& OptionTable::integer(const std::string& names, int& out, long lo, long hi)
{
  std::string name = names.substr(0, names.find('|'));
  return value(names, [&out, name, lo, hi](const std::string& v) { out = static_cast<int>(parse_integer(name, v, lo, hi)); });
}

OptionTable& OptionTable::integer(const std::string& names, std::optional<int>& out, long lo, long hi)
{
  std::string name = names.substr(0, names.find('|'));
  return value(names, [&out, name, lo, hi](const std::string& v) { out = static_cast<int>(parse_integer(name, v, lo, hi)); });
}

OptionTable& OptionTable::number(const std::string& names, double& out)
{
  std::string name = names.substr(0, names.find('|'));
  return value(names, [&out, name](const std::string& v) { out = parse_number(name, v); });
}

OptionTable& OptionTable::number(const std::string& names, std::optional<double>& out)
{
  std::string name = names.substr(0, names.find('|'));
  return value(names, [&out, name](const std::string& v) { out = parse_number(name, v); });
}

OptionTable& OptionTable::text(const std::string& names, std::string& out)
{
  return value(names, [&out](const std::string& v) { out = v; });
}

OptionTable& OptionTable::positional(std::function<void(const std::string&)> take)
{
  positional_ = std::move(take);
  return *this;
}

bool OptionTable::parse(const std::vector<std::string>& args) const
{
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--help" || a == "-h") {
      std::fputs(usage_.c_str(), stdout);
      return false;
    }
    if (a.size() > 1 && a[0] == '-' && !(a.size() > 1 && (std::isdigit(static_cast<unsigned char>(a[1])) || a[1] == '.'))) {
      // --opt=value splits at the first '='.
      size_t eq = a.rfind("--", 0) == 0 ? a.find('=') : std::string::npos;
      std::string name = eq == std::string::npos ? a : a.substr(0, eq);
      auto it = options_.find(name);
      if (it == options_.end())
        usage_fail(command_, ": unknown option '", name, "' (see blobcast ", command_, " --help)");
      const Option& o = it->second;
      if (!o.takes_value) {
        if (eq != std::string::npos) usage_fail(name, ": takes no value ('", a, "')");
        o.set("");
        continue;
      }
      if (eq != std::string::npos) {
        o.set(a.substr(eq + 1));
      } else {
        if (i + 1 >= args.size()) usage_fail(name, ": missing value");
        o.set(args[++i]);
      }
      continue;
    }
    if (!positional_) usage_fail(command_, ": unexpected argument '", a, "' (see blobcast ", command_, " --help)");
    positional_(a);
  }
  return true;
}

}  // namespace bc
