#pragma once
// Frame sequences (blobcast render --frames): frame ranges, printf-style frame patterns,
// render-farm shards, and the loop that renders each frame, skips complete ones, reports
// failed ones without stopping, and shows progress. docs/particles.md, "Sequences".
#include <cstdio>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace bc {

// "5", "0-200" or "0-200:5" (first-last inclusive, every step-th frame). Frame numbers are
// 0..999999999. Fails (bc::Error) naming `where` and the value.
struct FrameRange {
  int first = 0, last = 0, step = 1;
};
FrameRange parse_frame_range(const std::string& text, const std::string& where = "--frames");
std::vector<int> range_frames(const FrameRange& range);
std::string range_text(const FrameRange& range);

// Whether `pattern` holds a frame conversion (%d, %4d, %04d), so that a single-frame render
// can tell a pattern from a plain file name.
bool has_frame_pattern(const std::string& pattern);
// Checks a pattern strictly: at least one %d / %Nd / %0Nd (N up to 20), "%%" for a literal
// percent sign, no other conversion. Fails naming `where` and the pattern.
void check_frame_pattern(const std::string& pattern, const std::string& where);
// Each conversion replaced by `frame`, printf-style; "%%" becomes "%".
std::string expand_frame_pattern(const std::string& pattern, int frame, const std::string& where);

// Shard i of n: the frames whose index within the range is i modulo n.
struct Shard {
  int index = 0, count = 1;
  std::string origin;  // where it came from, for the log: "--shard 1/4", "SLURM_ARRAY_TASK_ID=..."
};
// "i/n" with n >= 1 and 0 <= i < n.
Shard parse_shard(const std::string& text, const std::string& where = "--shard");
// From SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT (both, or neither), the index counted
// from SLURM_ARRAY_TASK_MIN in steps of SLURM_ARRAY_TASK_STEP where those are set (an array
// --array=1-8 runs ids 1..8 as shards 0..7). Nothing when SLURM_ARRAY_TASK_ID is unset.
// `getenv` is for tests.
std::optional<Shard> shard_from_slurm(const std::function<const char*(const char*)>& getenv = nullptr);
std::vector<int> shard_frames(const std::vector<int>& frames, const Shard& shard);

// One frame of a sequence: its number, input (for messages) and outputs.
struct FrameJob {
  int frame = 0;
  std::string input;
  std::vector<std::string> outputs;
};

// All outputs exist (they are written atomically, so an existing file is complete).
bool frame_complete(const FrameJob& job);

// The progress display on a stream (stderr): a bar redrawn in place on a terminal, a plain
// line per frame otherwise.
class Progress {
 public:
  Progress(size_t total, std::FILE* stream, bool terminal);
  // Frame `job` finished (`what`: "rendered in 0.12 s", "skipped", "FAILED"); counts it.
  // Skipped frames take no time, so the ETA counts only the others.
  void frame_done(const FrameJob& job, const std::string& what, bool skipped = false);
  // Clears the bar line before other text goes to the terminal (no-op otherwise).
  void clear();
  void redraw();
  void finish();
  size_t done() const { return done_; }

 private:
  std::string status_line() const;
  size_t total_, done_ = 0, skipped_ = 0;
  std::FILE* stream_;
  bool terminal_;
  bool drawn_ = false;
  double start_;
  std::string last_;
};

struct SequenceSummary {
  size_t rendered = 0, skipped = 0;
  std::vector<std::pair<FrameJob, std::string>> failed;  // the frame and the cause
  double seconds = 0;
};

// Renders each job in order with `render` (which reads, renders and writes one frame, and
// returns a short note for the log, or throws). Jobs whose outputs all exist are skipped
// unless `force`. An exception fails that frame only: it is reported at once on `progress_stream`
// ("blobcast: error: frame N: ...") and the loop goes on.
SequenceSummary run_sequence(const std::vector<FrameJob>& jobs, bool force,
                             const std::function<std::string(const FrameJob&)>& render,
                             std::FILE* progress_stream, bool terminal);

// "0:07", "1:02:03".
std::string clock_text(double seconds);

}  // namespace bc
