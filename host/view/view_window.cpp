#include "view/view_window.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <thread>

#if defined(__SANITIZE_ADDRESS__)
#include <dlfcn.h>
#include <link.h>
#endif

#include "app/render_job.h"
#include "core/shared_types_host.h"
#include "render/frame_setup.h"
#include "render/renderer.h"
#include "scene/scene_writer.h"
#include "view/display_path.h"
#include "io/bitmap_font.h"
#include "view/screenshot.h"

namespace bc {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

constexpr double kWaitLimitSeconds = 60;
constexpr double kMessageSeconds = 6;   // how long a reload error or save note stays on screen
constexpr size_t kFpsWindow = 30;       // frames in the overlay's running mean

const char* kNoDisplayHint =
    "; without a desktop, run it under a virtual X server: xvfb-run -a blobcast view ... "
    "(packages xvfb, xauth and Mesa's llvmpipe, libgl1-mesa-dri; scripts/install-deps.sh)";

#if defined(__SANITIZE_ADDRESS__)
// Mesa unloads its DRI driver (e.g. swrast_dri.so) when the display closes; the driver's
// globals go with it, and LeakSanitizer then reports what they still pointed to as leaks
// (with unsymbolisable frames, so no suppression can name them). The sanitizer build pins the
// loaded driver until exit (RTLD_NODELETE) so those allocations stay reachable; blobcast's
// own allocations are checked as before.
void pin_gl_drivers()
{
  dl_iterate_phdr(
      [](dl_phdr_info* info, size_t, void*) {
        std::string name = info->dlpi_name ? info->dlpi_name : "";
        if (name.size() > 7 && name.compare(name.size() - 7, 7, "_dri.so") == 0)
          dlopen(name.c_str(), RTLD_NOW | RTLD_NOLOAD | RTLD_NODELETE);  // a reference never released
        return 0;
      },
      nullptr);
}
#else
void pin_gl_drivers() {}
#endif

std::string& glfw_last_error()
{
  static std::string message;
  return message;
}

// glfwInit / glfwTerminate, with GLFW's errors kept for the messages.
class GlfwSession {
 public:
  GlfwSession()
  {
    const char* display = std::getenv("DISPLAY");
    const char* wayland = std::getenv("WAYLAND_DISPLAY");
    if ((!display || !*display) && (!wayland || !*wayland))
      fail("view: no display: $DISPLAY is not set", kNoDisplayHint);
    glfwSetErrorCallback([](int code, const char* text) {
      glfw_last_error() = std::string(text ? text : "") + " (GLFW error " + std::to_string(code) + ")";
    });
    if (!glfwInit()) fail("view: GLFW cannot start: ", glfw_last_error(), kNoDisplayHint);
  }
  ~GlfwSession() { glfwTerminate(); }
  GlfwSession(const GlfwSession&) = delete;
  GlfwSession& operator=(const GlfwSession&) = delete;
};

class Window {
 public:
  Window(int width, int height, const std::string& title)
  {
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 2);  // fixed-function drawing: any context from 2.1
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 1);
    glfwWindowHint(GLFW_RESIZABLE, GLFW_TRUE);
    glfwWindowHint(GLFW_SRGB_CAPABLE, GLFW_FALSE);  // the texture already holds sRGB bytes
    window_ = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
    if (!window_) fail("view: no OpenGL context: ", glfw_last_error(), kNoDisplayHint);
    glfwMakeContextCurrent(window_);
    glfwSwapInterval(0);  // frame times are the renderer's, not the display's refresh
    pin_gl_drivers();
  }
  ~Window() { glfwDestroyWindow(window_); }
  Window(const Window&) = delete;
  Window& operator=(const Window&) = delete;
  GLFWwindow* get() const { return window_; }

 private:
  GLFWwindow* window_ = nullptr;
};


