#pragma once
// Writes a whole text file atomically: a temporary file in the same folder, then rename,
// so a failed write never leaves a partial file behind.
#include <string>

namespace bc {

void write_file_atomically(const std::string& path, const std::string& contents);

}  // namespace bc
