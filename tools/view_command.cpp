#include "view_command.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>

#include "app/command_line.h"
#include "app/render_job.h"
#include "core/error.h"
#include "render/frame_setup.h"
#include "scene/scene.h"
#include "view/event_script.h"
#include "view/view_simulations.h"
#include "view/view_window.h"

namespace bc {
namespace {

const char* kViewUsage =
    "usage: blobcast view SCENE.json | PARTICLES | --sim tank|blend [options]   a window (docs/viewer.md)\n"
    "  SCENE.json              a scene file; any other extension (.vtk .vtu .vtp .bgeo .ply .xyz .csv\n"
    "                          .npy) is read as particles, as render --particles (with --radius R,\n"
    "                          --strength S)\n"
    "  --width N, --height N   window size (default: the scene camera's width and height)\n"
    "  --method M              the dial's starting method: newton | newton+interval | interval\n"
    "  --newton-tolerance X    the dial's starting Newton tolerance\n"
    "  --device NAME|INDEX     OpenCL device (also $BLOBCAST_DEVICE)\n"
    "  --binning B             device (default) or host: where the tile lists are built, as render\n"
    "  --display auto|pixel-buffer|gl-interop  auto: gl-interop where the device offers\n"
    "                          cl_khr_gl_sharing, else the pixel-buffer upload; pixel-buffer: always the\n"
    "                          upload; gl-interop: try the shared context even where the extension is\n"
    "                          not listed (falls back, saying why)\n"
    "  --exit-after N          render N frames, then exit (headless runs: xvfb-run -a blobcast view ...)\n"
    "  --screenshot OUT.png    with --exit-after: save the last frame's framebuffer\n"
    "  --events FILE|TEXT      scripted input, lines like 'frame 3 drag left 100 100 160 100',\n"
    "                          'frame 5 key M', 'frame 6 scroll -2', 'frame 7 wait PATH' (';' separates)\n"
    "  --save-dir DIR          where S saves view_NNNN.png and view_NNNN.json (default .)\n"
    "  --no-overlay            start with the overlay hidden (H toggles it)\n"
    "  --continuous            render every frame, also when nothing changes (timing)\n"
    "  --sim tank|blend        show a simulation instead of a file (docs/simulation.md): the SPH tank\n"
    "                          (--preset small | 10k) or the three-node blend; P pause, N one step,\n"
    "                          Backspace or Home reset\n"
    "mouse: left drag orbits, right or middle drag pans, the wheel zooms.\n"
    "keys: M / shift+M method, - / = resolution scale, T / shift+T Newton tolerance x10 / /10,\n"
    "      K / shift+K render.k_largest, F preview while moving on/off, H overlay, R reload the scene\n"
    "      and kernels, S save a screenshot and the camera as a scene, Q or Esc quit.\n";

bool is_scene_file(const std::string& path)
{
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".json";
}

}  // namespace

int run_view_command(const std::vector<std::string>& args)
{
  ViewOptions opt;
  std::string input, particles_path;
  std::optional<double> radius, strength, newton_tolerance;
  std::optional<int> method;
  std::string events_arg, sim_name, preset;
  OptionTable t("view", kViewUsage);
  t.integer("--width", opt.width, 1, kMaxImageSide)
      .integer("--height", opt.height, 1, kMaxImageSide)
      .value("--method", [&](const std::string& v) { method = as_usage([&] { return parse_method_name(v, "--method"); }); })
      .value("--newton-tolerance", [&](const std::string& v) {
        newton_tolerance = parse_number("--newton-tolerance", v);
        if (!(*newton_tolerance > 0) || *newton_tolerance > 1) usage_fail("view: --newton-tolerance must be in (0, 1]");
      })
      .value("--binning", [&](const std::string& v) { opt.binning = as_usage([&] { return parse_binning_name(v, "--binning"); }); })
      .text("--device", opt.device)
      .value("--display", [&](const std::string& v) {
        if (v != "auto" && v != "pixel-buffer" && v != "gl-interop")
          usage_fail("view: --display: '", v, "' is not auto, pixel-buffer or gl-interop");
        opt.display = v;
      })
      .integer("--exit-after", opt.frames, 1, 1000000)
      .value("--frames", [](const std::string&) {
        usage_fail("view: --frames is render's frame range; to stop after N frames, use --exit-after N");
      })
      .text("--screenshot", opt.screenshot)
      .text("--events", events_arg)
      .text("--save-dir", opt.save_dir)
      .flag("--no-overlay", [&] { opt.overlay = false; })
      .flag("--continuous", [&] { opt.continuous = true; })
      .text("--sim", sim_name)
      .text("--preset", preset)
      .text("--particles", particles_path)
      .number("--radius", radius)
      .number("--strength", strength)
      .positional([&](const std::string& a) {
        if (!input.empty()) usage_fail("view: more than one input given ('", input, "' and '", a, "')");
        input = a;
      });
  if (!t.parse(args)) return 0;
  if (!sim_name.empty() && (!input.empty() || !particles_path.empty()))
    usage_fail("view: --sim renders the simulation's own particles: give no scene or particle file with it");
  if (sim_name.empty() && !preset.empty()) usage_fail("view: --preset needs --sim tank");
  if (!input.empty() && !particles_path.empty()) usage_fail("view: give a scene or --particles, not both");
  if (!input.empty() && !is_scene_file(input)) std::swap(input, particles_path);
  if (input.empty() && particles_path.empty() && sim_name.empty())
    usage_fail("view: no input given: give SCENE.json or a particle file (see blobcast view --help)");
  if (particles_path.empty() && (radius || strength))
    usage_fail("view: --radius and --strength are for particle files (in a scene file: nodes_file.radius and .strength)");
  if (!opt.screenshot.empty()) {
    if (!opt.frames) usage_fail("view: --screenshot needs --exit-after N (the frame to capture)");
    std::string ext = std::filesystem::path(opt.screenshot).extension().string();
    if (ext != ".png" && ext != ".PNG") usage_fail("view: --screenshot ", opt.screenshot, ": the screenshot is a .png");
  }
  if (!std::filesystem::is_directory(opt.save_dir)) fail("view: --save-dir ", opt.save_dir, ": not a folder");

  if (!events_arg.empty()) opt.events = parse_event_script(event_script_text(events_arg), "--events");
  SettingsPatch patch;
  patch.method = method;
  patch.newton_tolerance = newton_tolerance;
  if (!sim_name.empty()) {
    SimulationChoice sim = choose_simulation(sim_name, preset);
    opt.name = "--sim " + sim_name;
    opt.make_simulation = sim.make;
    Scene base = sim.scene;
    opt.load = [=]() {
      Scene s = base;
      apply_settings_patch(patch, s);
      return s;
    };
    return run_view(opt);
  }
  opt.name = particles_path.empty() ? input : particles_path;
  SceneSource source;
  if (!particles_path.empty()) {
    source.particles_path = particles_path;
    source.radius = radius;
    source.strength = strength;
  } else {
    source.scene_path = input;
  }
  opt.load = [=]() { return load_patched_scene(source, patch); };
  return run_view(opt);
}

}  // namespace bc
