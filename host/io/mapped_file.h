#pragma once
// A large input file's bytes without copying them: the page cache's own pages, mapped
// read-only. Reading a 56 MB particle file into a string cost 40-55 ms here (the copy and the
// fresh memory it faults in), mapping it 4-8 ms: a third of a whole binary particle read.
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>

namespace bc {

class MappedFile {
 public:
  // Regular files of at least kMinMappedBytes are mapped; others (small files, pipes, /proc)
  // are read with read_file, whose checks and messages both paths share. Once a file has been
  // mapped, a SIGBUS (another program truncated a file under its mapping) ends the process
  // with "blobcast: error: a mapped input file was truncated while it was read" and status 1
  // instead of a crash.
  MappedFile(const std::string& path, const std::string& what, uint64_t max_bytes = std::numeric_limits<uint64_t>::max());
  ~MappedFile();
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;

  std::string_view bytes() const { return map_ ? std::string_view(static_cast<const char*>(map_), size_) : std::string_view(owned_); }
  bool mapped() const { return map_ != nullptr; }

  static constexpr uint64_t kMinMappedBytes = 1 << 20;

 private:
  void* map_ = nullptr;
  size_t size_ = 0;
  std::string owned_;
};

}  // namespace bc
