#include "scene/scene_writer.h"

#include <nlohmann/json.hpp>

#include "io/atomic_file.h"

namespace bc {
namespace {

using nlohmann::json;

json vec(const glm::dvec3& v) { return json::array({v.x, v.y, v.z}); }

}  // namespace

std::string scene_to_json(const Scene& s)
{
  json doc = json::object();
  const Camera& c = s.camera;
  doc["camera"] = {{"position", vec(c.position)}, {"look_at", vec(c.look_at)}, {"up", vec(c.up)},
                   {"fov_y", c.fov_y},           {"width", c.width},          {"height", c.height}};
  doc["field"] = {{"kernel", kernel_name(s.field.kernel)},
                  {"mode", mode_name(s.field.mode)},
                  {"threshold", s.field.threshold},
                  {"sharpness", s.field.sharpness}};
  // Lights that follow the camera (the defaults, in camera space) are written in world
  // space, as prepare_frame turns them: the file renders the same.
  glm::dvec3 f = glm::normalize(c.look_at - c.position), r = glm::normalize(glm::cross(f, c.up)), u = glm::cross(r, f);
  json lights = json::array();
  for (const Light& l : s.lights) {
    glm::dvec3 d = s.lights_follow_camera ? glm::normalize(l.direction.x * r + l.direction.y * u - l.direction.z * f)
                                          : l.direction;
    lights.push_back({{"direction", vec(d)}, {"color", vec(l.color)}});
  }
  doc["lights"] = lights;
  doc["material"] = {{"color", vec(s.material.color)},
                     {"ambient", vec(s.material.ambient)},
                     {"specular", s.material.specular},
                     {"shininess", s.material.shininess}};
  doc["background"] = {{"top", vec(s.background.top)}, {"bottom", vec(s.background.bottom)}};
  const RenderSettings& rs = s.render;
  doc["render"] = {{"tile", rs.tile_size},
                   {"method", method_name(rs.method)},
                   {"newton_tolerance", rs.newton_tolerance},
                   {"hit_tolerance", rs.hit_tolerance},
                   {"max_iterations", rs.max_newton_iterations},
                   {"interval_budget", rs.interval_budget},
                   {"k_largest", rs.k_largest},
                   {"ambient_resolution", rs.ambient_resolution}};
  // One line per section, nodes last and one per line, so a large scene stays readable
  // and diffable.
  std::string out = "{\n";
  for (const char* key : {"camera", "field", "lights", "material", "background", "render"})
    out += std::string("  \"") + key + "\": " + doc[key].dump() + ",\n";
  out += "  \"nodes\": [";
  for (size_t i = 0; i < s.nodes.size(); ++i) {
    const SceneNode& n = s.nodes[i];
    out += (i ? ",\n    " : "\n    ") +
           json::array({n.centre.x, n.centre.y, n.centre.z, n.radius, n.strength}).dump();
  }
  out += s.nodes.empty() ? "]\n}\n" : "\n  ]\n}\n";
  return out;
}

void write_scene(const Scene& scene, const std::string& path) { write_file_atomically(path, scene_to_json(scene)); }

}  // namespace bc
