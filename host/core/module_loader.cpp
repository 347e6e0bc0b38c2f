#include "core/module_loader.h"

#include <dlfcn.h>
#include <unistd.h>

#include <filesystem>
#include <map>
#include <mutex>
#include <system_error>

#include "core/error.h"

namespace bc {
namespace {

namespace fs = std::filesystem;

fs::path executable_folder()
{
  std::error_code ec;
  fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) fail("cannot find the running executable (/proc/self/exe: ", ec.message(), ")");
  return exe.parent_path();
}

// The folder of the binary that holds this code: the executable, or the Python package's
// extension module (which keeps its modules beside it).
fs::path code_folder()
{
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&code_folder), &info) && info.dli_fname && info.dli_fname[0] == '/')
    return fs::path(info.dli_fname).parent_path();
  return executable_folder();
}

// The module's path: beside this code, then in ../lib/blobcast; fails naming both.
fs::path find_module(const std::string& file, const std::string& needed_for)
{
  fs::path here = code_folder();
  const fs::path candidates[] = {here / file, (here / ".." / "lib" / "blobcast" / file).lexically_normal()};
  for (const fs::path& path : candidates)
    if (fs::exists(path)) return path;
  fail(needed_for, ": the module ", file, " is missing (looked for ", candidates[0].string(), " and ",
       candidates[1].string(), "; build it with `cmake --build BUILD --target blobcast`)");
}

void* load_module(const std::string& file, const std::string& needed_for)
{
  fs::path path = find_module(file, needed_for);
  // RTLD_NOW: a symbol the module lacks is reported here, not as a crash mid-command.
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) fail(needed_for, ": cannot load the module ", path.string(), ": ", dlerror());
  return handle;
}

}  // namespace

void check_module_present(const std::string& file, const std::string& needed_for) { find_module(file, needed_for); }

void* module_symbol(const std::string& file, const char* symbol, const std::string& needed_for)
{
  static std::mutex mutex;
  static std::map<std::string, void*> loaded;  // never unloaded: their code may be on a stack
  std::lock_guard<std::mutex> lock(mutex);
  void*& handle = loaded[file];
  if (!handle) handle = load_module(file, needed_for);
  dlerror();
  void* address = dlsym(handle, symbol);
  if (!address) {
    const char* why = dlerror();
    fail(needed_for, ": the module ", file, " has no symbol '", symbol, "'", why ? std::string(": ") + why : "");
  }
  return address;
}

}  // namespace bc
