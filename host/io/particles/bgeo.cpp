// Houdini classic BGEO (V5) particle files, gzip-compressed or not.
#include <cstdint>
#include <cstring>
#include <memory>
#include <string_view>

#include "core/error.h"
#include "io/byte_order.h"
#include "io/gzip.h"
#include "io/particles/particle_formats.h"

namespace bc::particles {
namespace {

struct BgeoAttribute {
  std::string name;
  int size = 0;  // components
  int type = 0;  // 0 float, 1 int, 4 indexed string, 5 vector
  uint64_t offset = 0;  // byte offset inside a point record
  size_t def_offset = 0;
};

class BgeoReader {
 public:
  BgeoReader(std::string_view data, const std::string& source, ParticleSet& out) : raw_(data), src_(source), out_(out)
  {
  }

  void parse()
  {
    if (is_gzip(raw_)) gz_ = std::make_unique<GzipInflater>(raw_, src_);
    const char* m = need(0, 4, "the magic number");
    if (std::memcmp(m, "Bgeo", 4) != 0) {
      if (static_cast<unsigned char>(m[0]) == 0x7f && std::memcmp(m + 1, "NSJ", 3) == 0)
        bad(0, "this is the JSON-based BGEO format (Houdini 12+), which is not supported: save classic .bgeo (V5)");
      bad(0, "not a BGEO file (no 'Bgeo' magic", gz_ ? " after gzip decompression)" : " and not gzip-compressed)");
    }
    const char* v = need(4, 5, "the version");
    if (v[0] != 'V') bad(4, "unsupported BGEO version character ", printable(std::string_view(v, 1)), " (expected 'V')");
    int32_t version = load_bytes<int32_t>(v + 1, true);
    if (version != 5) bad(5, "unsupported BGEO version ", version, " (expected 5)");
    const char* h = need(9, 32, "the header counts");
    static const char* names[8] = {"points", "primitives", "point groups", "primitive groups",
                                   "point attributes", "vertex attributes", "primitive attributes", "detail attributes"};
    int32_t counts[8];
    for (int i = 0; i < 8; ++i) {
      counts[i] = load_bytes<int32_t>(h + 4 * i, true);
      if (counts[i] < 0) bad(9 + 4 * i, "negative count of ", names[i], ": ", counts[i]);
    }
    const uint64_t npoints = static_cast<uint64_t>(counts[0]);

    uint64_t off = 41, point_bytes = 16;  // x y z w
    std::vector<BgeoAttribute> attrs;
    for (int32_t a = 0; a < counts[4]; ++a) {
      BgeoAttribute at;
      at.def_offset = off;
      uint16_t len = load_bytes<uint16_t>(need(off, 2, "an attribute name length"), true);
      at.name.assign(need(off + 2, len, "an attribute name"), len);
      off += 2 + len;
      const char* p = need(off, 6, "an attribute definition");
      at.size = load_bytes<uint16_t>(p, true);
      at.type = load_bytes<int32_t>(p + 2, true);
      off += 6;
      if (at.type == 0 || at.type == 1 || at.type == 5) {
        need(off, 4ull * at.size, "the attribute defaults");
        off += 4ull * at.size;
      } else if (at.type == 4) {  // indexed string: a table of strings, then an index per point
        int32_t strings = load_bytes<int32_t>(need(off, 4, "a string table size"), true);
        if (strings < 0) bad(off, "attribute ", printable(at.name), ": negative string count ", strings);
        off += 4;
        for (int32_t s = 0; s < strings; ++s) {
          uint16_t sl = load_bytes<uint16_t>(need(off, 2, "a string length"), true);
          need(off + 2, sl, "a string");
          off += 2 + sl;
        }
      } else {
        bad(at.def_offset, "attribute ", printable(at.name), ": unsupported attribute type ", at.type,
            " (expected 0 float, 1 int, 4 indexed string or 5 vector)");
      }
      at.offset = point_bytes;
      point_bytes += 4ull * at.size;
      attrs.push_back(std::move(at));
    }

    // Refuse a count the file cannot hold, before anything is decompressed or allocated.
    uint64_t body = npoints * point_bytes;  // < 2^31 * 2^34: no overflow
    if (gz_) {
      uint64_t most = 1032 * static_cast<uint64_t>(raw_.size()) + 4096;  // deflate's largest ratio
      if (off + body > most)
        bad(9, "the header claims ", npoints, " points of ", point_bytes, " bytes (", off + body,
            " bytes), more than a gzip file of ", raw_.size(), " bytes can hold (wrong count or truncated file)");
    } else if (off + body > raw_.size()) {
      bad(9, "the header claims ", npoints, " points of ", point_bytes, " bytes (", off + body,
          " bytes) but the file has only ", raw_.size(), " bytes (wrong count or truncated file)");
    }
    check_count(src_, "header", npoints);
    need(off, body, "the point data");

    int radius = -1, strength = -1, velocity = -1;
    for (size_t i = 0; i < attrs.size(); ++i) {
      const BgeoAttribute& at = attrs[i];
      Attr kind = attribute_of(at.name);
      if (kind == Attr::None) continue;
      int want = kind == Attr::Velocity ? 3 : 1;
      if ((at.type != 0 && at.type != 5) || at.size != want)
        bad(at.def_offset, "attribute ", printable(at.name), " must be ", want, " float", want == 1 ? "" : "s", ", got type ",
            at.type, " with ", at.size, " components");
      int& slot = kind == Attr::Radius ? radius : kind == Attr::Strength ? strength : velocity;
      if (slot >= 0) bad(at.def_offset, "attribute ", printable(at.name), ": a second attribute of this kind");
      slot = static_cast<int>(i);
    }

    if (gz_) gz_->finish();
    std::string_view d = gz_ ? std::string_view(gz_->data()) : raw_;
    out_.positions.resize(npoints);
    if (radius >= 0) out_.radius.resize(npoints);
    if (strength >= 0) out_.strength.resize(npoints);
    if (velocity >= 0) out_.velocity.resize(npoints);
    for (uint64_t i = 0; i < npoints; ++i) {
      uint64_t base = off + i * point_bytes;
      const char* p = d.data() + base;
      auto where = [&] { return location(base); };
      glm::dvec3 pos(load_bytes<float>(p, true), load_bytes<float>(p + 4, true), load_bytes<float>(p + 8, true));
      check_position(src_, i, pos, where);
      out_.positions[i] = pos;
      if (radius >= 0) {
        out_.radius[i] = load_bytes<float>(p + attrs[radius].offset, true);
        check_radius(src_, i, out_.radius[i], where);
      }
      if (strength >= 0) {
        out_.strength[i] = load_bytes<float>(p + attrs[strength].offset, true);
        check_strength(src_, i, out_.strength[i], where);
      }
      if (velocity >= 0) {
        const char* q = p + attrs[velocity].offset;
        out_.velocity[i] = {load_bytes<float>(q, true), load_bytes<float>(q + 4, true), load_bytes<float>(q + 8, true)};
      }
    }
  }

 private:
  std::string location(uint64_t off) const
  {
    return "byte offset " + std::to_string(off) + (gz_ ? " (decompressed)" : "");
  }
  template <typename... Parts>
  [[noreturn]] void bad(uint64_t off, const Parts&... parts) const
  {
    fail(src_, ": ", location(off), ": ", parts...);
  }

  // n bytes at off, decompressing as far as needed; fails when the data ends first.
  const char* need(uint64_t off, uint64_t n, const char* what)
  {
    if (gz_) gz_->ensure(off + n);
    std::string_view d = gz_ ? std::string_view(gz_->data()) : raw_;
    if (off + n > d.size())
      bad(off, "truncated: ", what, " needs ", n, " bytes but the ", gz_ ? "decompressed " : "", "data ends at byte ",
          d.size());
    return d.data() + off;
  }

  std::string_view raw_;
  const std::string& src_;
  ParticleSet& out_;
  std::unique_ptr<GzipInflater> gz_;
};

}  // namespace

void read_bgeo(std::string_view data, const std::string& source, ParticleSet& out)
{
  BgeoReader(data, source, out).parse();
}

}  // namespace bc::particles
