#include "view/screenshot.h"

#include <cstdio>
#include <filesystem>

#include "core/error.h"
#include "io/atomic_file.h"
#include "io/png_file.h"

namespace bc {

namespace fs = std::filesystem;

void write_rgba8_png(const std::string& path, int width, int height, const std::vector<unsigned char>& rgba)
{
  if (rgba.size() != static_cast<size_t>(width) * height * 4) fail(path, ": screenshot has the wrong size");
  write_through_temporary(path, [&](const std::string& tmp) { write_png_rgba8(tmp, width, height, rgba.data()); });
}

std::string next_capture_base(const std::string& dir)
{
  if (!fs::is_directory(dir)) fail("--save-dir ", dir, ": not a folder");
  for (int n = 1; n < 100000; ++n) {
    char name[32];
    std::snprintf(name, sizeof name, "view_%04d", n);
    fs::path base = fs::path(dir) / name;
    if (!fs::exists(base.string() + ".png") && !fs::exists(base.string() + ".json")) return base.string();
  }
  fail("--save-dir ", dir, ": view_0001 .. view_99999 all exist");
}

}  // namespace bc
