#include "view/screenshot.h"

#include <OpenImageIO/imageio.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include "core/error.h"

namespace bc {

namespace fs = std::filesystem;

void write_rgba8_png(const std::string& path, int width, int height, const std::vector<unsigned char>& rgba)
{
  if (rgba.size() != static_cast<size_t>(width) * height * 4) fail(path, ": screenshot has the wrong size");
  fs::path target(path);
  fs::path dir = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  if (!fs::is_directory(dir)) fail(path, ": output folder '", dir.string(), "' does not exist");
  fs::path tmp = dir / ("." + target.stem().string() + ".tmp" + std::to_string(getpid()) + ".png");
  OIIO::ImageSpec spec(width, height, 4, OIIO::TypeDesc::UINT8);
  auto out = OIIO::ImageOutput::create(tmp.string());
  if (!out) fail(path, ": OpenImageIO cannot create a PNG writer: ", OIIO::geterror());
  bool ok = out->open(tmp.string(), spec) && out->write_image(OIIO::TypeDesc::UINT8, rgba.data()) && out->close();
  std::error_code ec;
  if (!ok) {
    std::string why = out->geterror();
    fs::remove(tmp, ec);
    fail(path, ": writing the screenshot failed: ", why);
  }
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    fail(path, ": cannot move the screenshot into place: ", ec.message());
  }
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
