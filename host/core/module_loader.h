#pragma once
// blobcast's on-demand modules: the parts that pull large libraries (OpenImageIO ~250 shared
// libraries, Ceres, GLFW + OpenGL) are shared objects loaded only by the command that needs them,
// so `blobcast render` and `blobcast devices` start in milliseconds. A module is looked for next
// to the running executable, then in ../lib/blobcast (an installed layout).
#include <string>

namespace bc {

// The address of `symbol` in module `file` (e.g. "blobcast-fit.so"), loaded once per process.
// `needed_for` says what wants it, for the message. Fails naming the paths tried and dlerror().
void* module_symbol(const std::string& file, const char* symbol, const std::string& needed_for);

// Fails as module_symbol does when `file` is in neither place, without loading it: a command
// checks its outputs' modules before the work (loading one then would wait on the dynamic loader's
// lock while the OpenCL implementation loads beside it).
void check_module_present(const std::string& file, const std::string& needed_for);

template <typename Function>
Function* module_function(const std::string& file, const char* symbol, const std::string& needed_for)
{
  return reinterpret_cast<Function*>(module_symbol(file, symbol, needed_for));
}

// The entry of a command module (fit, view, bench): main's argc and argv, the command at argv[1].
using CommandEntry = int(int argc, char** argv);
constexpr const char* kCommandEntrySymbol = "blobcast_command_main";

}  // namespace bc
