#pragma once
// `blobcast bench input` (issue 14, item 3): how fast scenes and particle files are read.
// Generates a large inline-JSON scene (bench scale's dense block) and large particle files in
// every binary format in a temporary folder (removed afterwards), then times load_scene and
// read_particles on them (the fastest of `repeats`; the files are in the page cache after the
// first read, so this is the parser's speed, not the disk's) and prints MB/s.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace bc {

struct InputBenchOptions {
  size_t nodes = 1'000'000;       // inline nodes in the JSON scenes
  size_t particles = 10'000'000;  // particles in each particle file
  int repeats = 3;                // reads per file, the fastest is kept
  std::string dir;                // where the files go; "" = a fresh temporary folder, removed afterwards
};

struct InputBenchRow {
  std::string file;    // what was read (format and layout)
  size_t items = 0;    // nodes or particles read back
  uint64_t bytes = 0;  // file size
  double seconds = 0;      // fastest whole read: open, read, parse, check (wall clock)
  double cpu_seconds = 0;  // the least process CPU time (user + system) of a whole read: what
                           // a machine shared with other jobs does not inflate
  double parse_seconds = 0;  // particle files: fastest parse of the bytes already in memory (0 for scenes)
  double mb_per_s() const { return seconds > 0 ? bytes / seconds / 1e6 : 0; }
  double mb_per_cpu_s() const { return cpu_seconds > 0 ? bytes / cpu_seconds / 1e6 : 0; }
  double parse_mb_per_s() const { return parse_seconds > 0 ? bytes / parse_seconds / 1e6 : 0; }
};

std::vector<InputBenchRow> run_input_bench(const InputBenchOptions& options, bool log);
void print_input_bench_table(const std::vector<InputBenchRow>& rows);

}  // namespace bc
