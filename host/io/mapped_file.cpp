#include "io/mapped_file.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>

#include "core/error.h"
#include "io/read_file.h"

namespace bc {
namespace {

void on_sigbus(int)
{
  // Only async-signal-safe calls here.
  static const char message[] = "blobcast: error: a mapped input file was truncated while it was read\n";
  ssize_t ignored = write(STDERR_FILENO, message, sizeof message - 1);
  (void)ignored;
  _exit(1);
}

void install_sigbus_handler()
{
  static const bool installed = [] {
    struct sigaction sa = {};
    sa.sa_handler = on_sigbus;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGBUS, &sa, nullptr);
    return true;
  }();
  (void)installed;
}

}  // namespace

MappedFile::MappedFile(const std::string& path, const std::string& what, uint64_t max_bytes)
{
  std::error_code ec;
  uint64_t size = std::filesystem::is_regular_file(path, ec) ? std::filesystem::file_size(path, ec) : 0;
  if (ec || size < kMinMappedBytes || size > max_bytes) {
    owned_ = read_file(path, what, max_bytes);  // its checks and messages
    return;
  }
  int fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    owned_ = read_file(path, what, max_bytes);
    return;
  }
  struct stat st = {};
  if (fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && static_cast<uint64_t>(st.st_size) >= kMinMappedBytes &&
      static_cast<uint64_t>(st.st_size) <= max_bytes) {
    install_sigbus_handler();
    void* p = mmap(nullptr, static_cast<size_t>(st.st_size), PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
    if (p != MAP_FAILED) {
      map_ = p;
      size_ = static_cast<size_t>(st.st_size);
    }
  }
  close(fd);
  if (!map_) owned_ = read_file(path, what, max_bytes);
}

MappedFile::~MappedFile()
{
  if (map_) munmap(map_, size_);
}

}  // namespace bc
