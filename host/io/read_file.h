#pragma once
// Reading a whole file into memory, the one way every reader does it, with one set of
// messages naming the file, what it is and the cause.
#include <cstdint>
#include <limits>
#include <optional>
#include <string>

namespace bc {

// The whole file as bytes. `what` names it in messages ("scene file", "mesh file"):
//   PATH: cannot open the WHAT (no such file)        PATH: is a folder, not a WHAT
//   PATH: cannot open the WHAT (not readable)        PATH: read error after N of M bytes
//   PATH: file of N bytes exceeds the limit of MAX bytes
// A regular file is read straight into the string (a large file once, not copied); pipes and
// other files of unknown size in chunks to their end.
std::string read_file(const std::string& path, const std::string& what,
                      uint64_t max_bytes = std::numeric_limits<uint64_t>::max());

// The whole file, or nothing when it is absent or cannot be read (caches, optional overrides).
std::optional<std::string> read_file_if_present(const std::string& path);

}  // namespace bc
