#include "io/read_file.h"

#include <filesystem>
#include <fstream>
#include <vector>

#include "core/error.h"

namespace bc {
namespace {

namespace fs = std::filesystem;

// Reads `in` to its end into `text`: first `size` bytes straight (when the size is known),
// then in chunks. False on a read error.
bool read_stream(std::ifstream& in, uint64_t size, uint64_t max_bytes, std::string& text, const std::string& path)
{
  if (size > 0) {
    text.resize(static_cast<size_t>(size));
    in.read(text.data(), static_cast<std::streamsize>(size));
    text.resize(static_cast<size_t>(in.gcount()));
  }
  std::vector<char> chunk(1 << 16);
  while (in && (in.read(chunk.data(), static_cast<std::streamsize>(chunk.size())) || in.gcount() > 0)) {
    text.append(chunk.data(), static_cast<size_t>(in.gcount()));
    if (text.size() > max_bytes)
      fail(path, ": file of more than ", text.size(), " bytes exceeds the limit of ", max_bytes, " bytes");
  }
  return !in.bad();
}

}  // namespace

std::string read_file(const std::string& path, const std::string& what, uint64_t max_bytes)
{
  std::error_code ec;
  fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) fail(path, ": cannot open the ", what, " (no such file)");
  if (fs::is_directory(st)) fail(path, ": is a folder, not a ", what);
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, ": cannot open the ", what, " (not readable)");
  uint64_t size = 0;
  if (fs::is_regular_file(st)) {
    size = fs::file_size(path, ec);
    if (ec) size = 0;
    if (size > max_bytes) fail(path, ": file of ", size, " bytes exceeds the limit of ", max_bytes, " bytes");
  }
  std::string text;
  if (!read_stream(in, size, max_bytes, text, path) || text.size() < size)
    fail(path, ": read error after ", text.size(), " of ", size, " bytes");
  return text;
}

std::optional<std::string> read_file_if_present(const std::string& path)
{
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return std::nullopt;
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  uint64_t size = fs::file_size(path, ec);
  std::string text;
  if (!read_stream(in, ec ? 0 : size, std::numeric_limits<uint64_t>::max(), text, path)) return std::nullopt;
  return text;
}

}  // namespace bc
