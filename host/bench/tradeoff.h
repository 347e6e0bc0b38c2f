#pragma once
// The speed-accuracy sweep behind `blobcast bench tradeoff`: each setting of the knobs users
// trade is timed on the device and judged against the certified double reference.
#include <string>
#include <vector>

#include "app/render_job.h"
#include "judge/reference_compare.h"
#include "scene/scene.h"

namespace bc {

struct TradeoffSetting {
  int method;
  double newton_tolerance;
  int max_iterations;
  int tile;
  double hit_tolerance;
  int k_largest = 0;            // > 0: the ambient grid (render.k_largest)
  int ambient_resolution = 64;  // render.ambient_resolution
  std::string label() const;
};

struct TradeoffRow {
  std::string scene;
  TradeoffSetting setting;
  double ms_per_frame = 0;
  double mrays_per_s = 0;
  double evaluations_per_ray = 0;
  size_t fell_back = 0;
  ErrorReport error;
  double ambient_build_ms = 0;    // k_largest > 0: the grid's build (included in ms_per_frame)
  bool ambient_used = false;      // false: no cell over K, the exact path ran
  double speedup_vs_exact = 0;    // the scene's exact newton+interval default ms / this ms
};

// The default sweep: method x Newton tolerance x iteration budget, tile sizes, and the
// interval search's hit tolerance.
std::vector<TradeoffSetting> default_tradeoff_settings();

// The poster's approximation: K in {4, 8, 16, 32} x ambient resolution in {16, 32, 64}, with the
// default newton+interval settings (part of the default sweep). (128 cells cost seconds to
// build for 10^4 dense nodes on PoCL: see docs/scene-format.md.)
std::vector<TradeoffSetting> ambient_tradeoff_settings();
// Only the exact defaults (newton, newton+interval) and the ambient settings: `--ambient-sweep`.
std::vector<TradeoffSetting> ambient_sweep_settings();

// Per scene: each ambient row's time and error against the exact newton+interval default.
void print_ambient_tradeoff(const std::vector<TradeoffRow>& rows);

// Times each setting (fastest of `repeats` frames after a warm-up) on each scene: a render job
// per setting on the session, with the setting as its patch.
std::vector<TradeoffRow> run_tradeoff(RenderSession& session, const std::vector<Scene>& scenes,
                                      const std::vector<TradeoffSetting>& settings, int repeats, bool verbose);

void write_tradeoff_csv(const std::string& path, const std::vector<TradeoffRow>& rows);

// Settings not dominated in (time, wrong pixels, geometric p99), summed over scenes.
struct ParetoPoint {
  TradeoffSetting setting;
  double ms = 0;           // summed over scenes
  double wrong = 0;        // summed over scenes
  double geometric_p99 = 0;  // worst over scenes
  bool on_front = false;
};
std::vector<ParetoPoint> pareto_points(const std::vector<TradeoffRow>& rows);

// Draws time against wrong pixels, the front joined, as a PNG (OpenImageIO).
void write_pareto_plot(const std::string& path, const std::vector<ParetoPoint>& points, const std::string& title);

}  // namespace bc
