// blobcast render --frames: frame sequences, render-farm shards, skipping complete frames,
// failed frames that do not stop the rest. The real binary on small .xyz sequences.
#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "core/error.h"
#include "io/image_output.h"
#include "app/frame_sequence.h"
#include "cli_runner.h"
#include "test_support.h"

namespace bc::test {
namespace {

namespace fs = std::filesystem;

// Runs blobcast with the test's SLURM variables only (none leak in from a cluster job).
CliRun run_cli(const std::string& args, const std::string& env = "")
{
  static int n = 0;
  fs::path log = test_log(BLOBCAST_TEST_OUTPUT_DIR, "seq_" + std::to_string(n++) + "_");
  return run_blobcast_logged(
      args, log, "env -u SLURM_ARRAY_TASK_ID -u SLURM_ARRAY_TASK_COUNT -u SLURM_ARRAY_TASK_MIN -u SLURM_ARRAY_TASK_STEP " + env);
}

fs::path temp_dir(const std::string& name)
{
  fs::path d = fs::path(BLOBCAST_TEST_OUTPUT_DIR) / ("seq_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// A 7x7x7 lattice (343 particles, spacing 0.1) moved along x by 0.06 per frame: frame k
// is frame 0 shifted, so a camera framed per frame would render every frame alike.
void write_frame(const fs::path& p, int frame)
{
  std::ofstream out(p, std::ios::binary);
  for (int i = 0; i < 7; ++i)
    for (int j = 0; j < 7; ++j)
      for (int k = 0; k < 7; ++k) {
        float xyz[3] = {0.1f * i + 0.06f * frame, 0.1f * j, 0.1f * k};
        out.write(reinterpret_cast<const char*>(xyz), sizeof xyz);
      }
}

fs::path write_sequence(const fs::path& d, int first, int last)
{
  fs::create_directories(d / "in");
  fs::create_directories(d / "out");
  for (int f = first; f <= last; ++f) write_frame(d / "in" / expand_frame_pattern("frame_%04d.xyz", f, "test"), f);
  return d;
}

std::string render_args(const fs::path& d, const std::string& frames, const std::string& out = "out")
{
  return "render --particles " + (d / "in" / "frame_%04d.xyz").string() + " --radius 0.25 --width 32 --height 32 --frames " +
         frames + " -o " + (d / out / "f_%04d.png").string() + " -o " + (d / out / "f_%04d.exr").string();
}

std::set<std::string> files_in(const fs::path& d)
{
  std::set<std::string> names;
  for (auto& e : fs::directory_iterator(d)) names.insert(e.path().filename().string());
  return names;
}

std::set<std::string> outputs_of(std::initializer_list<int> frames)
{
  std::set<std::string> names;
  for (int f : frames) {
    names.insert(expand_frame_pattern("f_%04d.png", f, "test"));
    names.insert(expand_frame_pattern("f_%04d.exr", f, "test"));
  }
  return names;
}

// The text of the first line that starts with `prefix`, or "".
std::string line_with(const std::string& output, const std::string& prefix)
{
  std::istringstream in(output);
  for (std::string line; std::getline(in, line);)
    if (line.find(prefix) != std::string::npos) return line;
  return "";
}

TEST(FramePattern, ExpandsPrintfStyle)
{
  EXPECT_EQ(expand_frame_pattern("frames/frame_%04d.vtk", 7, "t"), "frames/frame_0007.vtk");
  EXPECT_EQ(expand_frame_pattern("f%d.png", 12345, "t"), "f12345.png");
  EXPECT_EQ(expand_frame_pattern("f%3d.png", 5, "t"), "f  5.png");
  EXPECT_EQ(expand_frame_pattern("f%02d.png", 123, "t"), "f123.png");
  EXPECT_EQ(expand_frame_pattern("100%%/d%02d/f_%04d.exr", 3, "t"), "100%/d03/f_0003.exr");
  EXPECT_TRUE(has_frame_pattern("a_%04d.vtk"));
  EXPECT_FALSE(has_frame_pattern("100%.vtk"));
  EXPECT_FALSE(has_frame_pattern("a_%%04d.vtk"));
  EXPECT_THROW(check_frame_pattern("a.vtk", "t"), Error);
  EXPECT_THROW(check_frame_pattern("a_%s.vtk", "t"), Error);
  EXPECT_THROW(check_frame_pattern("a_%04.vtk", "t"), Error);
  EXPECT_THROW(check_frame_pattern("a_%", "t"), Error);
}

TEST(FramePattern, RangesAndShards)
{
  EXPECT_EQ(range_frames(parse_frame_range("5")), std::vector<int>({5}));
  EXPECT_EQ(range_frames(parse_frame_range("2-5")), std::vector<int>({2, 3, 4, 5}));
  EXPECT_EQ(range_frames(parse_frame_range("0-10:5")), std::vector<int>({0, 5, 10}));
  EXPECT_EQ(range_frames(parse_frame_range("0-11:5")), std::vector<int>({0, 5, 10}));
  for (const char* bad : {"", "-1", "3-1", "1-", "-", "a", "1-2:0", "1:2", "1-2:", "1-2:x", "1 -2", "+3", "0-999999999"})
    EXPECT_THROW(parse_frame_range(bad), Error) << bad;
  std::vector<int> frames = range_frames(parse_frame_range("10-30:2"));  // 11 frames
  for (int n : {1, 2, 3, 11, 20}) {
    std::multiset<int> seen;
    for (int i = 0; i < n; ++i)
      for (int f : shard_frames(frames, parse_shard(std::to_string(i) + "/" + std::to_string(n)))) seen.insert(f);
    EXPECT_EQ(std::vector<int>(seen.begin(), seen.end()), frames) << n << " shards";
  }
  EXPECT_EQ(shard_frames(frames, parse_shard("1/4")), std::vector<int>({12, 20, 28}));
  for (const char* bad : {"", "1", "2/2", "0/0", "a/2", "1/b", "-1/2", "1/2/3", "1/ 2"})
    EXPECT_THROW(parse_shard(bad), Error) << bad;
}

TEST(FramePattern, SlurmVariables)
{
  auto env = [](std::map<std::string, std::string> vars) {
    return [vars](const char* name) -> const char* {
      auto it = vars.find(name);
      return it == vars.end() ? nullptr : it->second.c_str();
    };
  };
  EXPECT_FALSE(shard_from_slurm(env({})));
  auto s = shard_from_slurm(env({{"SLURM_ARRAY_TASK_ID", "3"}, {"SLURM_ARRAY_TASK_COUNT", "4"}}));
  ASSERT_TRUE(s);
  EXPECT_EQ(s->index, 3);
  EXPECT_EQ(s->count, 4);
  // --array=1-8: ids 1..8 are shards 0..7; --array=0-14:2: ids 0, 2, ..., 14.
  s = shard_from_slurm(env({{"SLURM_ARRAY_TASK_ID", "1"}, {"SLURM_ARRAY_TASK_COUNT", "8"}, {"SLURM_ARRAY_TASK_MIN", "1"}}));
  ASSERT_TRUE(s);
  EXPECT_EQ(s->index, 0);
  s = shard_from_slurm(env({{"SLURM_ARRAY_TASK_ID", "14"}, {"SLURM_ARRAY_TASK_COUNT", "8"}, {"SLURM_ARRAY_TASK_STEP", "2"}}));
  ASSERT_TRUE(s);
  EXPECT_EQ(s->index, 7);
  EXPECT_THROW(shard_from_slurm(env({{"SLURM_ARRAY_TASK_ID", "4"}, {"SLURM_ARRAY_TASK_COUNT", "4"}})), Error);
  EXPECT_THROW(shard_from_slurm(env({{"SLURM_ARRAY_TASK_ID", "x"}, {"SLURM_ARRAY_TASK_COUNT", "4"}})), Error);
  EXPECT_THROW(shard_from_slurm(env({{"SLURM_ARRAY_TASK_ID", "1"}})), Error);
  EXPECT_THROW(shard_from_slurm(env({{"SLURM_ARRAY_TASK_ID", "1"}, {"SLURM_ARRAY_TASK_COUNT", "0"}})), Error);
}

TEST(Sequence, RendersEachFrameUnderItsInputNumberWithAFixedCamera)
{
  fs::path d = write_sequence(temp_dir("all"), 3, 7);
  CliRun r = run_cli(render_args(d, "3-7:2") + " --mode sph --threshold 0.6");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(files_in(d / "out"), outputs_of({3, 5, 7})) << r.output;
  EXPECT_NE(r.output.find("camera framed from frame 3"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("3 rendered, 0 skipped, 0 failed"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("frame_0005.xyz"), std::string::npos) << r.output;
  // The lattice moves by 0.12 between frames 3 and 5: with a fixed camera the images differ.
  RenderedImage a = read_exr((d / "out" / "f_0003.exr").string());
  RenderedImage b = read_exr((d / "out" / "f_0005.exr").string());
  ASSERT_EQ(a.pixels.size(), 32u * 32u);
  ASSERT_EQ(b.pixels.size(), a.pixels.size());
  size_t hits = 0, differ = 0;
  for (size_t i = 0; i < a.pixels.size(); ++i) {
    hits += a.pixels[i].rgba.w == 1.0f;
    differ += a.pixels[i].rgba.w != b.pixels[i].rgba.w;
  }
  EXPECT_GT(hits, 50u);
  EXPECT_GT(differ, 10u) << "frames 3 and 5 render alike: the camera follows the particles";
}

TEST(Sequence, BrokenFramesAreReportedAndTheOthersRender)
{
  fs::path d = write_sequence(temp_dir("broken"), 0, 4);
  fs::remove(d / "in" / "frame_0002.xyz");
  std::ofstream(d / "in" / "frame_0003.xyz", std::ios::binary) << "thirteen byte";
  CliRun r = run_cli(render_args(d, "0-4"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_EQ(files_in(d / "out"), outputs_of({0, 1, 4})) << r.output;
  EXPECT_NE(r.output.find("error: frame 2: " + (d / "in" / "frame_0002.xyz").string() + ": cannot open"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("error: frame 3: " + (d / "in" / "frame_0003.xyz").string()), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("not a multiple of 12"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("3 rendered, 0 skipped, 2 failed"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("2 of 5 frames failed: 2 3\n"), std::string::npos) << r.output;

  // The first frame broken: the camera comes from the next readable one.
  fs::create_directories(d / "out2");
  CliRun r2 = run_cli(render_args(d, "2-4", "out2"));
  EXPECT_EQ(r2.exit_code, 1) << r2.output;
  EXPECT_NE(r2.output.find("camera framed from frame 4"), std::string::npos) << r2.output;
  EXPECT_EQ(files_in(d / "out2"), outputs_of({4})) << r2.output;
}

TEST(Sequence, TwoShardsRenderEachFrameExactlyOnceWithOneCamera)
{
  fs::path d = write_sequence(temp_dir("shards"), 0, 4);
  fs::create_directories(d / "a");
  fs::create_directories(d / "b");
  CliRun a = run_cli(render_args(d, "0-4", "a") + " --shard 0/2");
  CliRun b = run_cli(render_args(d, "0-4", "b") + " --shard 1/2");
  ASSERT_EQ(a.exit_code, 0) << a.output;
  ASSERT_EQ(b.exit_code, 0) << b.output;
  EXPECT_EQ(files_in(d / "a"), outputs_of({0, 2, 4})) << a.output;
  EXPECT_EQ(files_in(d / "b"), outputs_of({1, 3})) << b.output;
  EXPECT_NE(a.output.find("shard 0/2 (--shard 0/2): 3 frames"), std::string::npos) << a.output;
  // Both shards frame the camera from frame 0 of the range.
  std::string ca = line_with(a.output, "camera framed"), cb = line_with(b.output, "camera framed");
  EXPECT_NE(ca.find("from frame 0"), std::string::npos) << a.output;
  EXPECT_EQ(ca, cb);
}

TEST(Sequence, SlurmVariablesPickTheShard)
{
  fs::path d = write_sequence(temp_dir("slurm"), 0, 4);
  fs::create_directories(d / "a");
  fs::create_directories(d / "b");
  // --array=1-2: task id 2 is shard 1 of 2.
  CliRun a = run_cli(render_args(d, "0-4", "a"), "SLURM_ARRAY_TASK_ID=2 SLURM_ARRAY_TASK_COUNT=2 SLURM_ARRAY_TASK_MIN=1");
  ASSERT_EQ(a.exit_code, 0) << a.output;
  EXPECT_EQ(files_in(d / "a"), outputs_of({1, 3})) << a.output;
  EXPECT_NE(a.output.find("shard 1/2 (SLURM_ARRAY_TASK_ID=2, SLURM_ARRAY_TASK_COUNT=2"), std::string::npos) << a.output;
  // --shard wins over the variables.
  CliRun b = run_cli(render_args(d, "0-4", "b") + " --shard 1/3", "SLURM_ARRAY_TASK_ID=0 SLURM_ARRAY_TASK_COUNT=2");
  ASSERT_EQ(b.exit_code, 0) << b.output;
  EXPECT_EQ(files_in(d / "b"), outputs_of({1, 4})) << b.output;
}

TEST(Sequence, ReRunSkipsCompleteFramesAndForceRendersThem)
{
  fs::path d = write_sequence(temp_dir("rerun"), 0, 2);
  CliRun r = run_cli(render_args(d, "0-2"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ASSERT_EQ(files_in(d / "out"), outputs_of({0, 1, 2}));
  auto old = fs::file_time_type::clock::now() - std::chrono::hours(1);
  for (auto& e : fs::directory_iterator(d / "out")) fs::last_write_time(e.path(), old);
  fs::remove(d / "out" / "f_0001.exr");  // frame 1 incomplete

  CliRun again = run_cli(render_args(d, "0-2"));
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_NE(again.output.find("1 rendered, 2 skipped"), std::string::npos) << again.output;
  EXPECT_NE(again.output.find("frame 0: skipped"), std::string::npos) << again.output;
  EXPECT_EQ(files_in(d / "out"), outputs_of({0, 1, 2}));
  EXPECT_EQ(fs::last_write_time(d / "out" / "f_0000.png"), old);
  EXPECT_EQ(fs::last_write_time(d / "out" / "f_0002.exr"), old);
  EXPECT_GT(fs::last_write_time(d / "out" / "f_0001.png"), old);

  CliRun forced = run_cli(render_args(d, "0-2") + " --force");
  ASSERT_EQ(forced.exit_code, 0) << forced.output;
  EXPECT_NE(forced.output.find("3 rendered, 0 skipped"), std::string::npos) << forced.output;
  for (auto& e : fs::directory_iterator(d / "out")) EXPECT_GT(fs::last_write_time(e.path()), old) << e.path();
}

TEST(Sequence, SceneFileWithAFramePatternInNodesFile)
{
  fs::path d = write_sequence(temp_dir("scene"), 0, 1);
  std::ofstream(d / "seq.json") << R"({"camera": {"position": [3, 2, 4], "look_at": [0.3, 0.3, 0.3], "width": 24, "height": 20},
    "field": {"kernel": "cubic", "mode": "sum", "threshold": 0.5},
    "nodes_file": {"path": "in/frame_%04d.xyz", "radius": 0.25}})";
  CliRun r = run_cli("render " + (d / "seq.json").string() + " --frames 0-1 -o " + (d / "out" / "f_%04d.exr").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(files_in(d / "out"), std::set<std::string>({"f_0000.exr", "f_0001.exr"}));
  EXPECT_EQ(r.output.find("camera framed"), std::string::npos) << "the scene's camera is kept:\n" << r.output;
  EXPECT_EQ(read_exr((d / "out" / "f_0001.exr").string()).width, 24);
}

struct BadSequence {
  const char* name;
  std::string args;  // after "render --particles @IN -o @OUT" unless it starts with '!'
  std::string env;
  std::vector<std::string> expected;
  int exit_code = 1;  // 2: a malformed command line (app/command_line.h)
};

std::vector<BadSequence> bad_sequences()
{
  std::vector<BadSequence> cases = {
        BadSequence{"Backwards", "--frames 5-3", "", {"--frames: '5-3'", "last frame 3 is before the first frame 5"}},
        BadSequence{"NotARange", "--frames abc", "", {"--frames: 'abc' is not a frame range", "FIRST-LAST:STEP"}},
        BadSequence{"Negative", "--frames -2", "", {"--frames: '-2' is not a frame range"}},
        BadSequence{"ZeroStep", "--frames 0-4:0", "", {"--frames: '0-4:0'", "step must be >= 1"}},
        BadSequence{"MissingStep", "--frames 0-4:", "", {"step after ':' is missing"}},
        BadSequence{"TooMany", "--frames 0-999999999", "", {"more than the limit"}},
        BadSequence{"NoFramesValue", "--frames", "", {"--frames: missing value"}},
        BadSequence{"ShardIndex", "--frames 0-1 --shard 2/2", "", {"--shard: '2/2'", "numbered 0..1"}},
        BadSequence{"ShardForm", "--frames 0-1 --shard 1", "", {"--shard: '1' is not a shard", "I/N"}},
        BadSequence{"ShardZero", "--frames 0-1 --shard 0/0", "", {"--shard: '0/0'", "count must be >= 1"}},
        BadSequence{"ShardWords", "--frames 0-1 --shard a/b", "", {"--shard: 'a/b' is not a shard"}},
        BadSequence{"ShardWithoutFrames", "!--particles @DIR/in/frame_0000.xyz --radius 0.25 -o @DIR/out/x.png --shard 0/2", "",
                    {"--shard needs --frames"}},
        BadSequence{"SlurmNotANumber", "--frames 0-1", "SLURM_ARRAY_TASK_ID=x SLURM_ARRAY_TASK_COUNT=2",
                    {"SLURM_ARRAY_TASK_ID='x' is not a whole number", "--shard"}},
        BadSequence{"SlurmIdOutside", "--frames 0-1", "SLURM_ARRAY_TASK_ID=5 SLURM_ARRAY_TASK_COUNT=2",
                    {"SLURM_ARRAY_TASK_ID=5, SLURM_ARRAY_TASK_COUNT=2", "give --shard"}},
        BadSequence{"SlurmNoCount", "--frames 0-1", "SLURM_ARRAY_TASK_ID=1", {"SLURM_ARRAY_TASK_COUNT is not"}},
        BadSequence{"OutputWithoutPattern", "!--particles @IN --radius 0.25 --frames 0-1 -o @DIR/out/x.png", "",
                    {"-o: '", "x.png' has no frame number in it"}},
        BadSequence{"InputWithoutPattern", "!--particles @DIR/in/frame_0000.xyz --radius 0.25 --frames 0-1 -o @OUT", "",
                    {"--particles: '", "frame_0000.xyz' has no frame number"}},
        BadSequence{"BadConversion", "!--particles @IN --radius 0.25 --frames 0-1 -o @DIR/out/f_%s.png", "",
                    {"'%s.p'", "is not a frame number conversion"}},
        BadSequence{"PatternWithoutFrames", "", "", {"has a frame number pattern", "give --frames"}},
        BadSequence{"MissingOutputFolder", "!--particles @IN --radius 0.25 --frames 0-1 -o @DIR/out/no/f_%04d.png", "",
                    {"f_0000.png: output folder", "does not exist"}},
        BadSequence{"NoFrameReadable", "--frames 100-101", "",
                    {"no frame could be read to frame the camera", "frame_0100.xyz: cannot open"}}};
  for (BadSequence& c : cases)
    for (const char* usage : {"Backwards", "NotARange", "Negative", "ZeroStep", "MissingStep", "TooMany", "NoFramesValue",
                              "ShardIndex", "ShardForm", "ShardZero", "ShardWords", "ShardWithoutFrames"})
      if (std::string(c.name) == usage) c.exit_code = 2;
  return cases;
}

// One test over all cases (a process each would double the time): each case a SCOPED_TRACE.
TEST(Sequence, BadValuesFailWithClearMessagesAndNoOutput)
{
  for (const BadSequence& bad : bad_sequences()) {
    SCOPED_TRACE(bad.name);
    fs::path d = write_sequence(temp_dir(std::string("err_") + bad.name), 0, 1);
    std::string args = bad.args;
    if (!args.empty() && args[0] == '!')
      args = "render " + args.substr(1);
    else
      args = "render --particles @IN --radius 0.25 --width 8 --height 8 -o @OUT " + args;
    for (auto [key, value] : {std::pair<std::string, std::string>{"@IN", (d / "in" / "frame_%04d.xyz").string()},
                              {"@OUT", (d / "out" / "f_%04d.png").string()},
                              {"@DIR", d.string()}})
      for (size_t pos; (pos = args.find(key)) != std::string::npos;) args.replace(pos, key.size(), value);
    CliRun r = run_cli(args, bad.env);
    EXPECT_EQ(r.exit_code, bad.exit_code) << r.output;
    EXPECT_NE(r.output.find("error:"), std::string::npos) << r.output;
    for (const std::string& s : bad.expected)
      EXPECT_NE(r.output.find(s), std::string::npos) << "'" << s << "' not in:\n" << r.output;
    EXPECT_TRUE(files_in(d / "out").empty()) << "an output was written:\n" << r.output;
  }
}


}  // namespace
}  // namespace bc::test
