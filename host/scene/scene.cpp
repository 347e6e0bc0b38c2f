#include "scene/scene.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/shared_types_host.h"
#include "io/particle_reader.h"
#include "io/read_file.h"
#include "scene/camera_framing.h"
#include "scene/node_array.h"

namespace bc {
namespace {

using nlohmann::json;

// A key path for messages, e.g. "camera.position" or "nodes[3]".
struct Where {
  const std::string& file;
  std::string path;
  Where at(const std::string& key) const { return {file, path.empty() ? key : path + "." + key}; }
  Where index(size_t i) const { return {file, path + "[" + std::to_string(i) + "]"}; }
};

template <typename... Parts>
[[noreturn]] void bad(const Where& w, const Parts&... parts)
{
  fail(w.file, ": ", w.path.empty() ? std::string("(top level)") : w.path, ": ", parts...);
}

void check_keys(const json& obj, const Where& w, std::initializer_list<const char*> allowed)
{
  if (!obj.is_object()) bad(w, "expected an object, got ", obj.type_name());
  std::set<std::string> names(allowed.begin(), allowed.end());
  for (auto it = obj.begin(); it != obj.end(); ++it)
    if (!names.count(it.key())) {
      std::string list;
      for (const char* n : allowed) list += std::string(list.empty() ? "" : ", ") + n;
      bad(w.at(it.key()), "unknown key (expected one of: ", list, ")");
    }
}

double number(const json& v, const Where& w)
{
  if (!v.is_number()) bad(w, "expected a number, got ", v.type_name());
  double x = v.get<double>();
  if (!std::isfinite(x)) bad(w, "number is not finite (NaN or inf)");
  return x;
}

int integer(const json& v, const Where& w)
{
  double x = number(v, w);
  if (x != std::floor(x) || std::fabs(x) > 2e9) bad(w, "expected an integer, got ", x);
  return static_cast<int>(x);
}

glm::dvec3 vec3(const json& v, const Where& w)
{
  if (!v.is_array() || v.size() != 3) bad(w, "expected an array of 3 numbers");
  return {number(v[0], w.index(0)), number(v[1], w.index(1)), number(v[2], w.index(2))};
}

glm::dvec3 color(const json& v, const Where& w)
{
  glm::dvec3 c = vec3(v, w);
  if (c.x < 0 || c.y < 0 || c.z < 0) bad(w, "colour components must be >= 0");
  return c;
}

std::string text_value(const json& v, const Where& w)
{
  if (!v.is_string()) bad(w, "expected a string, got ", v.type_name());
  return v.get<std::string>();
}

void parse_camera(const json& j, const Where& w, Camera& cam)
{
  check_keys(j, w, {"position", "look_at", "up", "fov_y", "width", "height"});
  if (!j.contains("position")) bad(w.at("position"), "missing");
  if (!j.contains("look_at")) bad(w.at("look_at"), "missing");
  cam.position = vec3(j["position"], w.at("position"));
  cam.look_at = vec3(j["look_at"], w.at("look_at"));
  if (j.contains("up")) cam.up = vec3(j["up"], w.at("up"));
  if (j.contains("fov_y")) cam.fov_y = number(j["fov_y"], w.at("fov_y"));
  if (j.contains("width")) cam.width = integer(j["width"], w.at("width"));
  if (j.contains("height")) cam.height = integer(j["height"], w.at("height"));
}

void parse_field(const json& j, const Where& w, FieldSettings& f)
{
  check_keys(j, w, {"kernel", "mode", "threshold", "sharpness"});
  if (j.contains("kernel")) f.kernel = parse_kernel_name(text_value(j["kernel"], w.at("kernel")), w.file + ": field.kernel");
  if (j.contains("mode")) f.mode = parse_mode_name(text_value(j["mode"], w.at("mode")), w.file + ": field.mode");
  if (f.mode == BC_MODE_SPH && !j.contains("kernel")) f.kernel = BC_KERNEL_CUBIC;  // SPH's usual kernel
  if (j.contains("threshold")) f.threshold = number(j["threshold"], w.at("threshold"));
  if (j.contains("sharpness")) f.sharpness = number(j["sharpness"], w.at("sharpness"));
}

// The DOM holds [] for an inline array; its nodes were read from the text (scene/node_array.h).
void parse_nodes(const json& j, const Where& w, std::optional<NodeArray>& inline_nodes, std::vector<SceneNode>& nodes)
{
  if (!j.is_array()) bad(w, "expected an array of [x, y, z, R] or [x, y, z, R, s]");
  if (!inline_nodes) throw std::logic_error("parse_scene: the nodes array was parsed but not found by scan_scene_text");
  if (inline_nodes->count > kMaxNodes) bad(w, inline_nodes->count, " nodes exceed the limit of ", kMaxNodes);
  if (const auto& e = inline_nodes->node_error) {
    Where wi = w.index(e->index);
    bad(e->value >= 0 ? wi.index(static_cast<size_t>(e->value)) : wi, e->cause);
  }
  nodes = std::move(inline_nodes->nodes);
}

void parse_lights(const json& j, const Where& w, std::vector<Light>& lights)
{
  if (!j.is_array()) bad(w, "expected an array of lights");
  if (j.size() > BC_MAX_LIGHTS) bad(w, "at most ", BC_MAX_LIGHTS, " lights, got ", j.size());
  lights.clear();
  for (size_t i = 0; i < j.size(); ++i) {
    Where wi = w.index(i);
    check_keys(j[i], wi, {"direction", "color"});
    if (!j[i].contains("direction")) bad(wi.at("direction"), "missing");
    Light l;
    l.direction = vec3(j[i]["direction"], wi.at("direction"));
    if (glm::length(l.direction) == 0) bad(wi.at("direction"), "must not be zero");
    l.direction = glm::normalize(l.direction);
    l.color = j[i].contains("color") ? color(j[i]["color"], wi.at("color")) : glm::dvec3(1.0);
    lights.push_back(l);
  }
}

void parse_material(const json& j, const Where& w, Material& m)
{
  check_keys(j, w, {"color", "ambient", "specular", "shininess", "color_by", "color_range", "colormap"});
  if (j.contains("color")) m.color = color(j["color"], w.at("color"));
  if (j.contains("ambient")) m.ambient = color(j["ambient"], w.at("ambient"));
  if (j.contains("specular")) m.specular = number(j["specular"], w.at("specular"));
  if (j.contains("shininess")) m.shininess = number(j["shininess"], w.at("shininess"));
  if (m.specular < 0) bad(w.at("specular"), "must be >= 0");
  if (m.shininess < 1) bad(w.at("shininess"), "must be >= 1");
  if (j.contains("color_by")) {
    m.color_by = text_value(j["color_by"], w.at("color_by"));
    if (m.color_by != "velocity") bad(w.at("color_by"), "'", m.color_by, "' is not a colouring (expected \"velocity\")");
  }
  if (j.contains("color_range")) {
    const json& r = j["color_range"];
    if (!r.is_array() || r.size() != 2) bad(w.at("color_range"), "expected [LO, HI]");
    double lo = number(r[0], w.at("color_range").index(0)), hi = number(r[1], w.at("color_range").index(1));
    if (!(hi > lo)) bad(w.at("color_range"), "HI ", hi, " must be greater than LO ", lo);
    m.color_range = {lo, hi};
  }
  if (j.contains("colormap")) {
    m.colormap = text_value(j["colormap"], w.at("colormap"));
    if (m.colormap != "viridis" && m.colormap != "gray")
      bad(w.at("colormap"), "'", m.colormap, "' is not a colormap (expected viridis or gray)");
  }
}

void parse_background(const json& j, const Where& w, Background& b)
{
  check_keys(j, w, {"top", "bottom"});
  if (j.contains("top")) b.top = color(j["top"], w.at("top"));
  if (j.contains("bottom")) b.bottom = color(j["bottom"], w.at("bottom"));
}

void parse_render(const json& j, const Where& w, RenderSettings& r)
{
  check_keys(j, w, {"tile", "method", "newton_tolerance", "hit_tolerance", "max_iterations", "interval_budget",
                    "k_largest", "ambient_resolution"});
  if (j.contains("tile")) r.tile_size = integer(j["tile"], w.at("tile"));
  if (j.contains("method")) r.method = parse_method_name(text_value(j["method"], w.at("method")), w.file + ": render.method");
  if (j.contains("newton_tolerance")) r.newton_tolerance = number(j["newton_tolerance"], w.at("newton_tolerance"));
  if (j.contains("hit_tolerance")) r.hit_tolerance = number(j["hit_tolerance"], w.at("hit_tolerance"));
  if (j.contains("max_iterations")) r.max_newton_iterations = integer(j["max_iterations"], w.at("max_iterations"));
  if (j.contains("interval_budget")) r.interval_budget = integer(j["interval_budget"], w.at("interval_budget"));
  if (j.contains("k_largest")) r.k_largest = integer(j["k_largest"], w.at("k_largest"));
  if (j.contains("ambient_resolution"))
    r.ambient_resolution = integer(j["ambient_resolution"], w.at("ambient_resolution"));
}

// In camera space (x right, y up, z towards the viewer): a key light above left, a fill.
// "nodes_file": {"path": ..., "radius": R, "strength": s}: which particles to append as nodes;
// load_nodes_file reads them.
NodesFile parse_nodes_file(const json& j, const Where& w)
{
  check_keys(j, w, {"path", "radius", "strength"});
  if (!j.contains("path")) bad(w.at("path"), "missing (the particle file, relative to the scene file's folder)");
  NodesFile file;
  file.path = text_value(j["path"], w.at("path"));
  if (file.path.empty()) bad(w.at("path"), "is empty");
  if (j.contains("radius")) {
    file.radius = number(j["radius"], w.at("radius"));
    if (!(*file.radius > 0)) bad(w.at("radius"), *file.radius, " must be > 0");
  }
  if (j.contains("strength")) file.strength = number(j["strength"], w.at("strength"));
  return file;
}

std::vector<Light> default_lights()
{
  return {{glm::normalize(glm::dvec3(-0.45, 0.65, 0.6)), {0.85, 0.82, 0.78}},
          {glm::normalize(glm::dvec3(0.6, -0.25, 0.5)), {0.25, 0.28, 0.35}}};
}

// A name table of shared_types.h, generated from its list: complete by construction.
struct ListName {
  int number;
  const char* name;
};
#define BC_LIST_NAME(id, number, name) {number, name},
constexpr ListName kKernelNames[] = {BC_KERNEL_LIST(BC_LIST_NAME)};
constexpr ListName kModeNames[] = {BC_MODE_LIST(BC_LIST_NAME)};
constexpr ListName kMethodNames[] = {BC_METHOD_LIST(BC_LIST_NAME)};
#undef BC_LIST_NAME

template <size_t N>
const char* name_of(const ListName (&names)[N], int number)
{
  for (const ListName& n : names)
    if (n.number == number) return n.name;
  return "?";
}

// The number of `name`, or a failure naming `what` and listing the names ("a, b or c").
template <size_t N>
int number_of(const ListName (&names)[N], const std::string& name, const std::string& where, const char* what)
{
  std::string expected;
  for (size_t i = 0; i < N; ++i) {
    if (name == names[i].name) return names[i].number;
    expected += (i == 0 ? "" : i + 1 == N ? " or " : ", ") + std::string(names[i].name);
  }
  fail(where, ": unknown ", what, " '", name, "' (expected ", expected, ")");
}

}  // namespace

const char* kernel_name(int kernel) { return name_of(kKernelNames, kernel); }
const char* mode_name(int mode) { return name_of(kModeNames, mode); }
const char* method_name(int method) { return name_of(kMethodNames, method); }

int parse_kernel_name(const std::string& name, const std::string& where)
{
  return number_of(kKernelNames, name, where, "kernel");
}

int parse_mode_name(const std::string& name, const std::string& where)
{
  return number_of(kModeNames, name, where, "mode");
}

int parse_method_name(const std::string& name, const std::string& where)
{
  return number_of(kMethodNames, name, where, "method");
}

namespace {

// "SOURCE:LINE:COLUMN: malformed JSON: ..." at nlohmann's byte count (1-based: the last byte read).
[[noreturn]] void malformed(const std::string& text, const std::string& source, size_t byte, const std::string& what)
{
  byte = std::min(byte, text.size());
  int line = 1, column = 1;
  for (size_t i = 0; i + 1 < byte; ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  auto pos = what.find("parse error");
  fail(source, ":", line, ":", column, ": malformed JSON: ", pos == std::string::npos ? what : what.substr(pos));
}

// nlohmann parses the text with the inline nodes array (if any) replaced by []. Of two
// errors, in that text and in the array, the first in the file is reported, as a parse of
// the whole text would.
json parse_document(const std::string& text, const std::string& source, const std::optional<NodeArraySpan>& span,
                    const std::optional<NodeArray>& nodes)
{
  const NodeArray::SyntaxError* in_nodes = nodes && nodes->syntax_error ? &*nodes->syntax_error : nullptr;
  auto nodes_malformed = [&] { malformed(text, source, in_nodes->offset + 1, in_nodes->cause); };
  if (!span) {
    try {
      return json::parse(text);
    } catch (const json::parse_error& e) {
      malformed(text, source, e.byte, e.what());
    } catch (const json::exception& e) {  // e.g. a number that overflows a double
      fail(source, ": malformed JSON: ", e.what());
    }
  }
  const std::string rest = text.substr(0, span->begin) + "[]" + text.substr(span->end);
  const size_t after_placeholder = span->begin + 2;  // nlohmann's byte count of the placeholder's ']'
  try {
    json doc = json::parse(rest);
    if (in_nodes) nodes_malformed();
    return doc;
  } catch (const json::parse_error& e) {
    if (e.byte < after_placeholder) malformed(text, source, e.byte, e.what());
    if (in_nodes) nodes_malformed();
    // After the array: nlohmann's message counts lines and columns, so parse a copy of the
    // text with the array blanked (its line breaks kept), which fails at the same place.
    std::string blanked = text;
    std::replace_if(blanked.begin() + static_cast<std::ptrdiff_t>(span->begin) + 1,
                    blanked.begin() + static_cast<std::ptrdiff_t>(span->end) - 1, [](char c) { return c != '\n'; }, ' ');
    try {
      [[maybe_unused]] json parsed = json::parse(blanked);
    } catch (const json::parse_error& again) {
      malformed(text, source, again.byte, again.what());
    } catch (const json::exception& again) {
      fail(source, ": malformed JSON: ", again.what());
    }
    throw std::logic_error("parse_scene: the blanked scene text parsed where the compacted one failed");
  } catch (const json::exception& e) {  // a number that overflows a double: before the array or after it?
    if (in_nodes) {
      try {
        [[maybe_unused]] json parsed = json::parse(text.substr(0, span->begin) + "[]");
      } catch (const json::parse_error&) {  // the text before the array is fine as far as it goes
        nodes_malformed();
      } catch (const json::exception&) {
      }
    }
    fail(source, ": malformed JSON: ", e.what());
  }
}

}  // namespace

Scene parse_scene_settings(const std::string& text, const std::string& source)
{
  const std::optional<NodeArraySpan> span = scan_scene_text(text, source);
  std::optional<NodeArray> inline_nodes;
  if (span) inline_nodes = parse_node_array(text, *span);
  json doc = parse_document(text, source, span, inline_nodes);
  Where top{source, ""};
  check_keys(doc, top, {"camera", "field", "nodes", "nodes_file", "lights", "material", "background", "render"});
  Scene scene;
  scene.source = source;
  const bool has_file = doc.contains("nodes_file");
  if (!doc.contains("camera") && !has_file) bad(top.at("camera"), "missing (a scene needs a camera)");
  scene.camera_given = doc.contains("camera");
  if (doc.contains("camera")) parse_camera(doc["camera"], top.at("camera"), scene.camera);
  if (doc.contains("field")) parse_field(doc["field"], top.at("field"), scene.field);
  if (!doc.contains("nodes") && !has_file) bad(top.at("nodes"), "missing (an empty list [] renders the background)");
  if (doc.contains("nodes")) parse_nodes(doc["nodes"], top.at("nodes"), inline_nodes, scene.nodes);
  if (!scene.nodes.empty()) scene.velocity_source = source + ": nodes (given inline, without velocities)";
  if (has_file) scene.nodes_file = parse_nodes_file(doc["nodes_file"], top.at("nodes_file"));
  scene.lights = default_lights();
  if (doc.contains("lights")) {
    parse_lights(doc["lights"], top.at("lights"), scene.lights);
    scene.lights_follow_camera = false;
  }
  if (doc.contains("material")) parse_material(doc["material"], top.at("material"), scene.material);
  if (doc.contains("background")) parse_background(doc["background"], top.at("background"), scene.background);
  if (doc.contains("render")) parse_render(doc["render"], top.at("render"), scene.render);
  return scene;
}

void load_nodes_file(Scene& scene)
{
  Where top{scene.source, ""};
  if (scene.nodes_file) {
    const NodesFile& file = *scene.nodes_file;
    Where w = top.at("nodes_file");
    std::filesystem::path path(file.path);
    if (path.is_relative()) path = std::filesystem::path(scene.source).parent_path() / path;
    ParticleSet particles;
    try {
      particles = read_particles(path.string());
    } catch (const Error& e) {
      bad(w, e.what());
    }
    if (scene.nodes.size() + particles.positions.size() > kMaxNodes)
      bad(w, scene.nodes.size(), " nodes and ", particles.positions.size(), " particles exceed the limit of ", kMaxNodes,
          " nodes");
    size_t before = scene.nodes.size();
    append_particles(scene.nodes, particles, file.radius, file.strength, scene.source + ": " + w.at("radius").path);
    append_particle_velocities(scene, particles, before);
  }
  if (!scene.camera_given) {  // nodes_file without a camera: one that frames the nodes
    if (scene.nodes.empty()) bad(top.at("camera"), "missing, and there are no nodes to frame (nodes_file has no particles)");
    int width = scene.camera.width, height = scene.camera.height;
    scene.camera = frame_nodes(scene.nodes);
    scene.camera.width = width;
    scene.camera.height = height;
  }
}

Scene parse_scene(const std::string& text, const std::string& source)
{
  Scene scene = parse_scene_settings(text, source);
  load_nodes_file(scene);
  validate_scene(scene);
  return scene;
}

void validate_scene(const Scene& s)
{
  const std::string& f = s.source;
  const Camera& c = s.camera;
  auto side = [&](int v, const char* key) {
    if (v <= 0 || v > kMaxImageSide) fail(f, ": camera.", key, ": ", v, " is outside 1..", kMaxImageSide);
  };
  side(c.width, "width");
  side(c.height, "height");
  if (static_cast<long long>(c.width) * c.height > kMaxImagePixels)
    fail(f, ": camera: ", c.width, "x", c.height, " exceeds the limit of ", kMaxImagePixels, " pixels");
  if (!(c.fov_y > 0 && c.fov_y < 179)) fail(f, ": camera.fov_y: ", c.fov_y, " is outside (0, 179) degrees");
  glm::dvec3 forward = c.look_at - c.position;
  if (glm::length(forward) == 0) fail(f, ": camera.look_at: equals camera.position");
  if (glm::length(glm::cross(glm::normalize(forward), c.up)) < 1e-9)
    fail(f, ": camera.up: zero or parallel to the view direction");
  if (!(s.field.threshold > 0)) fail(f, ": field.threshold: ", s.field.threshold, " must be > 0");
  if (s.field.threshold < kMinNodeRadius || s.field.threshold > kMaxNodeExtent)
    fail(f, ": field.threshold: ", s.field.threshold, " is outside ", kMinNodeRadius, "..", kMaxNodeExtent,
         " (the device computes in single precision)");
  if (!(s.field.sharpness > 0)) fail(f, ": field.sharpness: ", s.field.sharpness, " must be > 0");
  const RenderSettings& r = s.render;
  if (r.tile_size < 1 || r.tile_size > 256) fail(f, ": render.tile: ", r.tile_size, " is outside 1..256");
  if (!(r.newton_tolerance > 0 && r.newton_tolerance < 1)) fail(f, ": render.newton_tolerance: must be in (0, 1)");
  if (!(r.hit_tolerance > 0 && r.hit_tolerance < 1)) fail(f, ": render.hit_tolerance: must be in (0, 1)");
  if (r.max_newton_iterations < 1 || r.max_newton_iterations > 1000)
    fail(f, ": render.max_iterations: ", r.max_newton_iterations, " is outside 1..1000");
  if (r.interval_budget < 1 || r.interval_budget > 1000000)
    fail(f, ": render.interval_budget: ", r.interval_budget, " is outside 1..1000000");
  if (r.k_largest < 0 || r.k_largest > kMaxKLargest)
    fail(f, ": render.k_largest: ", r.k_largest, " is outside 0..", kMaxKLargest, " (0: every term exactly)");
  if (r.ambient_resolution < 1 || r.ambient_resolution > kMaxAmbientResolution)
    fail(f, ": render.ambient_resolution: ", r.ambient_resolution, " is outside 1..", kMaxAmbientResolution);
  if (r.k_largest > 0 && s.field.mode == BC_MODE_RATIO)
    fail(f, ": render.k_largest: the ambient grid approximates sum mode (and sph) only, not field.mode ratio; "
         "set render.k_largest to 0");
  for (size_t i = 0; i < s.nodes.size(); ++i) {
    const SceneNode& n = s.nodes[i];
    if (!(std::isfinite(n.centre.x) && std::isfinite(n.centre.y) && std::isfinite(n.centre.z)))
      fail(f, ": nodes[", i, "]: centre is not finite");
    if (!(n.radius > 0) || !std::isfinite(n.radius)) fail(f, ": nodes[", i, "][3]: radius R = ", n.radius, " must be > 0");
    if (!std::isfinite(n.strength)) fail(f, ": nodes[", i, "][4]: strength is not finite");
    // Finite in double is not enough: the device computes in float, where squares of these overflow.
    if (n.radius < kMinNodeRadius || n.radius > kMaxNodeExtent)
      fail(f, ": nodes[", i, "][3]: radius R = ", n.radius, " is outside ", kMinNodeRadius, "..", kMaxNodeExtent,
           " (the device computes in single precision)");
    if (double d = glm::length(n.centre - c.position); !(d + n.radius <= kMaxNodeExtent))
      fail(f, ": nodes[", i, "]: the node reaches ", d + n.radius, " from the camera, beyond ", kMaxNodeExtent,
           " (the device computes in single precision; move the camera or the nodes)");
    if (std::fabs(n.strength) > kMaxNodeExtent)
      fail(f, ": nodes[", i, "][4]: strength ", n.strength, " is outside -", kMaxNodeExtent, "..", kMaxNodeExtent,
           " (the device computes in single precision)");
    if (s.field.mode != BC_MODE_SUM && !(n.strength > 0))
      fail(f, ": nodes[", i, "][4]: strength ", n.strength, " must be > 0 in ", mode_name(s.field.mode), " mode");
  }
}

void append_particles(std::vector<SceneNode>& nodes, const ParticleSet& particles, std::optional<double> radius,
                      double strength, const std::string& where)
{
  const size_t n = particles.positions.size();
  if (particles.radius.empty() && !radius && n > 0)
    fail(where, ": missing (", particles.source, " has no per-particle radius; give a default radius)");
  if (radius && !(std::isfinite(*radius) && *radius > 0)) fail(where, ": ", *radius, " must be finite and > 0");
  if (!std::isfinite(strength)) fail(where, ": the default strength ", strength, " is not finite");
  if (nodes.size() + n > kMaxNodes) fail(where, ": ", nodes.size() + n, " nodes exceed the limit of ", kMaxNodes);
  nodes.reserve(nodes.size() + n);
  for (size_t i = 0; i < n; ++i)
    nodes.push_back({particles.positions[i], particles.radius.empty() ? *radius : particles.radius[i],
                     particles.strength.empty() ? strength : particles.strength[i]});
}

void append_particle_velocities(Scene& scene, const ParticleSet& particles, size_t nodes_before)
{
  if (!scene.velocity_source.empty()) return;  // some earlier node has none: none has a full set
  if (particles.velocity.empty() || scene.node_velocity.size() != nodes_before) {
    scene.velocity_source = particles.velocity.empty() ? particles.source : scene.source;
    scene.node_velocity.clear();
    return;
  }
  scene.node_velocity.insert(scene.node_velocity.end(), particles.velocity.begin(), particles.velocity.end());
}

Scene particle_scene(const ParticleSet& particles, std::optional<double> radius, double strength)
{
  Scene s;
  s.source = particles.source;
  s.field.kernel = BC_KERNEL_CUBIC;
  s.field.mode = BC_MODE_SUM;
  s.field.threshold = 0.5;
  s.lights = default_lights();
  append_particles(s.nodes, particles, radius, strength, "--radius");
  append_particle_velocities(s, particles, 0);
  if (s.nodes.empty()) fail(particles.source, ": no particles to render");
  s.camera = frame_nodes(s.nodes);
  s.camera_given = false;
  return s;
}

std::string read_scene_text(const std::string& path) { return read_file(path, "scene file"); }

Scene load_scene(const std::string& path) { return parse_scene(read_scene_text(path), path); }

}  // namespace bc
