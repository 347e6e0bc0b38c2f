// The Python package's extension module (`blobcast._blobcast`): the render job of
// app/render_job.h behind numpy arrays. One RenderSession per device selector lives for the
// process, so a loop over frames builds the context and the kernels once. docs/python.md.
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "app/render_job.h"
#include "cl/cl_runtime.h"
#include "core/error.h"
#include "core/shared_types_host.h"
#include "io/particle_reader.h"
#include "scene/scene.h"

namespace py = pybind11;

namespace bc {
namespace {

RenderSession& session_for(const std::string& device)
{
  static std::map<std::string, std::unique_ptr<RenderSession>> sessions;
  auto& s = sessions[device];
  if (!s) s = std::make_unique<RenderSession>(device);
  return *s;
}

// Python values to JSON (dicts in the scene format) through Python's own json module, so every
// number, list and nested dict arrives as it would from a file.
nlohmann::json to_json(const py::handle& value)
{
  py::object dumps = py::module_::import("json").attr("dumps");
  return nlohmann::json::parse(dumps(value).cast<std::string>());
}

py::object to_python(const nlohmann::json& value)
{
  py::object loads = py::module_::import("json").attr("loads");
  return loads(value.dump());
}

// A rendered image: its pixels (numpy arrays, made on first use), the camera and the figures.
class Image {
 public:
  explicit Image(RenderResult result) : result_(std::move(result)) {}
  int width() const { return result_.image.width; }
  int height() const { return result_.image.height; }

  py::array_t<float> rgba() const
  {
    return pixel_array<float, 4>([](const PixelResult& p, float* o) {
      o[0] = p.rgba.x, o[1] = p.rgba.y, o[2] = p.rgba.z, o[3] = p.rgba.w;
    });
  }
  py::array_t<float> depth() const
  {
    return pixel_array<float, 1>([](const PixelResult& p, float* o) {
      *o = is_hit(p) ? p.normal_depth.w : std::numeric_limits<float>::infinity();
    });
  }
  py::array_t<float> normal() const
  {
    return pixel_array<float, 3>([](const PixelResult& p, float* o) {
      bool hit = is_hit(p);
      o[0] = hit ? p.normal_depth.x : 0, o[1] = hit ? p.normal_depth.y : 0, o[2] = hit ? p.normal_depth.z : 0;
    });
  }
  py::array_t<bool> hit() const
  {
    return pixel_array<bool, 1>([](const PixelResult& p, bool* o) { *o = is_hit(p); });
  }
  py::array_t<uint8_t> status() const
  {
    return pixel_array<uint8_t, 1>([](const PixelResult& p, uint8_t* o) { *o = static_cast<uint8_t>(p.status); });
  }
  py::object camera() const { return to_python(camera_json(result_.scene.camera)); }
  py::object stats() const { return to_python(render_stats_json(result_)); }
  void save(const std::string& path) const { write_image(path, result_.image, result_.image_options); }

 private:
  static bool is_hit(const PixelResult& p) { return p.status == BC_STATUS_NEWTON || p.status == BC_STATUS_INTERVAL; }

  template <typename T, int Channels, typename Fill>
  py::array_t<T> pixel_array(Fill fill) const
  {
    const RenderedImage& img = result_.image;
    std::vector<py::ssize_t> shape = {img.height, img.width};
    if (Channels > 1) shape.push_back(Channels);
    py::array_t<T> out(shape);
    T* data = out.mutable_data();
    for (size_t i = 0; i < img.pixels.size(); ++i) fill(img.pixels[i], data + i * Channels);
    return out;
  }

