#include "io/atomic_file.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "core/error.h"

namespace bc {

void check_output_folder(const std::string& path)
{
  namespace fs = std::filesystem;
  fs::path dir = fs::path(path).parent_path();
  if (!dir.empty() && !fs::is_directory(dir))
    fail(path, ": output folder '", dir.string(), fs::exists(dir) ? "' is not a folder" : "' does not exist");
}

void write_through_temporary(const std::string& path, const std::function<void(const std::string&)>& write)
{
  namespace fs = std::filesystem;
  fs::path target(path);
  fs::path dir = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  if (!fs::is_directory(dir)) fail(path, ": output folder '", dir.string(), "' does not exist");
  fs::path tmp =
      dir / ("." + target.stem().string() + ".tmp" + std::to_string(getpid()) + target.extension().string());
  std::error_code ignored;
  try {
    write(tmp.string());
  } catch (const std::exception& e) {
    fs::remove(tmp, ignored);
    fail(path, ": ", e.what());  // the writer's message names the temporary
  }
  std::error_code ec;
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ignored);
    fail(path, ": cannot move the written file into place (", ec.message(), ")");
  }
}

void write_file_atomically(const std::string& path, const std::string& contents)
{
  write_through_temporary(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) fail("cannot create the temporary file ", tmp, " (", std::strerror(errno), ")");
    out << contents;
    out.flush();
    if (!out) fail("write error on ", tmp);
  });
}

}  // namespace bc
