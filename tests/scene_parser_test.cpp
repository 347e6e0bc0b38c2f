// Scene-parser errors: each names the file, the key and the cause.
#include "core/error.h"
#include "test_support.h"

namespace bc::test {
namespace {

const char* kCamera = R"("camera": {"position": [0, 0, 5], "look_at": [0, 0, 0], "fov_y": 40, "width": 32, "height": 32})";

std::string scene_with(const std::string& field, const std::string& nodes, const std::string& camera = kCamera)
{
  return "{" + camera + ",\n \"field\": {" + field + "},\n \"nodes\": " + nodes + "}";
}

// Parses `text` and returns the error message, failing the test if it parses.
std::string error_of(const std::string& text)
{
  try {
    parse_scene(text, "bad.json");
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "parsed without error:\n" << text;
  return {};
}

struct BadScene {
  const char* name;
  std::string text;
  std::vector<std::string> expected;  // substrings of the message
};

void PrintTo(const BadScene& b, std::ostream* os) { *os << b.name; }

class SceneErrors : public ::testing::TestWithParam<BadScene> {};

TEST_P(SceneErrors, NameFileKeyAndCause)
{
  std::string msg = error_of(GetParam().text);
  EXPECT_NE(msg.find("bad.json"), std::string::npos) << msg;
  for (const std::string& s : GetParam().expected) EXPECT_NE(msg.find(s), std::string::npos) << "'" << s << "' not in: " << msg;
}

const std::string ok_nodes = "[[0, 0, 0, 1]]";

INSTANTIATE_TEST_SUITE_P(
    Parser, SceneErrors,
    ::testing::Values(
        BadScene{"UnknownKernel", scene_with(R"("kernel": "gauss")", ok_nodes), {"field.kernel", "unknown kernel 'gauss'"}},
        BadScene{"UnknownMode", scene_with(R"("mode": "max")", ok_nodes), {"field.mode", "unknown mode 'max'"}},
        BadScene{"MissingCamera", R"({"nodes": []})", {"camera", "missing"}},
        BadScene{"MissingNodes", "{" + std::string(kCamera) + "}", {"nodes", "missing"}},
        BadScene{"InfNumber", scene_with("", "[[0, 1e999, 0, 1]]"), {"number overflow", "1e999"}},
        BadScene{"NaNLiteral", scene_with("", "[[0, NaN, 0, 1]]"), {"malformed JSON", ":3:"}},
        BadScene{"ZeroRadius", scene_with("", "[[0, 0, 0, 1], [1, 0, 0, 0]]"), {"nodes[1][3]", "must be > 0"}},
        BadScene{"NegativeRadius", scene_with("", "[[0, 0, 0, -2]]"), {"nodes[0][3]", "must be > 0"}},
        BadScene{"NegativeStrengthRatio", scene_with(R"("mode": "ratio")", "[[0, 0, 0, 1, -1]]"),
                 {"nodes[0][4]", "ratio mode"}},
        BadScene{"ShortNode", scene_with("", "[[0, 0, 1]]"), {"nodes[0]", "expected [x, y, z, R]"}},
        BadScene{"StringNumber", scene_with(R"("threshold": "half")", ok_nodes), {"field.threshold", "expected a number"}},
        BadScene{"ZeroThreshold", scene_with(R"("threshold": 0)", ok_nodes), {"field.threshold", "> 0"}},
        BadScene{"ZeroWidth", scene_with("", ok_nodes, R"("camera": {"position": [0,0,5], "look_at": [0,0,0], "width": 0})"),
                 {"camera.width", "outside 1.."}},
        BadScene{"NegativeHeight", scene_with("", ok_nodes, R"("camera": {"position": [0,0,5], "look_at": [0,0,0], "height": -4})"),
                 {"camera.height", "outside 1.."}},
        BadScene{"AbsurdWidth", scene_with("", ok_nodes, R"("camera": {"position": [0,0,5], "look_at": [0,0,0], "width": 1000000000})"),
                 {"camera.width", "outside 1.."}},
        BadScene{"FractionalWidth", scene_with("", ok_nodes, R"("camera": {"position": [0,0,5], "look_at": [0,0,0], "width": 12.5})"),
                 {"camera.width", "integer"}},
        BadScene{"CameraAtTarget", scene_with("", ok_nodes, R"("camera": {"position": [1,1,1], "look_at": [1,1,1]})"),
                 {"camera.look_at", "equals camera.position"}},
        BadScene{"UpParallel", scene_with("", ok_nodes, R"("camera": {"position": [0,5,0], "look_at": [0,0,0]})"),
                 {"camera.up", "parallel"}},
        BadScene{"UnknownKey", R"({"camera": {"position": [0,0,5], "look_at": [0,0,0], "fvo_y": 40}, "nodes": []})",
                 {"camera.fvo_y", "unknown key"}},
        BadScene{"UnknownMethod", scene_with("", ok_nodes) .insert(1, R"("render": {"method": "secant"}, )"),
                 {"render.method", "unknown method 'secant'"}},
        BadScene{"MalformedLine", "{\n \"camera\": {\"position\": [0, 0, 5],\n \"look_at\": [0 0 0]}, \"nodes\": []}",
                 {"bad.json:3:", "malformed JSON"}},
        BadScene{"DeepNesting", std::string(200, '[') + std::string(200, ']'), {"nested deeper"}},
        BadScene{"Empty", "", {"malformed JSON"}},
        BadScene{"NotAnObject", "[1, 2]", {"expected an object"}}),
    [](const ::testing::TestParamInfo<BadScene>& info) { return std::string(info.param.name); });

TEST(SceneParser, DefaultsAndOptionalStrength)
{
  Scene s = parse_scene(scene_with(R"("kernel": "blinn", "mode": "ratio", "threshold": 0.3)",
                                   "[[0, 0, 0, 1], [1, 2, 3, 0.5, 2.5]]"),
                        "ok.json");
  EXPECT_EQ(s.field.kernel, BC_KERNEL_BLINN);
  EXPECT_EQ(s.field.mode, BC_MODE_RATIO);
  EXPECT_DOUBLE_EQ(s.field.sharpness, 4.0);
  ASSERT_EQ(s.nodes.size(), 2u);
  EXPECT_DOUBLE_EQ(s.nodes[0].strength, 1.0);
  EXPECT_DOUBLE_EQ(s.nodes[1].strength, 2.5);
  EXPECT_EQ(s.camera.up, glm::dvec3(0, 1, 0));
  EXPECT_EQ(s.render.method, BC_METHOD_NEWTON_INTERVAL);
}

TEST(SceneParser, MissingFileNamesThePath)
{
  try {
    load_scene("/nonexistent/scene.json");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/scene.json: cannot open"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace bc::test
