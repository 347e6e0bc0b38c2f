#pragma once
// Writes files atomically: a temporary file in the same folder, then rename, so a failed write
// never leaves a partial file behind.
#include <functional>
#include <string>

namespace bc {

// Before any work: path's folder exists. Fails naming path and the folder.
void check_output_folder(const std::string& path);
void write_file_atomically(const std::string& path, const std::string& contents);

// Calls write(temporary) with a path in path's folder that keeps path's extension (writers that
// pick the format by extension see the right one), then renames the temporary onto path. If write
// throws or the rename fails, the temporary is removed and the error names path (and the
// writer's message, naming the temporary).
void write_through_temporary(const std::string& path, const std::function<void(const std::string&)>& write);

}  // namespace bc
