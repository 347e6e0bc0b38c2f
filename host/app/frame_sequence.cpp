#include "app/frame_sequence.h"

#include <chrono>
#include <cstdlib>
#include <exception>
#include <filesystem>

#include "core/error.h"

namespace bc {
namespace {

constexpr long kMaxFrameNumber = 999'999'999;
constexpr size_t kMaxSequenceFrames = 10'000'000;
constexpr long kMaxShards = 1'000'000;

double now_seconds()
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Digits only (no sign, no spaces), at most `max`; false otherwise.
bool parse_count(const std::string& s, long max, long& out)
{
  if (s.empty() || s.size() > 10) return false;
  long v = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
    v = v * 10 + (c - '0');
  }
  if (v > max) return false;
  out = v;
  return true;
}

// One conversion of a pattern, starting at pattern[i] == '%'. Returns the length of the
// conversion (0 for an invalid one) and its zero flag and width.
size_t conversion_at(const std::string& p, size_t i, bool& zero, int& width)
{
  size_t j = i + 1;
  zero = false;
  width = 0;
  if (j < p.size() && p[j] == '0') {
    zero = true;
    ++j;
  }
  size_t digits = 0;
  while (j < p.size() && p[j] >= '0' && p[j] <= '9' && digits < 3) {
    width = width * 10 + (p[j] - '0');
    ++j;
    ++digits;
  }
  if (j < p.size() && p[j] == 'd' && width <= 20) return j + 1 - i;
  return 0;
}

}  // namespace

FrameRange parse_frame_range(const std::string& text, const std::string& where)
{
  const char* form = " (use N, FIRST-LAST or FIRST-LAST:STEP, frame numbers 0..999999999, e.g. 0-200:5)";
  std::string range = text, step_text;
  if (auto colon = text.find(':'); colon != std::string::npos) {
    range = text.substr(0, colon);
    step_text = text.substr(colon + 1);
    if (step_text.empty()) fail(where, ": '", text, "': the step after ':' is missing", form);
  }
  std::string first_text = range, last_text;
  bool has_last = false;
  if (auto dash = range.find('-'); dash != std::string::npos) {
    first_text = range.substr(0, dash);
    last_text = range.substr(dash + 1);
    has_last = true;
  }
  long first = 0, last = 0, step = 1;
  if (!parse_count(first_text, kMaxFrameNumber, first) || (has_last && !parse_count(last_text, kMaxFrameNumber, last)))
    fail(where, ": '", text, "' is not a frame range", form);
  if (!has_last) {
    if (!step_text.empty()) fail(where, ": '", text, "': a step needs a range FIRST-LAST:STEP", form);
    last = first;
  }
  if (!step_text.empty() && !parse_count(step_text, kMaxFrameNumber, step))
    fail(where, ": '", text, "': the step '", step_text, "' is not a whole number >= 1");
  if (step < 1) fail(where, ": '", text, "': the step must be >= 1");
  if (last < first) fail(where, ": '", text, "': the last frame ", last, " is before the first frame ", first);
  size_t count = static_cast<size_t>((last - first) / step) + 1;
  if (count > kMaxSequenceFrames)
    fail(where, ": '", text, "' holds ", count, " frames, more than the limit of ", kMaxSequenceFrames);
  return {static_cast<int>(first), static_cast<int>(last), static_cast<int>(step)};
}

std::vector<int> range_frames(const FrameRange& r)
{
  std::vector<int> frames;
  for (long f = r.first; f <= r.last; f += r.step) frames.push_back(static_cast<int>(f));
  return frames;
}

std::string range_text(const FrameRange& r)
{
  std::string s = std::to_string(r.first);
  if (r.last != r.first) s.append("-").append(std::to_string(r.last));
  if (r.step != 1) s.append(":").append(std::to_string(r.step));
  return s;
}

bool has_frame_pattern(const std::string& p)
{
  bool zero;
  int width;
  for (size_t i = 0; i < p.size(); ++i) {
    if (p[i] != '%') continue;
    if (i + 1 < p.size() && p[i + 1] == '%') {
      ++i;
      continue;
    }
    if (conversion_at(p, i, zero, width)) return true;
  }
  return false;
}

