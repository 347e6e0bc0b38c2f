// make_wrapping_buffer (cl/cl_objects.h): on a CPU device a page-aligned host array becomes the
// buffer itself, with no copy (the buffer then reads what the host array holds now), a
// misaligned one is copied as make_buffer copies it; and a frame's arrays, which the renderer
// wraps, are page-aligned (core/page_aligned.h), the large ones in mappings advised for huge
// pages. The pixels through wrapped buffers are every other device test's.
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <numeric>
#include <string>
#include <vector>

#include "cl/cl_objects.h"
#include "core/page_aligned.h"
#include "render/frame_setup.h"
#include "test_support.h"

namespace bc::test {
namespace {

std::vector<uint32_t> read_back(ClRuntime& rt, cl_mem buffer, size_t count)
{
  std::vector<uint32_t> out(count);
  cl_check(clEnqueueReadBuffer(rt.queue(), buffer, CL_TRUE, 0, count * sizeof(uint32_t), out.data(), 0, nullptr,
                               nullptr),
           "clEnqueueReadBuffer(test)");
  return out;
}

bool page_aligned(const void* p) { return reinterpret_cast<uintptr_t>(p) % kPageAlignment == 0; }

TEST(WrappingBuffer, PageAlignedArrayOnACpuDeviceIsTheBufferItself)
{
  ClRuntime& rt = runtime();
  ASSERT_EQ(rt.device_info().type, "CPU") << "the tests run on PoCL's CPU device";
  ASSERT_GT(rt.base_address_alignment(), 0u);
  PageAlignedVector<uint32_t> host(4096);
  std::iota(host.begin(), host.end(), 0u);
  ASSERT_TRUE(page_aligned(host.data()));
  size_t total = 0;
  ClBuffer buffer;
  EXPECT_TRUE(make_wrapping_buffer(rt, buffer, host.size() * sizeof(uint32_t), host.data(), "test array", "-", total));
  EXPECT_EQ(total, host.size() * sizeof(uint32_t));
  host[17] = 123456789u;  // after creation: only a buffer over the host's memory sees it
  std::vector<uint32_t> seen = read_back(rt, buffer.h, host.size());
  EXPECT_EQ(seen[17], 123456789u);
  EXPECT_EQ(seen[4095], 4095u);
}

TEST(WrappingBuffer, MisalignedArrayIsCopied)
{
  ClRuntime& rt = runtime();
  PageAlignedVector<uint32_t> host(4097);
  std::iota(host.begin(), host.end(), 0u);
  const uint32_t* misaligned = host.data() + 1;  // 4 bytes past a page: below any base alignment but 4
  ASSERT_GT(rt.base_address_alignment(), sizeof(uint32_t));
  size_t total = 0;
  ClBuffer buffer;
  EXPECT_FALSE(make_wrapping_buffer(rt, buffer, 4096 * sizeof(uint32_t), misaligned, "test array", "-", total));
  host[18] = 987654321u;  // the copy was taken before
  std::vector<uint32_t> seen = read_back(rt, buffer.h, 4096);
  EXPECT_EQ(seen[17], 18u);
  EXPECT_EQ(seen[0], 1u);
}

// An output buffer over an aligned host array: what the device writes (here clEnqueueFillBuffer)
// is in the array after read_wrapped_output, with no read-back; a misaligned array is left alone
// and the device's own buffer holds the writes.
TEST(WrappingBuffer, OutputBufferWritesIntoAnAlignedHostArray)
{
  ClRuntime& rt = runtime();
  PageAlignedVector<uint32_t> host(4097, 7u);
  const size_t bytes = 4096 * sizeof(uint32_t);
  const uint32_t pattern = 0xC0FFEEu;
  size_t total = 0;
  ClBuffer in_place;
  ASSERT_TRUE(make_wrapping_output_buffer(rt, in_place, bytes, host.data(), "test output", "-", total));
  EXPECT_EQ(total, bytes);
  cl_check(clEnqueueFillBuffer(rt.queue(), in_place.h, &pattern, sizeof pattern, 0, bytes, 0, nullptr, nullptr),
           "clEnqueueFillBuffer(test)");
  read_wrapped_output(rt, in_place.h, bytes, host.data(), "test output");
  EXPECT_EQ(host[0], pattern);
  EXPECT_EQ(host[4095], pattern);
  EXPECT_EQ(host[4096], 7u) << "past the buffer";

  PageAlignedVector<uint32_t> other(4097, 7u);
  ClBuffer copied;
  ASSERT_FALSE(make_wrapping_output_buffer(rt, copied, bytes, other.data() + 1, "test output", "-", total));
  cl_check(clEnqueueFillBuffer(rt.queue(), copied.h, &pattern, sizeof pattern, 0, bytes, 0, nullptr, nullptr),
           "clEnqueueFillBuffer(test)");
  std::vector<uint32_t> seen = read_back(rt, copied.h, 4096);
  EXPECT_EQ(seen[0], pattern);
  EXPECT_EQ(other[1], 7u) << "a buffer that does not wrap the array never writes it";
}

TEST(WrappingBuffer, EmptyArrayGetsTheStandInBuffer)
{
  ClRuntime& rt = runtime();
  size_t total = 0;
  ClBuffer buffer;
  EXPECT_FALSE(make_wrapping_buffer(rt, buffer, 0, nullptr, "empty list", "-", total));
  EXPECT_NE(buffer.h, nullptr);
}

TEST(WrappingBuffer, FrameArraysArePageAligned)
{
  Scene s = basic_scene(BC_KERNEL_BLOB, BC_MODE_SUM, 0.5, 64);
  s.nodes = {{{0, 0, 0}, 1, 1}, {{0.8, 0, 0}, 1, 1}, {{0, 0.7, 0.2}, 0.5, 1}};
  s.node_velocity = {{0, 1, 0}, {0, 0, 3}, {4, 0, 3}};
  s.material.color_by = "velocity";
  FrameSetup frame = prepare_frame(s, Binning::Host);
  ASSERT_FALSE(frame.bins.node_index.empty());
  ASSERT_FALSE(frame.bins.pixel_mask.empty());
  ASSERT_EQ(frame.node_colors.size(), 3u);
  EXPECT_TRUE(page_aligned(frame.nodes.data()));
  EXPECT_TRUE(page_aligned(frame.node_colors.data()));
  EXPECT_TRUE(page_aligned(frame.bins.offset.data()));
  EXPECT_TRUE(page_aligned(frame.bins.node_index.data()));
  EXPECT_TRUE(page_aligned(frame.bins.pixel_mask.data()));
}

// The flags of the mapping that holds p, from /proc/self/smaps ("" when none holds it).
std::string mapping_flags(const void* p)
{
  std::ifstream smaps("/proc/self/smaps");
  const uintptr_t a = reinterpret_cast<uintptr_t>(p);
  bool inside = false;
  for (std::string line; std::getline(smaps, line);) {
    uintptr_t lo = 0, hi = 0;
    if (std::sscanf(line.c_str(), "%lx-%lx ", &lo, &hi) == 2 && line.find('-') < line.find(' ')) {
      inside = a >= lo && a < hi;
    } else if (inside && line.rfind("VmFlags:", 0) == 0) {
      return line;
    }
  }
  return "";
}

// Arrays of 2 MiB and more: 2 MiB-aligned and advised for huge pages (VmFlags "hg", whether or not
// the system grants them); smaller ones keep the page-aligned heap block. Written and read back
// across the whole length, grown by reallocation, and freed (the mapping goes).
TEST(WrappingBuffer, LargeArraysAreAdvisedForHugePages)
{
  PageAlignedVector<uint64_t> small(kHugePage / sizeof(uint64_t) / 2);
  EXPECT_TRUE(page_aligned(small.data()));
  EXPECT_EQ(mapping_flags(small.data()).find(" hg"), std::string::npos) << mapping_flags(small.data());
  PageAlignedVector<uint64_t> large(kHugePage / sizeof(uint64_t) * 3 / 2 + 5);
  const void* first = large.data();
  EXPECT_EQ(reinterpret_cast<uintptr_t>(first) % kHugePage, 0u);
  EXPECT_NE(mapping_flags(first).find(" hg"), std::string::npos) << mapping_flags(first);
  for (size_t k = 0; k < large.size(); ++k) large[k] = k * 3;
  large.resize(large.size() * 2, 7);  // a new mapping, the old one unmapped
  for (size_t k = 0; k < large.size() / 2; ++k) ASSERT_EQ(large[k], k * 3) << k;
  EXPECT_EQ(large.back(), 7u);
  EXPECT_EQ(reinterpret_cast<uintptr_t>(large.data()) % kHugePage, 0u);
  EXPECT_NE(mapping_flags(large.data()).find(" hg"), std::string::npos);
  const void* second = large.data();
  PageAlignedVector<uint64_t>().swap(large);
  EXPECT_EQ(mapping_flags(second).find(" hg"), std::string::npos) << "the array's mapping outlived it";
}

}  // namespace
}  // namespace bc::test
