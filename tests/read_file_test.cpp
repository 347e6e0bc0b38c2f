// io/read_file.h: whole files, pipes, and the messages every reader shares.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <thread>

#include "core/error.h"
#include "io/mapped_file.h"
#include "io/read_file.h"

namespace bc::test {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const char* name)
{
  fs::path d = fs::path(BLOBCAST_TEST_OUTPUT_DIR) / "read_file" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string error_of(const std::string& path, uint64_t max_bytes = UINT64_MAX)
{
  try {
    read_file(path, "test file", max_bytes);
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ReadFile, ReturnsEveryByte)
{
  fs::path d = fresh_dir("bytes");
  std::string bytes;
  for (int i = 0; i < 200000; ++i) bytes += static_cast<char>((i * 7919) & 0xff);  // NULs included
  std::ofstream(d / "f.bin", std::ios::binary) << bytes;
  EXPECT_EQ(read_file((d / "f.bin").string(), "test file"), bytes);
  EXPECT_EQ(read_file_if_present((d / "f.bin").string()).value_or(""), bytes);
  std::ofstream(d / "empty.bin", std::ios::binary).flush();
  EXPECT_EQ(read_file((d / "empty.bin").string(), "test file"), "");
}

TEST(ReadFile, ReadsAPipeToItsEnd)
{
  fs::path d = fresh_dir("pipe");
  fs::path fifo = d / "fifo";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  std::string text(100000, 'x');
  std::thread writer([&] { std::ofstream(fifo, std::ios::binary) << text; });
  std::string got = read_file(fifo.string(), "test file");
  writer.join();
  EXPECT_EQ(got, text);
}

TEST(ReadFile, FailuresNameTheFileWhatItIsAndTheCause)
{
  fs::path d = fresh_dir("errors");
  std::string missing = (d / "none.txt").string();
  EXPECT_EQ(error_of(missing), missing + ": cannot open the test file (no such file)");
  EXPECT_FALSE(read_file_if_present(missing).has_value());
  EXPECT_EQ(error_of(d.string()), d.string() + ": is a folder, not a test file");
  EXPECT_FALSE(read_file_if_present(d.string()).has_value());
  std::ofstream(d / "big.txt") << std::string(1000, 'b');
  EXPECT_EQ(error_of((d / "big.txt").string(), 999),
            (d / "big.txt").string() + ": file of 1000 bytes exceeds the limit of 999 bytes");
  EXPECT_EQ(read_file((d / "big.txt").string(), "test file", 1000).size(), 1000u);
}

// io/mapped_file.h: a large regular file is mapped and gives the same bytes as read_file; a
// small one, a folder, a missing file and one over the limit take read_file's path and messages.
TEST(MappedFile, LargeFilesAreMappedSmallOnesReadWithTheSameBytesAndMessages)
{
  fs::path d = fresh_dir("mapped");
  std::string big;
  for (uint64_t i = 0; i < MappedFile::kMinMappedBytes + 12345; ++i) big += static_cast<char>((i * 2654435761u) >> 13);
  std::ofstream(d / "big.bin", std::ios::binary) << big;
  std::ofstream(d / "small.bin", std::ios::binary) << "tiny";
  {
    MappedFile m((d / "big.bin").string(), "test file");
    EXPECT_TRUE(m.mapped());
    ASSERT_EQ(m.bytes().size(), big.size());
    EXPECT_TRUE(m.bytes() == big);
  }
  MappedFile small((d / "small.bin").string(), "test file");
  EXPECT_FALSE(small.mapped());
  EXPECT_EQ(small.bytes(), "tiny");
  auto message = [](const fs::path& p, uint64_t max = UINT64_MAX) {
    try {
      MappedFile m(p.string(), "test file", max);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_EQ(message(d / "missing.bin"), error_of((d / "missing.bin").string()));
  EXPECT_EQ(message(d), error_of(d.string()));
  EXPECT_EQ(message(d / "big.bin", 1000), error_of((d / "big.bin").string(), 1000));
  EXPECT_NE(message(d / "big.bin", 1000).find("exceeds the limit of 1000 bytes"), std::string::npos);
}

// A file truncated by another program while it is mapped: SIGBUS on the next read of the lost
// pages, which ends the process with a message and status 1 instead of a crash.
TEST(MappedFileDeathTest, ATruncatedMappedFileEndsTheProcessWithAMessage)
{
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  fs::path d = fresh_dir("mapped_truncated");
  fs::path f = d / "frame.bin";
  std::ofstream(f, std::ios::binary) << std::string(2 * MappedFile::kMinMappedBytes, 'x');
  EXPECT_EXIT(
      {
        MappedFile m(f.string(), "particle file");
        if (!m.mapped()) std::exit(3);
        fs::resize_file(f, 0);
        volatile char last = m.bytes()[m.bytes().size() - 1];
        (void)last;
        std::exit(0);
      },
      ::testing::ExitedWithCode(1), "a mapped input file was truncated while it was read");
}

}  // namespace
}  // namespace bc::test