void check_frame_pattern(const std::string& p, const std::string& where)
{
  bool zero;
  int width;
  int conversions = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    if (p[i] != '%') continue;
    if (i + 1 < p.size() && p[i + 1] == '%') {
      ++i;
      continue;
    }
    size_t n = conversion_at(p, i, zero, width);
    if (!n)
      fail(where, ": '", p, "': '", p.substr(i, 4), "' at character ", i + 1,
           " is not a frame number conversion (use %d, %4d or %04d; %% for a percent sign)");
    ++conversions;
    i += n - 1;
  }
  if (!conversions)
    fail(where, ": '", p, "' has no frame number in it (add %04d where the frame number goes, e.g. frame_%04d.vtk)");
}

std::string expand_frame_pattern(const std::string& p, int frame, const std::string& where)
{
  check_frame_pattern(p, where);
  std::string out;
  bool zero;
  int width;
  for (size_t i = 0; i < p.size(); ++i) {
    if (p[i] != '%') {
      out += p[i];
      continue;
    }
    if (p[i + 1] == '%') {
      out += '%';
      ++i;
      continue;
    }
    size_t n = conversion_at(p, i, zero, width);
    std::string digits = std::to_string(frame);
    if (static_cast<int>(digits.size()) < width) digits.insert(0, width - digits.size(), zero ? '0' : ' ');
    out += digits;
    i += n - 1;
  }
  return out;
}

Shard parse_shard(const std::string& text, const std::string& where)
{
  auto slash = text.find('/');
  long index = 0, count = 0;
  if (slash == std::string::npos || !parse_count(text.substr(0, slash), kMaxShards, index) ||
      !parse_count(text.substr(slash + 1), kMaxShards, count))
    fail(where, ": '", text, "' is not a shard: use I/N, shard I of N counted from 0 (0/4 1/4 2/4 3/4), N up to ",
         kMaxShards);
  if (count < 1) fail(where, ": '", text, "': the shard count must be >= 1");
  if (index >= count)
    fail(where, ": '", text, "': shard ", index, " does not exist: shards of ", count, " are numbered 0..", count - 1);
  return {static_cast<int>(index), static_cast<int>(count), where + " " + text};
}