std::string key_name_of(int key)
{
  if (key >= GLFW_KEY_A && key <= GLFW_KEY_Z) return std::string(1, static_cast<char>('A' + (key - GLFW_KEY_A)));
  if (key >= GLFW_KEY_0 && key <= GLFW_KEY_9) return std::string(1, static_cast<char>('0' + (key - GLFW_KEY_0)));
  switch (key) {
    case GLFW_KEY_MINUS:
    case GLFW_KEY_KP_SUBTRACT: return "minus";
    case GLFW_KEY_EQUAL:
    case GLFW_KEY_KP_ADD: return "equal";
    case GLFW_KEY_ESCAPE: return "escape";
    case GLFW_KEY_BACKSPACE: return "backspace";
    case GLFW_KEY_HOME: return "home";
    case GLFW_KEY_SPACE: return "space";
    default: return "";
  }
}

ViewController* controller_of(GLFWwindow* win) { return static_cast<ViewController*>(glfwGetWindowUserPointer(win)); }

// GLFW's callbacks feed the controller's handlers, as the scripted events do.
void install_input_callbacks(GLFWwindow* w, ViewController* controller)
{
  glfwSetWindowUserPointer(w, controller);
  glfwSetMouseButtonCallback(w, [](GLFWwindow* win, int button, int action, int) {
    MouseButton b = button == GLFW_MOUSE_BUTTON_LEFT    ? MouseButton::Left
                    : button == GLFW_MOUSE_BUTTON_RIGHT ? MouseButton::Right
                                                        : MouseButton::Middle;
    double x = 0, y = 0;
    glfwGetCursorPos(win, &x, &y);
    controller_of(win)->mouse_button(b, action == GLFW_PRESS, x, y);
  });
  glfwSetCursorPosCallback(w, [](GLFWwindow* win, double x, double y) { controller_of(win)->cursor_moved(x, y); });
  glfwSetScrollCallback(w, [](GLFWwindow* win, double, double dy) { controller_of(win)->scroll(dy); });
  glfwSetKeyCallback(w, [](GLFWwindow* win, int key, int, int action, int mods) {
    if (action == GLFW_RELEASE) return;
    std::string name = key_name_of(key);
    if (!name.empty()) controller_of(win)->key({name, (mods & GLFW_MOD_SHIFT) != 0});
  });
}

// The window's pixels as 8-bit RGBA rows, row 0 the top (GL reads bottom-up).
std::vector<unsigned char> read_framebuffer(int width, int height)
{
  std::vector<unsigned char> gl(static_cast<size_t>(width) * height * 4), out(gl.size());
  glReadBuffer(GL_BACK);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, gl.data());
  size_t row = static_cast<size_t>(width) * 4;
  for (int j = 0; j < height; ++j)
    std::copy_n(gl.data() + (height - 1 - j) * row, row, out.data() + static_cast<size_t>(j) * row);
  for (size_t k = 3; k < out.size(); k += 4) out[k] = 255;  // a window without alpha bits reads 1 anyway
  return out;
}

void draw_frame_texture(const FrameTexture* texture, int width, int height)
{
  glViewport(0, 0, width, height);
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  glOrtho(0, width, height, 0, -1, 1);  // window pixels, y down
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();
  glDisable(GL_BLEND);
  glDisable(GL_DEPTH_TEST);
  glClearColor(0, 0, 0, 1);
  glClear(GL_COLOR_BUFFER_BIT);
  if (!texture || !texture->width()) return;
  glEnable(GL_TEXTURE_2D);
  glBindTexture(GL_TEXTURE_2D, texture->texture());
  glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_REPLACE);
  // Texel row 0 (the image's top) at the window's top; at scale 1 texel centres fall on
  // pixel centres, so the window shows the frame's bytes unchanged.
  glBegin(GL_QUADS);
  glTexCoord2f(0, 0);
  glVertex2f(0, 0);
  glTexCoord2f(1, 0);
  glVertex2f(static_cast<float>(width), 0);
  glTexCoord2f(1, 1);
  glVertex2f(static_cast<float>(width), static_cast<float>(height));
  glTexCoord2f(0, 1);
  glVertex2f(0, static_cast<float>(height));
  glEnd();
  glDisable(GL_TEXTURE_2D);
}

