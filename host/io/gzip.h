#pragma once
// gzip decompression on demand (zlib), for the compressed formats (.bgeo.gz and the like).
#include <zlib.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace bc {

// The data starts with the gzip magic number (1f 8b).
bool is_gzip(std::string_view data);

// Streams a gzip file's decompressed bytes on demand, so that memory follows the data that
// is really there and never what a header claims. Concatenated gzip members are one stream.
// Errors name `source` and the cause (truncated, corrupt, with the offset).
class GzipInflater {
 public:
  // `gz` and `source` must outlive the inflater.
  GzipInflater(std::string_view gz, const std::string& source);
  ~GzipInflater();
  GzipInflater(const GzipInflater&) = delete;
  GzipInflater& operator=(const GzipInflater&) = delete;

  // The bytes decompressed so far.
  const std::string& data() const { return out_; }

  // Decompresses until at least n bytes are there, or the stream ends.
  void ensure(uint64_t n);

  // Decompresses (and drops) the rest, so that a truncated or corrupt stream, or a wrong
  // checksum, is reported even when all the bytes needed were already there.
  void finish();

 private:
  // One inflate call into [dst, dst + cap); returns the bytes produced.
  size_t step(char* dst, size_t cap, size_t produced_so_far);

  std::string_view in_;
  const std::string& src_;
  z_stream zs_;
  size_t in_pos_ = 0;
  std::string out_;
  bool done_ = false;
};

}  // namespace bc