std::optional<Shard> shard_from_slurm(const std::function<const char*(const char*)>& getenv_fn)
{
  auto get = [&](const char* name) -> const char* { return getenv_fn ? getenv_fn(name) : std::getenv(name); };
  const char* id_text = get("SLURM_ARRAY_TASK_ID");
  if (!id_text) return std::nullopt;
  const char* count_text = get("SLURM_ARRAY_TASK_COUNT");
  if (!count_text)
    fail("SLURM_ARRAY_TASK_ID is set (", id_text, ") but SLURM_ARRAY_TASK_COUNT is not; give --shard I/N");
  auto number = [&](const char* name, const char* text, long fallback) {
    if (!text) return fallback;
    long v = 0;
    if (!parse_count(text, 2'000'000'000L, v)) fail(name, "='", text, "' is not a whole number >= 0; give --shard I/N");
    return v;
  };
  long id = number("SLURM_ARRAY_TASK_ID", id_text, 0);
  long count = number("SLURM_ARRAY_TASK_COUNT", count_text, 0);
  const char* min_text = get("SLURM_ARRAY_TASK_MIN");
  const char* step_text = get("SLURM_ARRAY_TASK_STEP");
  long min = number("SLURM_ARRAY_TASK_MIN", min_text, 0);
  long step = number("SLURM_ARRAY_TASK_STEP", step_text, 1);
  std::string origin = "SLURM_ARRAY_TASK_ID=" + std::string(id_text) + ", SLURM_ARRAY_TASK_COUNT=" + count_text;
  if (min_text) origin += ", SLURM_ARRAY_TASK_MIN=" + std::string(min_text);
  if (step_text) origin += ", SLURM_ARRAY_TASK_STEP=" + std::string(step_text);
  if (count < 1 || count > kMaxShards) fail(origin, ": the task count must be 1..", kMaxShards, "; give --shard I/N");
  if (step < 1) fail(origin, ": the step must be >= 1; give --shard I/N");
  if (id < min || (id - min) % step != 0 || (id - min) / step >= count)
    fail(origin, ": the task id is not one of the array's ", count, " tasks min + k * step",
         " (an array given as a list?); give --shard I/N");
  return Shard{static_cast<int>((id - min) / step), static_cast<int>(count), origin};
}

std::vector<int> shard_frames(const std::vector<int>& frames, const Shard& shard)
{
  std::vector<int> out;
  for (size_t k = 0; k < frames.size(); ++k)
    if (static_cast<int>(k % shard.count) == shard.index) out.push_back(frames[k]);
  return out;
}

bool frame_complete(const FrameJob& job)
{
  std::error_code ec;
  for (const std::string& out : job.outputs)
    if (!std::filesystem::is_regular_file(out, ec)) return false;
  return !job.outputs.empty();
}

std::string clock_text(double seconds)
{
  long s = seconds < 0 ? 0 : static_cast<long>(seconds + 0.5);
  char buf[32];
  if (s >= 3600)
    std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", s / 3600, s / 60 % 60, s % 60);
  else
    std::snprintf(buf, sizeof buf, "%ld:%02ld", s / 60, s % 60);
  return buf;
}

Progress::Progress(size_t total, std::FILE* stream, bool terminal)
    : total_(total), stream_(stream), terminal_(terminal), start_(now_seconds())
{
}

std::string Progress::status_line() const
{
  double elapsed = now_seconds() - start_;
  size_t worked = done_ - skipped_;
  std::string eta = worked ? clock_text(elapsed / worked * (total_ - done_)) : "?";
  return std::to_string(done_) + "/" + std::to_string(total_) + ", elapsed " + clock_text(elapsed) + ", ETA " +
         (done_ == total_ ? "0:00" : eta);
}

void Progress::frame_done(const FrameJob& job, const std::string& what, bool skipped)
{
  ++done_;
  if (skipped) ++skipped_;
  last_ = "frame " + std::to_string(job.frame) + " " + what;
  if (!terminal_) {
    std::fprintf(stream_, "blobcast: frame %d: %s [%s]\n", job.frame, what.c_str(), status_line().c_str());
    std::fflush(stream_);
    return;
  }
  redraw();
}

void Progress::redraw()
{
  if (!terminal_) return;
  constexpr int kWidth = 28;
  int filled = total_ ? static_cast<int>(kWidth * done_ / total_) : kWidth;
  std::string bar(filled, '#');
  bar.resize(kWidth, '.');
  std::string line = "[" + bar + "] " + status_line();
  if (!last_.empty()) line += " | " + last_;
  if (line.size() > 110) line.resize(110);
  std::fprintf(stream_, "\r\033[K%s", line.c_str());
  std::fflush(stream_);
  drawn_ = true;
}

void Progress::clear()
{
  if (!terminal_ || !drawn_) return;
  std::fputs("\r\033[K", stream_);
  std::fflush(stream_);
  drawn_ = false;
}

void Progress::finish()
{
  if (terminal_ && drawn_) {
    std::fputc('\n', stream_);
    std::fflush(stream_);
    drawn_ = false;
  }
}

SequenceSummary run_sequence(const std::vector<FrameJob>& jobs, bool force,
                             const std::function<std::string(const FrameJob&)>& render, std::FILE* stream,
                             bool terminal)
{
  SequenceSummary summary;
  double start = now_seconds();
  Progress progress(jobs.size(), stream, terminal);
  for (const FrameJob& job : jobs) {
    if (!force && frame_complete(job)) {
      ++summary.skipped;
      progress.frame_done(job, "skipped (its outputs exist)", true);
      continue;
    }
    double t0 = now_seconds();
    progress.clear();
    try {
      std::string note = render(job);
      std::fflush(stdout);
      ++summary.rendered;
      char took[64];
      std::snprintf(took, sizeof took, "rendered in %.2f s", now_seconds() - t0);
      progress.frame_done(job, took + (note.empty() ? "" : ", " + note));
    } catch (const std::exception& e) {
      std::fflush(stdout);
      progress.clear();
      std::fprintf(stream, "blobcast: error: frame %d: %s\n", job.frame, e.what());
      summary.failed.push_back({job, e.what()});
      progress.frame_done(job, "FAILED");
    }
  }
  progress.finish();
  summary.seconds = now_seconds() - start;
  return summary;
}

}  // namespace bc
