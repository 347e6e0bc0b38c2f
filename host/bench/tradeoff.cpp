#include "bench/tradeoff.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "io/atomic_file.h"
#include "render/renderer.h"

namespace bc {

std::string TradeoffSetting::label() const
{
  std::ostringstream s;
  s << method_name(method);
  if (method != BC_METHOD_INTERVAL) s << " tol " << newton_tolerance << " it " << max_iterations;
  if (method != BC_METHOD_NEWTON) s << " hit " << hit_tolerance;
  s << " tile " << tile;
  if (k_largest > 0) s << " K " << k_largest << " res " << ambient_resolution;
  return s.str();
}

std::vector<TradeoffSetting> default_tradeoff_settings()
{
  std::vector<TradeoffSetting> v;
  for (int method : {BC_METHOD_NEWTON, BC_METHOD_NEWTON_INTERVAL})
    for (double tol : {1e-2, 1e-3, 1e-4, 1e-5})
      for (int it : {3, 6, 16}) v.push_back({method, tol, it, 16, 1e-5});
  for (double hit : {1e-3, 1e-4, 1e-5}) v.push_back({BC_METHOD_INTERVAL, 1e-4, 16, 16, hit});
  for (int method : {BC_METHOD_NEWTON, BC_METHOD_NEWTON_INTERVAL, BC_METHOD_INTERVAL})
    for (int tile : {8, 32}) v.push_back({method, 1e-4, 16, tile, 1e-5});
  for (const TradeoffSetting& a : ambient_tradeoff_settings()) v.push_back(a);
  return v;
}

std::vector<TradeoffSetting> ambient_tradeoff_settings()
{
  std::vector<TradeoffSetting> v;
  for (int k : {4, 8, 16, 32})
    for (int res : {16, 32, 64}) v.push_back({BC_METHOD_NEWTON_INTERVAL, 1e-4, 16, 16, 1e-5, k, res});
  return v;
}

std::vector<TradeoffSetting> ambient_sweep_settings()
{
  std::vector<TradeoffSetting> v = {{BC_METHOD_NEWTON, 1e-4, 16, 16, 1e-5}, {BC_METHOD_NEWTON_INTERVAL, 1e-4, 16, 16, 1e-5}};
  for (const TradeoffSetting& a : ambient_tradeoff_settings()) v.push_back(a);
  return v;
}

namespace {
bool is_exact_default(const TradeoffSetting& s)
{
  return s.method == BC_METHOD_NEWTON_INTERVAL && s.k_largest == 0 && s.newton_tolerance == 1e-4 &&
         s.max_iterations == 16 && s.tile == 16 && s.hit_tolerance == 1e-5;
}
}  // namespace

void print_ambient_tradeoff(const std::vector<TradeoffRow>& rows)
{
  for (const TradeoffRow& base : rows) {
    if (!is_exact_default(base.setting)) continue;
    bool header = false;
    for (const TradeoffRow& r : rows) {
      if (r.scene != base.scene || r.setting.k_largest == 0) continue;
      if (!header) {
        std::printf("bench tradeoff: %s: K largest + ambient grid vs exact newton+interval (%.2f ms, wrong %zu):\n",
                    base.scene.c_str(), base.ms_per_frame, base.error.wrong);
        header = true;
      }
      std::printf("  K %2d res %3d: %8.2f ms (grid %7.2f ms) speed-up %5.2fx  wrong %6zu (hit/miss %zu, off surface "
                  "%zu)  geom p50 %.2e p99 %.2e%s\n",
                  r.setting.k_largest, r.setting.ambient_resolution, r.ms_per_frame, r.ambient_build_ms,
                  r.speedup_vs_exact, r.error.wrong, r.error.wrong_hit_miss, r.error.off_surface,
                  r.error.geometric_p50, r.error.geometric_p99, r.ambient_used ? "" : "  (no cell over K: exact path)");
    }
  }
}

std::vector<TradeoffRow> run_tradeoff(RenderSession& session, const std::vector<Scene>& scenes,
                                      const std::vector<TradeoffSetting>& settings, int repeats, bool verbose)
{
  std::vector<TradeoffRow> rows;
  for (const Scene& base : scenes) {
    if (verbose) std::printf("bench tradeoff: %s: the independent judge (double, every node, certified)...\n", base.source.c_str());
    ReferenceHits ref = independent_reference(base);
    for (const TradeoffSetting& st : settings) {
      RenderRequest job;
      job.source.scene = base;
      job.patch.method = st.method;
      job.patch.newton_tolerance = st.newton_tolerance;
      job.patch.max_newton_iterations = st.max_iterations;
      job.patch.tile_size = st.tile;
      job.patch.hit_tolerance = st.hit_tolerance;
      job.patch.k_largest = st.k_largest;
      job.patch.ambient_resolution = st.ambient_resolution;
      job.repeat = repeats + 1;  // the fastest; the first frame, which compiles the work-group code, is never it
      RenderResult result = run_render_job(session, job, nullptr);
      const Scene& s = result.scene;
      const RenderedImage& best = result.image;
      TradeoffRow row;
      row.scene = base.source;
      row.setting = st;
      // The ambient path's binning is its grid (built per frame); the exact path's the tile lists.
      double seconds = best.stats.kernel_seconds + best.stats.binning_seconds + best.stats.ambient_build_seconds;
      row.ambient_build_ms = st.k_largest > 0 ? best.stats.ambient_build_seconds * 1e3 : 0;
      row.ambient_used = st.k_largest > 0 && best.stats.ambient_summary.find("cells over K") != std::string::npos;
      row.ms_per_frame = seconds * 1e3;
      row.mrays_per_s = best.stats.rays / seconds * 1e-6;
      row.evaluations_per_ray = best.stats.mean_evaluations;
      row.fell_back = best.stats.fell_back;
      row.error = compare_to_reference(s, best, ref);
      if (verbose)
        std::printf("  %-55s %8.2f ms %7.2f Mrays/s %6.2f evals/ray  wrong %6zu  geom p99 %.2e\n", st.label().c_str(),
                    row.ms_per_frame, row.mrays_per_s, row.evaluations_per_ray, row.error.wrong,
                    row.error.geometric_p99);
      rows.push_back(row);
    }
  }
  for (const TradeoffRow& base : rows)
    if (is_exact_default(base.setting))
      for (TradeoffRow& r : rows)
        if (r.scene == base.scene && r.ms_per_frame > 0) r.speedup_vs_exact = base.ms_per_frame / r.ms_per_frame;
  return rows;
}

void write_tradeoff_csv(const std::string& path, const std::vector<TradeoffRow>& rows)
{
  std::ostringstream out;
  out << "scene,method,newton_tolerance,max_iterations,tile,hit_tolerance,ms_per_frame,mrays_per_s,"
         "evaluations_per_ray,fell_back,unresolved,wrong_pixels,wrong_hit_miss,later_layer,off_surface,ambiguous,"
         "geometric_p50,geometric_p99,geometric_max,normal_p50_deg,normal_p99_deg,normal_max_deg,k_largest,"
         "ambient_resolution,ambient_used,ambient_build_ms,speedup_vs_exact\n";
  for (const TradeoffRow& r : rows) {
    const ErrorReport& e = r.error;
    out << '"' << r.scene << "\"," << method_name(r.setting.method) << ',' << r.setting.newton_tolerance << ','
        << r.setting.max_iterations << ',' << r.setting.tile << ',' << r.setting.hit_tolerance << ','
        << r.ms_per_frame << ',' << r.mrays_per_s << ',' << r.evaluations_per_ray << ',' << r.fell_back << ','
        << e.unresolved << ',' << e.wrong << ',' << e.wrong_hit_miss << ',' << e.later_layer << ',' << e.off_surface
        << ',' << e.ambiguous << ',' << e.geometric_p50 << ',' << e.geometric_p99 << ',' << e.geometric_max << ','
        << e.normal_p50_deg << ',' << e.normal_p99_deg << ',' << e.normal_max_deg << ',' << r.setting.k_largest << ','
        << r.setting.ambient_resolution << ',' << r.ambient_used << ',' << r.ambient_build_ms << ','
        << r.speedup_vs_exact << '\n';
  }
  write_file_atomically(path, out.str());
}

std::vector<ParetoPoint> pareto_points(const std::vector<TradeoffRow>& rows)
{
  std::map<std::string, ParetoPoint> by_setting;
  for (const TradeoffRow& r : rows) {
    ParetoPoint& p = by_setting[r.setting.label()];
    p.setting = r.setting;
    p.ms += r.ms_per_frame;
    p.wrong += static_cast<double>(r.error.wrong);
    p.geometric_p99 = std::max(p.geometric_p99, r.error.geometric_p99);
  }
  std::vector<ParetoPoint> v;
  for (auto& [label, p] : by_setting) v.push_back(p);
  for (ParetoPoint& p : v) {
    p.on_front = true;
    for (const ParetoPoint& q : v) {
      bool no_worse = q.ms <= p.ms && q.wrong <= p.wrong && q.geometric_p99 <= p.geometric_p99;
      bool better = q.ms < p.ms || q.wrong < p.wrong || q.geometric_p99 < p.geometric_p99;
      if (no_worse && better) p.on_front = false;
    }
  }
  std::sort(v.begin(), v.end(), [](const ParetoPoint& a, const ParetoPoint& b) { return a.ms < b.ms; });
  return v;
}

void write_pareto_plot(const std::string& path, const std::vector<ParetoPoint>& points, const std::string& title)
{
  namespace IBA = OIIO::ImageBufAlgo;
  const int W = 900, H = 600, left = 90, right = 30, top = 50, bottom = 70;
  OIIO::ImageBuf img(OIIO::ImageSpec(W, H, 3, OIIO::TypeDesc::FLOAT));
  const float white[3] = {1, 1, 1}, black[3] = {0, 0, 0}, grey[3] = {0.8f, 0.8f, 0.8f}, front[3] = {0.1f, 0.1f, 0.1f};
  const float colours[3][3] = {{0.85f, 0.33f, 0.1f}, {0.0f, 0.45f, 0.74f}, {0.47f, 0.67f, 0.19f}};
  IBA::fill(img, white);
  const char* font = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
  bool text = std::filesystem::exists(font);
  auto label = [&](int x, int y, const std::string& s, int size, const float* c) {
    if (text) IBA::render_text(img, x, y, s, size, font, c);
  };
  double max_ms = 0, max_wrong = 1;
  for (const ParetoPoint& p : points) {
    max_ms = std::max(max_ms, p.ms);
    max_wrong = std::max(max_wrong, p.wrong);
  }
  max_ms *= 1.08;
  // y: log10(1 + wrong pixels), so zero sits on the axis.
  double ymax = std::ceil(std::log10(1 + max_wrong));
  if (ymax < 1) ymax = 1;
  auto px = [&](double ms) { return left + static_cast<int>((W - left - right) * ms / max_ms); };
  auto py = [&](double wrong) { return H - bottom - static_cast<int>((H - top - bottom) * std::log10(1 + wrong) / ymax); };
  for (int d = 0; d <= static_cast<int>(ymax); ++d) {
    int y = py(std::pow(10.0, d) - 1);
    IBA::render_line(img, left, y, W - right, y, grey);
    label(10, y + 5, d == 0 ? "0" : "1e" + std::to_string(d), 14, black);
  }
  for (int k = 0; k <= 5; ++k) {
    double ms = max_ms * k / 5;
    IBA::render_line(img, px(ms), top, px(ms), H - bottom, grey);
    char buf[32];
    std::snprintf(buf, sizeof buf, max_ms < 20 ? "%.1f" : "%.0f", ms);
    label(px(ms) - 10, H - bottom + 20, buf, 14, black);
  }
  IBA::render_box(img, left, top, W - right, H - bottom, black);
  label(W / 2 - 150, H - 20, "time per frame, ms (summed over scenes)", 16, black);
  label(10, 30, "wrong pixels (log scale), " + title, 16, black);
  // the front
  const ParetoPoint* prev = nullptr;
  for (const ParetoPoint& p : points) {
    if (!p.on_front) continue;
    if (prev) IBA::render_line(img, px(prev->ms), py(prev->wrong), px(p.ms), py(p.wrong), front);
    prev = &p;
  }
  for (const ParetoPoint& p : points) {
    const float* c = colours[p.setting.method];
    int x = px(p.ms), y = py(p.wrong), r = p.on_front ? 6 : 4;
    IBA::fill(img, c, OIIO::ROI(x - r, x + r + 1, y - r, y + r + 1));
    if (p.on_front) IBA::render_box(img, x - r - 2, y - r - 2, x + r + 2, y + r + 2, front);
  }
  for (int m = 0; m < 3; ++m) {
    int y = top + 20 + 22 * m;
    IBA::fill(img, colours[m], OIIO::ROI(W - 230, W - 218, y - 10, y + 2));
    label(W - 210, y, method_name(m), 15, black);
  }
  label(W - 230, top + 20 + 66, "boxed: Pareto front", 13, black);
  std::filesystem::path p(path);
  std::filesystem::path tmp = p.parent_path() / ("." + p.stem().string() + ".tmp" + p.extension().string());
  if (!img.write(tmp.string())) fail(path, ": cannot write the plot: ", img.geterror());
  std::filesystem::rename(tmp, p);
}

}  // namespace bc