struct OverlayLine {
  std::string text;
  float r = 1, g = 1, b = 1;
};

void draw_overlay(const std::vector<OverlayLine>& lines, int width)
{
  auto widest = [&](int scale) {
    int w = 0;
    for (const OverlayLine& l : lines) w = std::max(w, text_width(l.text, scale));
    return w;
  };
  int scale = widest(2) + 12 <= width ? 2 : 1;  // double size where it fits
  int pad = 3 * scale, w = widest(scale);
  int h = static_cast<int>(lines.size()) * kLineAdvance * scale;
  glEnable(GL_BLEND);
  glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
  glColor4f(0, 0, 0, 0.6f);
  glRecti(0, 0, w + 2 * pad, h + 2 * pad);
  glDisable(GL_BLEND);
  int y = pad;
  for (const OverlayLine& l : lines) {
    glColor4f(l.r, l.g, l.b, 1);
    for (const PixelRect& r : layout_text(l.text, pad, y, scale)) glRecti(r.x, r.y, r.x + r.width, r.y + r.height);
    y += kLineAdvance * scale;
  }
  glColor4f(1, 1, 1, 1);
}

std::string format(const char* fmt, double a, double b = 0, double c = 0)
{
  char buf[160];
  std::snprintf(buf, sizeof buf, fmt, a, b, c);
  return buf;
}

bool certified(int method) { return method == BC_METHOD_NEWTON_INTERVAL || method == BC_METHOD_INTERVAL; }

}  // namespace

