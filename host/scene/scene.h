#pragma once
// The scene as the user wrote it, in double precision and world coordinates.
// Format: docs/scene-format.md.
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <glm/glm.hpp>

namespace bc {

struct Camera {
  glm::dvec3 position{0, 0, 5};
  glm::dvec3 look_at{0, 0, 0};
  glm::dvec3 up{0, 1, 0};
  double fov_y = 40;  // vertical, degrees
  int width = 512;
  int height = 512;
};

struct FieldSettings {
  int kernel = 0;  // BC_KERNEL_*
  int mode = 0;    // BC_MODE_*
  double threshold = 0.5;
  double sharpness = 4;  // blinn's a
};

struct SceneNode {
  glm::dvec3 centre;
  double radius;
  double strength;
};

struct Light {
  glm::dvec3 direction;  // towards the light, unit (world space; camera space for the defaults)
  glm::dvec3 color;
};

struct Material {
  glm::dvec3 color{0.80, 0.45, 0.30};
  glm::dvec3 ambient{0.12, 0.13, 0.16};
  double specular = 0.35;
  double shininess = 48;
  // Per-node colour (docs/scene-format.md): "" (the colour above) or "velocity" (speed through
  // the colormap over color_range, [min, max] of the speeds when not given).
  std::string color_by;
  std::optional<std::pair<double, double>> color_range;
  std::string colormap = "viridis";
};

struct Background {
  glm::dvec3 top{0.32, 0.40, 0.52};
  glm::dvec3 bottom{0.06, 0.07, 0.09};
};

struct RenderSettings {
  // 8: on the SPH frames, bench scale's dense blocks and 10^6 nodes the render and its binning
  // together took 4-18% less than with 16 (and 32) on PoCL and Intel's CPU runtime, the same
  // pixels, and no scene measured slower; 4 doubled the binning (README, "Tile size").
  int tile_size = 8;
  int method = 1;                   // BC_METHOD_*, default newton+interval
  double newton_tolerance = 1e-4;   // relative to the median node radius
  double hit_tolerance = 1e-5;      // relative to the median node radius
  int max_newton_iterations = 16;
  int interval_budget = 2048;       // bound evaluations per ray
  int k_largest = 0;                // > 0: K largest terms exactly, the rest from the ambient grid
  int ambient_resolution = 64;      // the ambient grid's cells along its longest axis
};

// "nodes_file": particles appended as nodes. The path as written (a sequence's frame pattern
// until a frame is chosen), relative to the scene file's folder.
struct NodesFile {
  std::string path;
  std::optional<double> radius;
  double strength = 1;
};

struct Scene {
  std::string source;  // file name, for messages
  Camera camera;
  bool camera_given = true;  // false: framed from the nodes (no "camera" key)
  FieldSettings field;
  std::vector<SceneNode> nodes;
  std::vector<Light> lights;
  bool lights_follow_camera = true;  // no "lights" key: default lights, given in camera space
  Material material;
  Background background;
  RenderSettings render;
  // One velocity per node when every node came from particle files with velocities, else
  // empty; velocity_source names where nodes without one came from (messages).
  std::vector<glm::dvec3> node_velocity;
  std::string velocity_source;
  std::optional<NodesFile> nodes_file;
};

// Limits that refuse absurd inputs before anything is allocated.
inline constexpr int kMaxImageSide = 16384;
inline constexpr long long kMaxImagePixels = 1LL << 26;
inline constexpr size_t kMaxNodes = 50'000'000;
// The device computes in single precision (float: 1e-38..3e38), with squares of distances:
// radii, thresholds and camera distances (centre distance + radius), |strength|, stay in
// kMinNodeRadius..kMaxNodeExtent.
inline constexpr double kMinNodeRadius = 1e-18;
inline constexpr double kMaxNodeExtent = 1e18;
// render.k_largest and render.ambient_resolution (render/ambient_grid.h).
inline constexpr int kMaxKLargest = 64;
inline constexpr int kMaxAmbientResolution = 1024;

// A scene file's whole scene: parsed, its nodes_file read, its camera framed, validated.
Scene load_scene(const std::string& path);
Scene parse_scene(const std::string& text, const std::string& source);

// The parts of a scene: the file parsed without reading nodes_file (a sequence's frame
// pattern), framing a missing camera or validating; then the nodes file read and the camera
// framed (load_nodes_file); then validate_scene, once, after any overrides.
std::string read_scene_text(const std::string& path);
Scene parse_scene_settings(const std::string& text, const std::string& source);
void load_nodes_file(Scene& scene);

struct ParticleSet;  // io/particle_reader.h

// Keeps scene.node_velocity one per node after particles were appended: their velocities
// when every node so far has one, else empty with velocity_source naming the first source
// without (where: inline nodes or a file).
void append_particle_velocities(Scene& scene, const ParticleSet& particles, size_t nodes_before);

// Appends particles as nodes: each takes the file's own radius / strength where it has them,
// else `radius` / `strength`. Fails naming `where` when neither gives a radius, or when a
// default is not finite or the radius not > 0.
void append_particles(std::vector<SceneNode>& nodes, const ParticleSet& particles, std::optional<double> radius,
                      double strength, const std::string& where);

// The scene of `blobcast render --particles` (no scene file): kernel cubic, mode sum,
// threshold 0.5, the default lights and material, a camera that frames the particles. Not yet
// validated (validate_scene, after any overrides).
Scene particle_scene(const ParticleSet& particles, std::optional<double> radius, double strength);

// Checks what the parser cannot see alone (also after command-line overrides).
void validate_scene(const Scene& scene);

const char* kernel_name(int kernel);
const char* mode_name(int mode);
const char* method_name(int method);
int parse_kernel_name(const std::string& name, const std::string& where);
int parse_mode_name(const std::string& name, const std::string& where);
int parse_method_name(const std::string& name, const std::string& where);

}  // namespace bc