  RenderResult result_;
};

// The camera keyword: a dict with the scene format's camera keys, parsed by the scene parser.
Camera camera_from_dict(const py::dict& camera)
{
  nlohmann::json doc = {{"camera", to_json(camera)}, {"nodes", nlohmann::json::array()}};
  return parse_scene_settings(doc.dump(), "camera=").camera;
}

// An (N, 3) float32 or float64 array, read in place (no copy), checked for shape and NaN.
template <typename T, int Flags>
void read_points(const py::array_t<T, Flags>& a, ParticleSet& particles)
{
  auto v = a.template unchecked<2>();
  particles.positions.resize(static_cast<size_t>(v.shape(0)));
  for (py::ssize_t i = 0; i < v.shape(0); ++i) {
    double x = v(i, 0), y = v(i, 1), z = v(i, 2);
    if (!(std::isfinite(x) && std::isfinite(y) && std::isfinite(z)))
      throw py::value_error("points[" + std::to_string(i) + "] is not finite (" + std::to_string(x) + ", " +
                            std::to_string(y) + ", " + std::to_string(z) + ")");
    particles.positions[static_cast<size_t>(i)] = {x, y, z};
  }
}

ParticleSet particles_from(const py::array& points, const py::object& strengths)
{
  if (points.ndim() != 2 || points.shape(1) != 3)
    throw py::value_error("points: expected an (N, 3) array, got shape " +
                          py::str(py::tuple(py::cast(std::vector<py::ssize_t>(
                                      points.shape(), points.shape() + points.ndim())))).cast<std::string>());
  if (points.shape(0) == 0) throw py::value_error("points: no points to render");
  ParticleSet particles;
  particles.source = "points";
  if (points.dtype().is(py::dtype::of<float>()))
    read_points(points.cast<py::array_t<float>>(), particles);
  else if (points.dtype().is(py::dtype::of<double>()))
    read_points(points.cast<py::array_t<double>>(), particles);
  else
    read_points(py::array_t<double, py::array::c_style | py::array::forcecast>(points), particles);
  if (!strengths.is_none()) {
    auto s = py::array_t<double, py::array::c_style | py::array::forcecast>(strengths);
    if (s.ndim() != 1 || s.shape(0) != points.shape(0))
      throw py::value_error("strengths: expected one per point (" + std::to_string(points.shape(0)) + "), got " +
                            std::to_string(s.size()));
    auto v = s.unchecked<1>();
    particles.strength.resize(static_cast<size_t>(v.shape(0)));
    for (py::ssize_t i = 0; i < v.shape(0); ++i) {
      if (!std::isfinite(v(i))) throw py::value_error("strengths[" + std::to_string(i) + "] is not finite");
      particles.strength[static_cast<size_t>(i)] = v(i);
    }
  }
  return particles;
}

Image render_particles(const py::array& points, double radius, const std::string& mode, double threshold,
                       const std::string& kernel, const py::object& strengths, const py::object& camera, int width,
                       int height, const std::string& method, int samples, const std::optional<std::string>& device)
{
  if (!(std::isfinite(radius) && radius > 0))
    throw py::value_error("radius: " + std::to_string(radius) + " must be finite and > 0");
  ParticleSet particles = particles_from(points, strengths);
  RenderRequest q;
  q.source.scene = particle_scene(particles, radius, 1.0);
  SettingsPatch& p = q.patch;
  if (!camera.is_none()) p.camera = camera_from_dict(camera.cast<py::dict>());
  p.width = width;
  p.height = height;
  p.kernel = parse_kernel_name(kernel, "kernel");
  p.mode = parse_mode_name(mode, "mode");
  p.threshold = threshold;
  p.method = parse_method_name(method, "method");
  q.samples = samples;
  py::gil_scoped_release release;  // the render runs on the device and its threads
  return Image(run_render_job(session_for(device.value_or("")), q, nullptr));
}

Image render_scene(const py::object& scene, const std::optional<std::string>& device)
{
  RenderRequest q;
  if (py::isinstance<py::dict>(scene)) {
    q.source.scene = parse_scene_settings(to_json(scene).dump(), "scene dict");
  } else {
    q.source.scene_path = py::str(py::module_::import("os").attr("fspath")(scene)).cast<std::string>();
  }
  py::gil_scoped_release release;
  return Image(run_render_job(session_for(device.value_or("")), q, nullptr));
}

std::vector<std::string> devices()
{
  std::vector<std::string> out;
  for (const DeviceInfo& d : list_devices())
    out.push_back("[" + std::to_string(d.index) + "] " + d.platform + " | " + d.name + " | " + d.type);
  return out;
}

}  // namespace
}  // namespace bc

PYBIND11_MODULE(_blobcast, m)
{
  using namespace bc;
  m.attr("__version__") = BLOBCAST_VERSION;
  m.doc() = "blobcast: ray-cast implicit surfaces of radial kernels (metaballs, SPH fluids) on OpenCL";
  static py::exception<Error> error(m, "Error", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      error(e.what());
    }
  });
  py::class_<Image>(m, "Image", "A rendered image: numpy arrays of its pixels, the camera and the render's figures.")
      .def_property_readonly("width", &Image::width)
      .def_property_readonly("height", &Image::height)
      .def_property_readonly("rgba", &Image::rgba, "H x W x 4 float32: linear shaded colour, alpha 1 on hits")
      .def_property_readonly("depth", &Image::depth, "H x W float32: distance along the unit ray, inf on a miss")
      .def_property_readonly("normal", &Image::normal, "H x W x 3 float32: unit outward world normal (0 on a miss)")
      .def_property_readonly("hit", &Image::hit, "H x W bool")
      .def_property_readonly("status", &Image::status, "H x W uint8: 0 miss, 1 Newton, 2 interval, 3 unresolved")
      .def_property_readonly("camera", &Image::camera, "the camera rendered, as a dict in the scene format")
      .def_property_readonly("stats", &Image::stats, "every figure `blobcast render --stats-json` writes")
      .def("save", &Image::save, py::arg("path"), "write PNG (shaded 8-bit) or EXR (every channel), atomically");
  m.def("devices", &devices, "The OpenCL devices, as `blobcast devices` lists them.");
  m.def("render_particles", &render_particles, py::arg("points"), py::arg("radius"), py::kw_only(),
        py::arg("mode") = "sph", py::arg("threshold") = 0.6, py::arg("kernel") = "cubic",
        py::arg("strengths") = py::none(), py::arg("camera") = py::none(), py::arg("width") = 512,
        py::arg("height") = 512, py::arg("method") = "newton+interval", py::arg("samples") = 1, py::arg("device") = py::none(),
        "Render an (N, 3) array of particle centres, each a node of `radius`, as `blobcast render --particles`.");
  m.def("render_scene", &render_scene, py::arg("scene"), py::kw_only(), py::arg("device") = py::none(),
        "Render a scene: a path to a scene file, or a dict in the scene format.");
}
