#include "bench/povray_peer.h"

#include <OpenImageIO/imageio.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.h"
#include "io/atomic_file.h"
#include "core/shared_types_host.h"

namespace bc {
namespace {

namespace fs = std::filesystem;

// POV-Ray's left-handed frame: x mirrored.
glm::dvec3 mirror(glm::dvec3 v) { return {-v.x, v.y, v.z}; }

void vec(std::ostream& out, glm::dvec3 v) { out << '<' << v.x << ',' << v.y << ',' << v.z << '>'; }

std::string shell_quote(const std::string& s)
{
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace

std::string find_povray()
{
  const char* path = std::getenv("PATH");
  if (!path) return "";
  std::stringstream dirs(path);
  for (std::string d; std::getline(dirs, d, ':');) {
    if (d.empty()) continue;
    fs::path p = fs::path(d) / "povray";
    std::error_code ec;
    if (fs::is_regular_file(p, ec) && (fs::status(p, ec).permissions() & fs::perms::owner_exec) != fs::perms::none)
      return p.string();
  }
  return "";
}

std::string povray_scene_text(const Scene& s)
{
  if (s.field.kernel != BC_KERNEL_BLOB || s.field.mode != BC_MODE_SUM)
    fail(s.source, ": POV-Ray's blob matches only kernel blob in mode sum (this scene: ", kernel_name(s.field.kernel),
         ", ", mode_name(s.field.mode), ")");
  const Camera& c = s.camera;
  // The pinhole of docs/scene-format.md: d = f + (2(i+1/2)/W - 1) h (W/H) r + (1 - 2(j+1/2)/H) h u.
  // POV-Ray's perspective camera: d = direction + (x/W - 1/2) right + (1/2 - y/H) up.
  glm::dvec3 f = glm::normalize(c.look_at - c.position);
  glm::dvec3 r = glm::normalize(glm::cross(f, c.up));
  glm::dvec3 u = glm::cross(r, f);
  double h = std::tan(c.fov_y * 0.5 * M_PI / 180);
  double aspect = static_cast<double>(c.width) / c.height;
  std::ostringstream out;
  out.precision(10);
  out << "// written by blobcast bench scale: " << s.source << ", " << s.nodes.size() << " nodes\n"
      << "global_settings { assumed_gamma 1 ambient_light 1 }\n"
      << "background { color rgb 0 }\n"
      << "camera { perspective location ";
  vec(out, mirror(c.position));
  out << " direction ";
  vec(out, mirror(f));
  out << " right ";
  vec(out, mirror(2 * h * aspect * r));
  out << " up ";
  vec(out, mirror(2 * h * u));
  out << " }\n"
      << "blob {\n  threshold " << s.field.threshold << '\n';
  for (const SceneNode& n : s.nodes) {
    out << "  sphere { ";
    vec(out, mirror(n.centre));
    out << ", " << n.radius << ", strength " << n.strength << " }\n";
  }
  out << "  texture { pigment { color rgb 1 } finish { ambient 1 diffuse 0 specular 0 phong 0 } }\n"
      << "  no_shadow\n}\n";
  return out.str();
}

PovrayRender render_with_povray(const std::string& povray, const Scene& scene, const std::string& dir, int threads)
{
  fs::create_directories(dir);
  write_file_atomically((fs::path(dir) / "scene.pov").string(), povray_scene_text(scene));
  fs::path png = fs::path(dir) / "povray.png";
  std::error_code ec;
  fs::remove(png, ec);
  // POV-Ray's default I/O restrictions allow writing below the working folder only: run there.
  std::ostringstream cmd;
  cmd << "cd " << shell_quote(dir) << " && " << shell_quote(povray) << " +Iscene.pov +Opovray.png +FN8 +W"
      << scene.camera.width << " +H" << scene.camera.height << " +WT" << threads
      << " -A -D -P -V +Q9 >povray.log 2>&1";
  auto t0 = std::chrono::steady_clock::now();
  int rc = std::system(cmd.str().c_str());
  PovrayRender result;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::string log = (fs::path(dir) / "povray.log").string();
  if (rc != 0 || !fs::exists(png)) fail("povray: `", cmd.str(), "` failed (status ", rc, "); see ", log);
  auto in = OIIO::ImageInput::open(png.string());
  if (!in) fail(png.string(), ": cannot read POV-Ray's output: ", OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.width != scene.camera.width || spec.height != scene.camera.height)
    fail(png.string(), ": POV-Ray wrote ", spec.width, "x", spec.height, ", expected ", scene.camera.width, "x",
         scene.camera.height);
  std::vector<float> px(static_cast<size_t>(spec.width) * spec.height * spec.nchannels);
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, px.data()))
    fail(png.string(), ": cannot read POV-Ray's output: ", in->geterror());
  result.hit_mask.resize(static_cast<size_t>(spec.width) * spec.height);
  for (size_t k = 0; k < result.hit_mask.size(); ++k) result.hit_mask[k] = px[k * spec.nchannels] > 0.5f;
  return result;
}

}  // namespace bc
