#include "io/gzip.h"

#include <algorithm>
#include <cstring>

#include "core/error.h"

namespace bc {

bool is_gzip(std::string_view data)
{
  return data.size() >= 2 && static_cast<unsigned char>(data[0]) == 0x1f && static_cast<unsigned char>(data[1]) == 0x8b;
}

GzipInflater::GzipInflater(std::string_view gz, const std::string& source) : in_(gz), src_(source)
{
  std::memset(&zs_, 0, sizeof(zs_));
  if (inflateInit2(&zs_, 15 + 16) != Z_OK) fail(src_, ": cannot start gzip decompression");
}

GzipInflater::~GzipInflater() { inflateEnd(&zs_); }

void GzipInflater::ensure(uint64_t n)
{
  while (out_.size() < n && !done_) {
    size_t old = out_.size();
    size_t chunk = static_cast<size_t>(std::clamp<uint64_t>(n - old, 1 << 16, 1 << 26));
    out_.resize(old + chunk);
    size_t got = step(out_.data() + old, chunk, old);
    out_.resize(old + got);
  }
}

void GzipInflater::finish()
{
  char scratch[1 << 16];
  size_t total = out_.size();
  while (!done_) total += step(scratch, sizeof scratch, total);
}

size_t GzipInflater::step(char* dst, size_t cap, size_t produced_so_far)
{
  if (zs_.avail_in == 0) {
    size_t feed = std::min<size_t>(in_.size() - in_pos_, 1u << 30);
    zs_.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in_.data() + in_pos_));
    zs_.avail_in = static_cast<uInt>(feed);
    in_pos_ += feed;
  }
  zs_.next_out = reinterpret_cast<Bytef*>(dst);
  zs_.avail_out = static_cast<uInt>(cap);
  int rc = inflate(&zs_, Z_NO_FLUSH);
  size_t got = cap - zs_.avail_out;
  bool input_left = zs_.avail_in > 0 || in_pos_ < in_.size();
  if (rc == Z_STREAM_END) {
    // A further gzip member (concatenated streams) goes on; anything else after the end is ignored.
    const unsigned char* next =
        zs_.avail_in > 0 ? zs_.next_in : reinterpret_cast<const unsigned char*>(in_.data() + in_pos_);
    size_t rest = zs_.avail_in > 0 ? zs_.avail_in : in_.size() - in_pos_;
    if (input_left && rest >= 2 && next[0] == 0x1f && next[1] == 0x8b) inflateReset(&zs_);
    else done_ = true;
  } else if (rc == Z_BUF_ERROR && !input_left) {
    fail(src_, ": truncated gzip data: the compressed stream ends after ", produced_so_far + got, " decompressed bytes");
  } else if (rc != Z_OK) {
    fail(src_, ": corrupt gzip data near compressed byte offset ", in_pos_ - zs_.avail_in, ": ",
         zs_.msg ? zs_.msg : "inflate failed");
  }
  return got;
}

}  // namespace bc