int run_view(const ViewOptions& opt)
{
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // scripts and tests follow the log while it runs
  Scene scene = opt.load();
  int win_w = opt.width.value_or(scene.camera.width), win_h = opt.height.value_or(scene.camera.height);
  if (win_w < 1 || win_h < 1 || win_w > kMaxImageSide || win_h > kMaxImageSide)
    fail("view: window size ", win_w, "x", win_h, " is outside 1..", kMaxImageSide);

  GlfwSession glfw;
  Window window(win_w, win_h, "blobcast view - " + opt.name);
  DisplayRequest request = opt.display == "pixel-buffer" ? DisplayRequest::PixelBuffer
                           : opt.display == "gl-interop"   ? DisplayRequest::GlInterop
                                                           : DisplayRequest::Auto;
  DisplayRuntime display = create_display_runtime(opt.device, window.get(), request);
  ClRuntime& runtime = *display.runtime;
  std::printf("view: device: %s\n", runtime.description().c_str());
  std::printf("view: OpenGL: %s | %s\n", reinterpret_cast<const char*>(glGetString(GL_RENDERER)),
              reinterpret_cast<const char*>(glGetString(GL_VERSION)));
  std::printf("display: %s\n", display_path_text(display).c_str());
  std::unique_ptr<FrameTexture> texture = make_frame_texture(display.path, runtime);
  RenderSession session(runtime);  // the job's steps and kernels on the window's runtime
  DeviceRenderer& renderer = session.renderer();

  std::unique_ptr<ViewSimulation> sim;
  if (opt.make_simulation) sim = opt.make_simulation(runtime);
  auto resolve = [&](Scene s) { return resolve_job_scene(std::move(s), &session); };
  scene = resolve(scene);

  QualitySettings quality;
  quality.method = scene.render.method;
  quality.newton_tolerance = scene.render.newton_tolerance;
  ViewController controller(scene.camera, quality);
  controller.enable_k_largest(scene.render.k_largest, kMaxKLargest);
  controller.set_overlay_visible(opt.overlay);
  install_input_callbacks(window.get(), &controller);
  std::printf("view: %s: %zu nodes, window %dx%d; settings: %s\n", opt.name.c_str(),
              sim ? static_cast<size_t>(sim->nodes().count) : scene.nodes.size(), win_w, win_h,
              describe_settings(controller.quality()).c_str());

  std::vector<ScriptedEvent> events = opt.events;
  std::stable_sort(events.begin(), events.end(),
                   [](const ScriptedEvent& a, const ScriptedEvent& b) { return a.frame < b.frame; });
  size_t next_event = 0;

  std::string message;  // the last error or note, on screen for a while
  bool message_is_error = false;
  Clock::time_point message_time;
  auto note = [&](const std::string& text, bool error) {
    // A failure that repeats every frame (a simulation that keeps failing) is logged once.
    if (!(error && message_is_error && text == message)) std::fprintf(error ? stderr : stdout, "view: %s\n", text.c_str());
    message = text;
    message_is_error = error;
    message_time = Clock::now();
  };

  bool sim_paused = false, sim_step_once = false;
  bool save_pending = false, render_failed = false, have_frame = false;
  FramePlan last_plan;
  size_t node_count = scene.nodes.size();
  RenderStats last_stats;
  std::deque<double> recent_frame_seconds;
  double first_frame_seconds = 0, later_frames_seconds = 0, later_render_seconds = 0;
  int frames_rendered = 0, frame_index = 0, failed_renders = 0, last_fb_w = 0, last_fb_h = 0;
  auto loop_start = Clock::now(), last_title = loop_start - std::chrono::seconds(1);

  while (!glfwWindowShouldClose(window.get())) {
    bool sim_running = sim && (!sim_paused || sim_step_once);
    bool idle = !opt.frames && !opt.continuous && !sim_running && have_frame && !controller.dirty() &&
                !last_plan.preview && !save_pending;
    if (idle) glfwWaitEventsTimeout(0.25);
    else glfwPollEvents();

    // Scripted events of this frame, through the same handlers as the mouse and keys.
    for (; next_event < events.size() && events[next_event].frame <= frame_index; ++next_event) {
      const ScriptedEvent& e = events[next_event];
      if (e.kind == ScriptedEvent::Kind::Wait) {
        std::printf("view: frame %d: waiting for %s\n", frame_index, e.path.c_str());
        auto t0 = Clock::now();
        while (!std::filesystem::exists(e.path)) {
          if (seconds_since(t0) > kWaitLimitSeconds)
            fail("--events: event ", e.line, ": waited ", kWaitLimitSeconds, " s for ", e.path, "; it never appeared");
          glfwPollEvents();
          std::this_thread::sleep_for(std::chrono::milliseconds(10));
        }
        continue;
      }
      apply_event(e, controller);
    }
    // A frame's time: from here (input taken, scripted waits over) to the swap, for the
    // frames that render.
    auto frame_start = Clock::now();
    bool rendered = false;

    ViewRequests req = controller.take_requests();
    if (std::string change = controller.take_settings_change(); !change.empty()) note(change, false);
    if (req.quit) glfwSetWindowShouldClose(window.get(), GLFW_TRUE);
    if (req.reload) {
      try {
        Scene next = resolve(opt.load());
        runtime.forget_programs();
        scene = next;
        render_failed = false;
        controller.mark_dirty();
        note("reloaded " + opt.name + " (" + std::to_string(scene.nodes.size()) + " nodes) and the kernels", false);
      } catch (const std::exception& e) {
        note(std::string("reload failed, keeping the previous scene: ") + e.what(), true);
      }
    }
    if (req.save) save_pending = true;
    if (sim) {
      if (req.sim_pause) {
        sim_paused = !sim_paused;
        note(sim_paused ? "simulation paused" : "simulation running", false);
      }
      if (req.sim_step) sim_step_once = true;
      if (req.sim_reset) {
        sim->reset();
        controller.mark_dirty();
        note("simulation reset", false);
      }
    }

    // Frames are rendered at the framebuffer's size; the mouse moves in window coordinates
    // (they differ on high-density screens), which set the pan's scale.
    int fb_w = 0, fb_h = 0, cur_w = 0, cur_h = 0;
    glfwGetFramebufferSize(window.get(), &fb_w, &fb_h);
    glfwGetWindowSize(window.get(), &cur_w, &cur_h);
    if (fb_w != last_fb_w || fb_h != last_fb_h) controller.mark_dirty();
    last_fb_w = fb_w;
    last_fb_h = fb_h;
    controller.set_viewport(cur_w, cur_h);

    bool advance_sim = sim && (!sim_paused || sim_step_once);
    // After a failure, only a change (or the simulation moving on) renders again: the same
    // frame would fail the same way.
    bool want_render = (!render_failed || advance_sim) && (opt.frames || opt.continuous || advance_sim || !have_frame ||
                                                           controller.dirty() || last_plan.preview || save_pending);
    if (fb_w > 0 && fb_h > 0 && (want_render || (render_failed && controller.dirty()))) {
      auto t_render = Clock::now();
      rendered = true;
      try {
        if (advance_sim) {
          sim->step();
          sim_step_once = false;
        }
        FramePlan plan = plan_frame(controller.quality(), controller.moving(), fb_w, fb_h);
        Scene frame_scene = planned_scene(scene, controller.camera().camera(), controller.quality(), plan);
        FrameSetup frame;
        if (sim) {
          frame_scene.nodes.clear();
          frame = prepare_frame(frame_scene, sim->nodes());
        } else {
          frame = prepare_frame(frame_scene, opt.binning);
        }
        node_count = frame.node_count();
        last_stats = texture->render(renderer, frame);
        last_plan = plan;
        have_frame = true;
        render_failed = false;
      } catch (const std::exception& e) {
        if (display.path == DisplayPath::GlInterop && !have_frame) {
          // The shared context exists but the device cannot write the GL texture: the
          // pixel buffer works on any context. The next frame retries on it.
          display.path = DisplayPath::PixelBuffer;
          display.reason = std::string("gl-interop failed on the first frame: ") + e.what();
          texture = make_frame_texture(display.path, runtime);
          std::printf("display: %s\n", display_path_text(display).c_str());
          controller.mark_dirty();
        } else {
          render_failed = true;  // until something changes: the same frame would fail again
          ++failed_renders;
          note(std::string("render failed: ") + e.what(), true);
        }
      }
      controller.frame_rendered();
      double render_s = seconds_since(t_render);
      if (frames_rendered > 0) later_render_seconds += render_s;
      if (opt.frames && !render_failed)
        std::printf("view: frame %d: %s %dx%d %s, render %.1f ms%s\n", frame_index,
                    last_plan.preview ? "preview" : "final", last_plan.width, last_plan.height,
                    method_name(last_plan.method), render_s * 1e3, sim ? ("; " + sim->status()).c_str() : "");
    }

    draw_frame_texture(have_frame ? texture.get() : nullptr, fb_w, fb_h);
    bool final_frame = have_frame && !last_plan.preview;
    if (controller.overlay_visible()) {
      double mean = 0;
      for (double s : recent_frame_seconds) mean += s;
      mean = recent_frame_seconds.empty() ? 0 : mean / recent_frame_seconds.size();
      std::vector<OverlayLine> lines;
      std::string quality_line = last_plan.preview ? "PREVIEW (moving) " : "FINAL ";
      quality_line += std::to_string(last_plan.width) + "x" + std::to_string(last_plan.height) + " " +
                      method_name(last_plan.method) + (certified(last_plan.method) ? " certified" : "");
      lines.push_back({quality_line, last_plan.preview ? 1.0f : 0.6f, 1.0f, last_plan.preview ? 0.4f : 0.6f});
      lines.push_back({format("frame %.1f ms  %.1f fps", mean * 1e3, mean > 0 ? 1 / mean : 0)});
      lines.push_back({"dial: " + describe_settings(controller.quality())});
      lines.push_back({std::to_string(node_count) + " nodes  " + std::to_string(last_stats.tile_entries) +
                       " tile entries  display " +
                       (display.path == DisplayPath::GlInterop ? "gl-interop" : "pixel-buffer")});
      if (sim) lines.push_back({sim->status() + (sim_paused ? " (paused)" : "")});
      lines.push_back({"M method  -/= scale  T/shift+T tolerance  K/shift+K k  F progressive"});
      lines.push_back({"drag: left orbit, right pan; wheel zoom  R reload  S save  H hide  Q quit"});
      if (sim) lines.push_back({"P pause  N step  backspace reset"});
      if (!message.empty() && seconds_since(message_time) < kMessageSeconds)
        lines.push_back({message, 1.0f, message_is_error ? 0.35f : 1.0f, message_is_error ? 0.35f : 0.5f});
      draw_overlay(lines, fb_w);
    }

    if (save_pending && final_frame) {
      save_pending = false;
      try {
        std::string base = next_capture_base(opt.save_dir);
        write_rgba8_png(base + ".png", fb_w, fb_h, read_framebuffer(fb_w, fb_h));
        Scene saved = planned_scene(scene, controller.camera().camera(), controller.quality(), last_plan);
        if (sim) saved.nodes = sim->host_nodes();
        write_scene(saved, base + ".json");
        note("saved " + base + ".png and " + base + ".json", false);
      } catch (const std::exception& e) {
        note(std::string("save failed: ") + e.what(), true);
      }
    }
    bool last = opt.frames && frame_index + 1 >= opt.frames && !save_pending;
    if (last && !opt.screenshot.empty()) {
      write_rgba8_png(opt.screenshot, fb_w, fb_h, read_framebuffer(fb_w, fb_h));
      std::printf("view: wrote %s (%dx%d, the framebuffer of frame %d)\n", opt.screenshot.c_str(), fb_w, fb_h,
                  frame_index);
    }
    glfwSwapBuffers(window.get());

    double frame_s = seconds_since(frame_start);
    if (rendered) {
      ++frames_rendered;
      if (frames_rendered == 1) first_frame_seconds = frame_s;
      else later_frames_seconds += frame_s;
      recent_frame_seconds.push_back(frame_s);
      if (recent_frame_seconds.size() > kFpsWindow) recent_frame_seconds.pop_front();
    }
    if (seconds_since(last_title) > 0.25) {
      last_title = Clock::now();
      double mean = 0;
      for (double s : recent_frame_seconds) mean += s;
      mean = recent_frame_seconds.empty() ? 0 : mean / recent_frame_seconds.size();
      std::string title = "blobcast view - " + opt.name + " - " + format("%.1f fps", mean > 0 ? 1 / mean : 0) + " - " +
                          (last_plan.preview ? "preview " : "final ") + method_name(last_plan.method);
      glfwSetWindowTitle(window.get(), title.c_str());
    }
    ++frame_index;
    if (last) break;
  }

  double loop_s = seconds_since(loop_start);
  int later = frames_rendered - 1;
  std::printf("view: %d frames in %.2f s (display %s): first %.1f ms (kernel build or cache load included)",
              frames_rendered, loop_s, display.path == DisplayPath::GlInterop ? "gl-interop" : "pixel-buffer",
              first_frame_seconds * 1e3);
  if (later > 0)
    std::printf(", then mean frame %.2f ms, %.2f fps (of which render %.2f ms: binning, kernels, upload)",
                later_frames_seconds / later * 1e3, later_frames_seconds > 0 ? later / later_frames_seconds : 0.0,
                later_render_seconds / later * 1e3);
  std::printf("\n");
  // Headless runs are scripts and tests: a frame that failed must not pass for a good one.
  if (opt.frames && (failed_renders || !have_frame)) {
    std::fprintf(stderr, "view: error: %d of %d frames failed to render%s (the messages above)\n", failed_renders,
                 frames_rendered, have_frame ? "" : ", none was shown");
    return 1;
  }
  return 0;
}

}  // namespace bc
