#include "sim/blend_demo.h"

#include <cmath>

#include "core/shared_types_host.h"
#include "scene/camera_framing.h"

namespace bc {
namespace {

template <typename... Parts>
[[noreturn]] void bad_field(const char* field, const Parts&... parts)
{
  fail("blend config: ", field, ": ", parts...);
}

void need_positive(const char* field, double v)
{
  if (!(std::isfinite(v) && v > 0)) bad_field(field, v, " must be finite and > 0");
}

bool finite3(glm::vec3 v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// Where s (1 - q)^2 = T for the blob kernel: the radius of one node's own surface.
double solo_radius(const BlendConfig& c)
{
  return c.node_radius * std::sqrt(1 - std::sqrt(double(c.threshold) / c.node_strength));
}

}  // namespace

void validate_blend_config(const BlendConfig& c)
{
  need_positive("node_radius", c.node_radius);
  need_positive("node_strength", c.node_strength);
  need_positive("threshold", c.threshold);
  if (c.threshold >= c.node_strength)
    bad_field("threshold", c.threshold, " must be below node_strength ", c.node_strength, " (else no node has a surface)");
  need_positive("rest_distance", c.rest_distance);
  need_positive("cutoff", c.cutoff);
  if (c.cutoff <= c.rest_distance) bad_field("cutoff", c.cutoff, " must exceed rest_distance ", c.rest_distance);
  need_positive("spring", c.spring);
  if (!(std::isfinite(c.damping) && c.damping >= 0)) bad_field("damping", c.damping, " must be finite and >= 0");
  if (!finite3(c.gravity)) bad_field("gravity", "must be finite");
  if (!std::isfinite(c.floor_y)) bad_field("floor_y", "must be finite");
  if (!(std::isfinite(c.contact_radius) && c.contact_radius >= 0))
    bad_field("contact_radius", c.contact_radius, " must be finite and >= 0");
  if (!(c.floor_restitution >= 0 && c.floor_restitution <= 1)) bad_field("floor_restitution", "must be in 0..1");
  if (!(std::isfinite(c.floor_friction) && c.floor_friction >= 0))
    bad_field("floor_friction", c.floor_friction, " must be finite and >= 0");
  need_positive("time_step", c.time_step);
  if (c.substeps < 1 || c.substeps > 10000) bad_field("substeps", c.substeps, " is outside 1..10000");
  // Explicit stability of the stiffest spring: omega dt well under 2.
  double dt = double(c.time_step) / c.substeps;
  if (std::sqrt(2.0 * c.spring) * dt > 0.5)
    bad_field("substeps", c.substeps, ": a sub-step of ", dt, " s is too long for spring ", c.spring,
              " (sqrt(2 spring) dt must stay under 0.5)");
  for (const glm::vec3& x : c.start)
    if (!finite3(x)) bad_field("start", "positions must be finite");
}

BlendDemo::BlendDemo(ClRuntime& runtime, const BlendConfig& config) : runtime_(runtime), config_(config)
{
  validate_blend_config(config_);
  contact_ = config_.contact_radius > 0 ? config_.contact_radius : float(solo_radius(config_));
  size_t total = 0;
  make_buffer(runtime_, nodes_buffer_, 3 * sizeof(Node), nullptr, "blend demo nodes", "(a fixed size)", total, true);
  reset();
}

void BlendDemo::reset()
{
  for (int i = 0; i < 3; ++i) {
    x_[i] = glm::dvec3(config_.start[i]);
    x_[i].y = std::max(x_[i].y, double(config_.floor_y) + contact_);
    v_[i] = glm::dvec3(0);
  }
  time_ = 0;
  upload();
}

void BlendDemo::step(int n)
{
  const BlendConfig& c = config_;
  const double dt = double(c.time_step) / c.substeps;
  const double floor = double(c.floor_y) + contact_;
  for (int s = 0; s < n * c.substeps; ++s) {
    std::array<glm::dvec3, 3> a;
    a.fill(glm::dvec3(c.gravity));
    for (int i = 0; i < 3; ++i)
      for (int j = i + 1; j < 3; ++j) {
        glm::dvec3 d = x_[j] - x_[i];
        double r = glm::length(d);
        if (r >= c.cutoff || r <= 0) continue;
        glm::dvec3 u = d / r;
        double fall = 1 - r / c.cutoff;
        // Attraction beyond rest_distance, repulsion inside it, fading out at cutoff.
        double f = c.spring * (r - c.rest_distance) * fall * fall;
        // Damping of the approach speed, so the blend settles instead of ringing.
        f += c.damping * glm::dot(v_[j] - v_[i], u) * fall;
        a[i] += f * u;
        a[j] -= f * u;
      }
    for (int i = 0; i < 3; ++i) {
      v_[i] += a[i] * dt;
      x_[i] += v_[i] * dt;
      if (x_[i].y <= floor) {
        x_[i].y = floor;
        if (v_[i].y < 0) v_[i].y = -c.floor_restitution * v_[i].y;
        double keep = 1 / (1 + c.floor_friction * dt);
        v_[i].x *= keep;
        v_[i].z *= keep;
      }
    }
    time_ += dt;
  }
  upload();
}

void BlendDemo::upload()
{
  Node nodes[3];
  for (int i = 0; i < 3; ++i) {
    nodes[i].centre_radius = {float(x_[i].x), float(x_[i].y), float(x_[i].z), config_.node_radius};
    nodes[i].strength_hull = {config_.node_strength, 0, 0, 0};
  }
  cl_check(clEnqueueWriteBuffer(runtime_.queue(), nodes_buffer_.h, CL_TRUE, 0, sizeof nodes, nodes, 0, nullptr, nullptr),
           "clEnqueueWriteBuffer(blend demo nodes)");
}

std::vector<glm::vec3> BlendDemo::positions() const
{
  return {glm::vec3(x_[0]), glm::vec3(x_[1]), glm::vec3(x_[2])};
}

std::vector<glm::vec3> BlendDemo::velocities() const
{
  return {glm::vec3(v_[0]), glm::vec3(v_[1]), glm::vec3(v_[2])};
}

Scene blend_scene(const BlendConfig& config)
{
  Scene s = parse_scene(R"({"camera": {"position": [0, 0, 5], "look_at": [0, 0, 0]}, "nodes": []})", "blend scene");  // every default, lights included
  s.source = "blend scene";
  s.field.kernel = BC_KERNEL_BLOB;
  s.field.mode = BC_MODE_SUM;
  s.field.threshold = config.threshold;
  // Frame where the nodes go: their starts and the spots under them on the floor.
  std::vector<SceneNode> reach;
  for (const glm::vec3& x : config.start) {
    reach.push_back({glm::dvec3(x), double(config.node_radius), 1});
    reach.push_back({glm::dvec3(x.x, config.floor_y, x.z), double(config.node_radius), 1});
  }
  s.camera = frame_nodes(reach);
  return s;
}

}  // namespace bc
