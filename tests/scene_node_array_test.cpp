// The scene's inline nodes array, read straight from the text (scene/node_array.h): large
// scenes read back exactly (every number as nlohmann::json reads it), a bad node anywhere is
// named by its index and cause, and the grammar agrees with nlohmann's on mutated scenes.
#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "bench/split_mix.h"
#include "core/error.h"
#include "scene/node_array.h"
#include "test_support.h"

namespace bc::test {
namespace {

const char* kHead = "{\"camera\": {\"position\": [0, 0, 60], \"look_at\": [0, 0, 0], \"width\": 16, \"height\": 16},\n"
                    " \"field\": {\"kernel\": \"blob\"},\n \"nodes\": [\n";

// A number in one of the spellings a file may hold; coordinates stay well inside the
// single-precision limits of validate_scene.
std::string number_text(SplitMix& rng, bool radius)
{
  char buf[64];
  double x = radius ? 0.05 + rng.uniform() : 20 * rng.symmetric();
  switch (rng.next() % 12) {
    case 0: std::snprintf(buf, sizeof buf, "%.17g", x); break;
    case 1: std::snprintf(buf, sizeof buf, "%.6g", x); break;
    case 2: std::snprintf(buf, sizeof buf, "%.5e", x); break;
    case 3: std::snprintf(buf, sizeof buf, "%.3E", x); break;
    case 4: std::snprintf(buf, sizeof buf, "%d", radius ? 1 + int(rng.next() % 9) : int(rng.next() % 2001) - 1000); break;
    case 5: return radius ? "1" : (rng.next() % 2 ? "-0" : "0");
    case 6: return radius ? "0.5e+0" : "-0.0";
    case 7: return radius ? "1E0" : "9007199254740993";  // 2^53 + 1: rounds
    case 8: return radius ? "0.10000000000000000555111512312578270211815834045" : "-12345678901234567";
    case 9: return radius ? "2.5" : "4.9e-324";  // the smallest subnormal
    case 10: return radius ? "0.75" : "1e-400";  // below every double: 0
    default: std::snprintf(buf, sizeof buf, "%.17g", radius ? x : x * 1e-300); break;
  }
  return buf;
}

// `count` nodes, one per line (line k + 4 of the file holds nodes[k]), in assorted spellings and spacing.
std::vector<std::string> node_lines(size_t count, uint64_t seed)
{
  SplitMix rng{seed};
  const char* gaps[] = {"", " ", "\t", "  ", "\r"};
  std::vector<std::string> lines;
  for (size_t k = 0; k < count; ++k) {
    const int values = rng.next() % 3 == 0 ? 5 : 4;
    std::string s = "[";
    for (int v = 0; v < values; ++v) {
      s += gaps[rng.next() % 5] + number_text(rng, v == 3) + gaps[rng.next() % 5];
      if (v + 1 < values) s += ",";
    }
    lines.push_back(s + "]");
  }
  return lines;
}

std::string scene_text(const std::vector<std::string>& lines)
{
  std::string s = kHead;
  for (size_t k = 0; k < lines.size(); ++k) s += lines[k] + (k + 1 < lines.size() ? ",\n" : "\n");
  return s + "]}\n";
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

std::string error_of(const std::string& text)
{
  try {
    parse_scene(text, "big.json");
  } catch (const Error& e) {
    return e.what();
  }
  return {};
}

TEST(SceneNodeArray, LargeSceneReadsBackExactlyAsNlohmannReadsIt)
{
  std::vector<std::string> lines = node_lines(4000, 7);
  std::string text = scene_text(lines);
  std::filesystem::path file = std::filesystem::path(BLOBCAST_TEST_OUTPUT_DIR) / "node_array_large.json";
  std::ofstream(file, std::ios::binary) << text;
  Scene s = load_scene(file.string());
  // The reference: nlohmann's DOM of the same array, as the scene parser read nodes before.
  nlohmann::json dom = nlohmann::json::parse(text)["nodes"];
  ASSERT_EQ(s.nodes.size(), dom.size());
  size_t negative_zeros = 0, subnormals = 0, fives = 0;
  for (size_t k = 0; k < dom.size(); ++k) {
    const SceneNode& n = s.nodes[k];
    const double got[5] = {n.centre.x, n.centre.y, n.centre.z, n.radius, n.strength};
    for (size_t v = 0; v < 5; ++v) {
      double want = v < dom[k].size() ? dom[k][v].get<double>() : 1.0;
      ASSERT_TRUE(same_bits(got[v], want)) << "nodes[" << k << "][" << v << "] = " << got[v] << ", nlohmann reads "
                                           << want << " in " << lines[k];
      negative_zeros += got[v] == 0 && std::signbit(got[v]);
      subnormals += std::fpclassify(got[v]) == FP_SUBNORMAL;
    }
    fives += dom[k].size() == 5;
  }
  // The spellings that differ between parsers were there: "-0.0" keeps its sign ("-0" does
  // not), subnormals are kept, strengths default to 1.
  EXPECT_GT(negative_zeros, 0u);
  EXPECT_GT(subnormals, 0u);
  EXPECT_GT(fives, 0u);
  EXPECT_LT(fives, dom.size());
}

struct BadNode {
  const char* name;
  std::string node;  // replaces a valid node
  std::vector<std::string> expected;  // after "nodes[K]" is checked: the cause
  int value;        // the value named: nodes[K][value], or -1 for the node
  bool malformed;   // a JSON syntax error: the message also names line:column
};

void PrintTo(const BadNode& b, std::ostream* os) { *os << b.name; }

class SceneNodeArrayBadNode : public ::testing::TestWithParam<BadNode> {};

TEST_P(SceneNodeArrayBadNode, NamesTheIndexAndTheCause)
{
  const BadNode& b = GetParam();
  for (size_t k : {size_t(0), size_t(1), size_t(1733), size_t(2999)}) {
    std::vector<std::string> lines = node_lines(3000, 11);
    lines[k] = b.node;
    std::string msg = error_of(scene_text(lines));
    std::string where = "nodes[" + std::to_string(k) + "]" + (b.value >= 0 ? "[" + std::to_string(b.value) + "]" : "");
    EXPECT_EQ(msg.rfind("big.json", 0), 0u) << msg;
    EXPECT_NE(msg.find(where + ": "), std::string::npos) << "'" << where << "' not in: " << msg;
    for (const std::string& cause : b.expected) EXPECT_NE(msg.find(cause), std::string::npos) << "'" << cause << "' not in: " << msg;
    if (b.malformed) {
      EXPECT_EQ(msg.rfind("big.json:" + std::to_string(k + 4) + ":", 0), 0u) << "line " << k + 4 << " not named: " << msg;
    }
    // Only one bad node, and the same message whatever is after it.
    lines.resize(k + 1);
    EXPECT_EQ(error_of(scene_text(lines)), msg);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Scene, SceneNodeArrayBadNode,
    ::testing::Values(
        BadNode{"StringValue", "[0, \"1\", 0, 1]", {"expected a number, got string"}, 1, false},
        BadNode{"NullValue", "[0, 1, null, 1]", {"expected a number, got null"}, 2, false},
        BadNode{"BooleanRadius", "[0, 1, 0, true]", {"expected a number, got boolean"}, 3, false},
        BadNode{"ArrayStrength", "[0, 1, 0, 1, [2]]", {"expected a number, got array"}, 4, false},
        BadNode{"ObjectValue", "[{\"x\": 0}, 1, 0, 1]", {"expected a number, got object"}, 0, false},
        BadNode{"ZeroRadius", "[0, 0, 0, 0]", {"radius R = 0 must be > 0"}, 3, false},
        BadNode{"NegativeRadius", "[0, 0, 0, -2.5]", {"radius R = -2.5 must be > 0"}, 3, false},
        BadNode{"TinyRadius", "[0, 0, 0, 1e-300]", {"radius R = 1e-300 is outside"}, 3, false},
        BadNode{"HugeStrength", "[0, 0, 0, 1, 1e300]", {"strength 1e+300 is outside"}, 4, false},
        BadNode{"FarAway", "[0, 0, -1e30, 1]", {"the node reaches 1e+30 from the camera"}, -1, false},
        BadNode{"ThreeValues", "[0, 0, 1]", {"expected [x, y, z, R] or [x, y, z, R, s]"}, -1, false},
        BadNode{"SixValues", "[0, 0, 1, 1, 1, 1]", {"expected [x, y, z, R] or [x, y, z, R, s]"}, -1, false},
        BadNode{"Empty", "[]", {"expected [x, y, z, R] or [x, y, z, R, s]"}, -1, false},
        BadNode{"NumberNode", "7", {"expected [x, y, z, R] or [x, y, z, R, s]"}, -1, false},
        BadNode{"ObjectNode", "{\"x\": [0, 0, 0, 1]}", {"expected [x, y, z, R] or [x, y, z, R, s]"}, -1, false},
        BadNode{"NaN", "[0, NaN, 0, 1]", {"malformed JSON", "NaN"}, 1, true},
        BadNode{"Infinity", "[0, 0, -Infinity, 1]", {"malformed JSON", "invalid number"}, 2, true},
        BadNode{"Overflow", "[0, 0, 0, 1e999]", {"malformed JSON", "number overflow parsing '1e999'"}, 3, true},
        BadNode{"LeadingZero", "[0, 01, 0, 1]", {"malformed JSON", "expected ',' or ']'"}, 1, true},
        BadNode{"BareDot", "[0, .5, 0, 1]", {"malformed JSON", "expected a value"}, 1, true},
        BadNode{"TrailingDot", "[0, 1., 0, 1]", {"malformed JSON", "expected a digit"}, 1, true},
        BadNode{"PlusSign", "[+1, 0, 0, 1]", {"malformed JSON", "expected a value"}, 0, true},
        BadNode{"TrailingComma", "[0, 0, 0, 1,]", {"malformed JSON", "expected a value, got ']'"}, 4, true},
        BadNode{"MissingComma", "[0, 0 0, 1]", {"malformed JSON", "expected ',' or ']'"}, 1, true},
        BadNode{"BadEscape", "[0, 0, 0, 1, \"\\x\"]", {"malformed JSON", "invalid escape"}, 4, true},
        BadNode{"BadUtf8", "[0, 0, 0, \"\xff\"]", {"malformed JSON", "invalid UTF-8"}, 3, true},
        BadNode{"LoneSurrogate", "[0, 0, 0, \"\\udc00\"]", {"malformed JSON", "surrogate"}, 3, true},
        BadNode{"BadLiteral", "[0, nul, 0, 1]", {"malformed JSON", "invalid literal"}, 1, true}),
    [](const ::testing::TestParamInfo<BadNode>& info) { return std::string(info.param.name); });

// What fails first in the file is what is reported, inside the nodes array or around it.
TEST(SceneNodeArray, TheFirstErrorInTheFileIsReported)
{
  const std::string bad_node = "[0, NaN, 0, 1]";
  const std::string before = "{\"camera\": {\"position\": [0, 0, 60] \"look_at\": [0, 0, 0]},\n \"nodes\": [" + bad_node + "]}";
  EXPECT_NE(error_of(before).find("big.json:1:"), std::string::npos) << error_of(before);
  const std::string after = std::string(kHead) + bad_node + "\n]\n, \"x\" 1}";
  EXPECT_NE(error_of(after).find("big.json:4:"), std::string::npos) << error_of(after);
  EXPECT_NE(error_of(after).find("nodes[0][1]"), std::string::npos) << error_of(after);
  // An error after a good array: nlohmann's own line and column are those of the whole file.
  const std::string later = std::string(kHead) + "[0, 0, 0, 1],\n[1, 1, 1, 1]\n],\n \"render\": {\"tile\" 8}}";
  std::string msg = error_of(later);
  EXPECT_EQ(msg.rfind("big.json:7:", 0), 0u) << msg;
  EXPECT_NE(msg.find("parse error at line 7, column"), std::string::npos) << msg;
  // A syntax error in the array beats a node error before it (a DOM parse fails first).
  EXPECT_NE(error_of(std::string(kHead) + "[0, 0, 1],\n[0, 0, 0, 1e999]]}").find("number overflow"), std::string::npos);
  // A number overflow before the array beats a syntax error in it, one after it does not.
  std::string overflow_before = "{\"field\": {\"threshold\": 1e999}, " + std::string(kHead + 1) + bad_node + "]}";
  EXPECT_NE(error_of(overflow_before).find("number overflow parsing '1e999'"), std::string::npos) << error_of(overflow_before);
  std::string overflow_after = std::string(kHead) + bad_node + "], \"render\": {\"tile\": 1e999}}";
  EXPECT_NE(error_of(overflow_after).find("nodes[0][1]"), std::string::npos) << error_of(overflow_after);
  // Semantic errors keep their order: the camera's before the nodes'.
  std::string camera = error_of("{\"camera\": {\"position\": \"here\", \"look_at\": [0, 0, 1]}, \"nodes\": [[0, 0, 1]]}");
  EXPECT_NE(camera.find("camera.position: expected an array of 3 numbers"), std::string::npos) << camera;
  // Too deep inside the array: refused before anything else, with its line.
  std::string deep = error_of(std::string(kHead) + "[0, 0, \"x\", 1],\n" + std::string(70, '[') + std::string(70, ']') + "]}");
  EXPECT_EQ(deep, "big.json:5: JSON nested deeper than 64 levels");
}

TEST(SceneNodeArray, KeysAsTheDomSeesThem)
{
  // The last of duplicate keys wins; an escaped key is the same key; "nodes" elsewhere is not the array.
  Scene dup = parse_scene(std::string(kHead) + "[9, 9, 9, 1]], \"nodes\": [[1, 2, 3, 0.5], [4, 5, 6, 0.5]]}", "dup.json");
  ASSERT_EQ(dup.nodes.size(), 2u);
  EXPECT_EQ(dup.nodes[1].centre, glm::dvec3(4, 5, 6));
  std::string overwritten = error_of(std::string(kHead) + "[9, 9, 9, 1]], \"nodes\": 5}");
  EXPECT_NE(overwritten.find("big.json: nodes: expected an array"), std::string::npos) << overwritten;
  Scene escaped = parse_scene("{\"camera\": {\"position\": [0, 0, 9], \"look_at\": [0, 0, 0]}, \"nod\\u0065s\": [[1, 2, 3, 4]]}", "e.json");
  ASSERT_EQ(escaped.nodes.size(), 1u);
  EXPECT_EQ(escaped.nodes[0].radius, 4);
  std::string nested = error_of("{\"camera\": {\"position\": [0, 0, 9], \"look_at\": [0, 0, 0], \"nodes\": [[0, 0, 0, 1]]}, \"nodes\": []}");
  EXPECT_NE(nested.find("camera.nodes: unknown key"), std::string::npos) << nested;
  // Strings, objects and unicode inside the array are parsed (and refused as values).
  std::string unicode = error_of(std::string(kHead) + "[0, 0, 0, 1, \"\\ud83d\\ude00 \xc3\xa9\xe2\x82\xac\xf0\x9f\x98\x80\"]]}");
  EXPECT_NE(unicode.find("nodes[0][4]: expected a number, got string"), std::string::npos) << unicode;
  EXPECT_EQ(parse_scene(std::string(kHead) + " ]}", "empty.json").nodes.size(), 0u);
}

// The grammar of the array is nlohmann's: random byte mutations of a small scene are
// malformed for one exactly when they are for the other, and the first error is on the same
// line; a mutated scene that still parses has nlohmann's nodes.
TEST(SceneNodeArray, GrammarAgreesWithNlohmannOnMutations)
{
  // One scene with other values inside the array (refused as nodes), one that parses.
  const std::string bases[2] = {
      std::string(kHead) + "[1.5, -2e-3, 0, 1],\n [0, 0, 0, 1, \"s\\n\\u00e9\"],\n[{\"a\": [true, false, null]}, 2, 3, 4],\n"
                           "[-0, 10E+2, 3.25e1, 0.5, -1]\n]}",
      std::string(kHead) + "[1.5, -2e-3, 0, 1],\n [0, 0, 0, 1, 2.5e-1],\n[7, 8, 9, 10],\n[-0, 10E+2, 3.25e1, 0.5, -1]\n]}"};
  const char alphabet[] = "[]{},:\"\\ 019-+.eEtrufalsn\n\t\xc3\xa9\xff\x01";
  SplitMix rng{2024};
  const size_t nodes_begin = bases[0].find("\"nodes\"");
  size_t malformed = 0, parsed = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    std::string text = bases[trial % 2];
    for (int m = 1 + int(rng.next() % 3); m > 0; --m) {
      size_t at = nodes_begin + rng.next() % (text.size() - nodes_begin);
      char c = alphabet[rng.next() % (sizeof alphabet - 1)];
      switch (rng.next() % 3) {
        case 0: text[at] = c; break;
        case 1: text.insert(text.begin() + static_cast<std::ptrdiff_t>(at), c); break;
        default: text.erase(at, 1); break;
      }
    }
    const bool valid = nlohmann::json::accept(text);
    std::string msg;
    Scene s;
    try {
      s = parse_scene(text, "m.json");
    } catch (const Error& e) {
      msg = e.what();
    }
    const bool refused_as_json = msg.find("malformed JSON") != std::string::npos;
    ASSERT_EQ(valid, !refused_as_json) << "nlohmann " << (valid ? "accepts" : "refuses") << ":\n" << text << "\n" << msg;
    if (!valid) {
      ++malformed;
      try {
        [[maybe_unused]] nlohmann::json dom = nlohmann::json::parse(text);
      } catch (const nlohmann::json::parse_error& e) {
        // The line the scene parser named before, from nlohmann's byte count.
        size_t byte = std::min(e.byte, text.size());
        size_t line = 1 + std::count(text.begin(), text.begin() + std::ptrdiff_t(byte > 0 ? byte - 1 : 0), '\n');
        EXPECT_EQ(msg.rfind("m.json:" + std::to_string(line) + ":", 0), 0u)
            << "nlohmann: " << e.what() << "\nours: " << msg << "\n" << text;
      } catch (const nlohmann::json::exception&) {  // overflow: no position
      }
    } else if (msg.empty()) {
      ++parsed;
      nlohmann::json dom = nlohmann::json::parse(text)["nodes"];
      ASSERT_EQ(s.nodes.size(), dom.size()) << text;
      for (size_t k = 0; k < dom.size(); ++k) {
        ASSERT_TRUE(same_bits(s.nodes[k].centre.x, dom[k][0].get<double>())) << text;
        ASSERT_TRUE(same_bits(s.nodes[k].radius, dom[k][3].get<double>())) << text;
      }
    }
  }
  // Both kinds were met often (the mutations are not all fatal, nor all harmless).
  EXPECT_GT(malformed, 5000u);
  EXPECT_GT(parsed, 200u);
}

}  // namespace
}  // namespace bc::test
