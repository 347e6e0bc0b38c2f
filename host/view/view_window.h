#pragma once
// The `blobcast view` window: GLFW, the frame loop, the overlay, screenshots. docs/viewer.md.
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cl/cl_runtime.h"
#include "render/frame_setup.h"
#include "scene/scene.h"
#include "view/event_script.h"

namespace bc {

// A simulation whose nodes the window renders each frame (--sim): it runs on the renderer's
// OpenCL context.
class ViewSimulation {
 public:
  virtual ~ViewSimulation() = default;
  virtual void step() = 0;
  virtual void reset() = 0;
  // The current nodes, on the device (the renderer bins them there).
  virtual DeviceNodes nodes() = 0;
  // The same read back, for a saved scene.
  virtual std::vector<SceneNode> host_nodes() = 0;
  // "tank: 1234 particles, t = 0.52 s" for the overlay.
  virtual std::string status() = 0;
};

struct ViewOptions {
  std::string name;                 // the input, for the title and the log
  std::function<Scene()> load;      // reads the scene; again on R (throws on a bad file)
  // --sim: makes the simulation on the renderer's runtime; its nodes replace the scene's.
  std::function<std::unique_ptr<ViewSimulation>(ClRuntime&)> make_simulation;
  std::string device;
  std::optional<int> width, height;  // the window; default the scene camera's size
  int frames = 0;                    // > 0: render this many frames, then exit
  std::string screenshot;            // with frames: the last frame's framebuffer, PNG
  std::vector<ScriptedEvent> events;
  std::string save_dir = ".";
  bool overlay = true;
  Binning binning = Binning::Device;  // as render's default (the same lists either way)
  std::string display = "auto";  // auto | pixel-buffer | gl-interop (display_path.h)
  bool continuous = false;  // render every frame, also when nothing changed (timing)
};

// Opens the window and runs until it closes (or `frames` frames); returns the exit code.
// Fails with a hint when there is no display or no OpenGL context.
int run_view(const ViewOptions& options);

}  // namespace bc
