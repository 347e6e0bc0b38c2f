#include "fit/fit_residuals.h"

#include <cmath>
#include <utility>

#include "core/error.h"

#include "fit/kernel_taylor.h"

namespace bc::fit {
namespace {


// Writes d(residual row)/d(node m's parameters) into the Jacobian blocks that Ceres asked for.
void write_jacobian_row(double** jacobians, int m, int row, const std::array<double, kNodeParameters>& d)
{
  if (double* jc = jacobians[kNodeBlocks * m]) {
    jc[row * 3 + 0] = d[0];
    jc[row * 3 + 1] = d[1];
    jc[row * 3 + 2] = d[2];
  }
  if (double* jr = jacobians[kNodeBlocks * m + 1]) jr[row] = d[3];
  if (double* js = jacobians[kNodeBlocks * m + 2]) js[row] = d[4];
}

thread_local SampleField tls_field;
thread_local std::vector<double*> tls_jacobians;

}  // namespace

SampleCost::SampleCost(const ResidualContext* ctx, int residuals, SampleNodes nodes) : ctx_(ctx), nodes_(std::move(nodes))
{
  bool all = nodes_.fitted.centre && nodes_.fitted.strength;
  if (!all && nodes_.stored.size() != static_cast<size_t>(kNodeBlocks * nodes_.count))
    fail("fit: a sample's constant node blocks are missing (", nodes_.stored.size(), " for ", nodes_.count, " nodes)");
  set_num_residuals(residuals);
  std::vector<int32_t>* sizes = mutable_parameter_block_sizes();
  for (int m = 0; m < nodes_.count; ++m) {
    if (nodes_.fitted.centre) sizes->push_back(3);
    sizes->push_back(1);
    if (nodes_.fitted.strength) sizes->push_back(1);
  }
}

void SampleCost::field_at(glm::dvec3 x, double const* const* parameters, double** jacobians, SampleField& out,
                          std::vector<double*>& full_jacobians) const
{
  const FittedBlocks& f = nodes_.fitted;
  full_jacobians.clear();
  if (f.centre && f.strength) {
    evaluate_sample_field(*ctx_, x, parameters, nodes_.count, jacobians != nullptr, out);
    if (jacobians) full_jacobians.assign(jacobians, jacobians + kNodeBlocks * nodes_.count);
    return;
  }
  thread_local std::vector<const double*> full;
  full.resize(kNodeBlocks * nodes_.count);
  if (jacobians) full_jacobians.assign(kNodeBlocks * nodes_.count, nullptr);
  int k = 0;
  for (int m = 0; m < nodes_.count; ++m)
    for (int b = 0; b < kNodeBlocks; ++b) {
      bool is_parameter = b == 1 || (b == 0 ? f.centre : f.strength);
      int slot = kNodeBlocks * m + b;
      if (!is_parameter) {
        full[slot] = nodes_.stored[slot];
        continue;
      }
      full[slot] = parameters[k];
      if (jacobians) full_jacobians[slot] = jacobians[k];
      ++k;
    }
  evaluate_sample_field(*ctx_, x, full.data(), nodes_.count, jacobians != nullptr, out);
}

void evaluate_sample_field(const ResidualContext& ctx, glm::dvec3 x, double const* const* parameters, int node_count,
                           bool derivatives, SampleField& out)
{
  // Per node: K = s k(q), grad K = 2 s rho k' d (rho = 1/R^2 = e^-2u, d = x - c), and their
  // partials. Stored in out.df / out.dg first, then turned into F's partials in place.
  out.df.resize(node_count);
  out.dg.resize(node_count);
  thread_local std::vector<double> K;
  thread_local std::vector<glm::dvec3> GK;
  K.assign(node_count, 0);
  GK.assign(node_count, glm::dvec3(0));
  double s1 = 0, s2 = 0;
  glm::dvec3 h1(0), h2(0);
  for (int m = 0; m < node_count; ++m) {
    const double* c = parameters[kNodeBlocks * m];
    double u = parameters[kNodeBlocks * m + 1][0];
    double s = parameters[kNodeBlocks * m + 2][0];
    glm::dvec3 d(x.x - c[0], x.y - c[1], x.z - c[2]);
    double rho = std::exp(-2 * u);
    double q = glm::dot(d, d) * rho;
    auto& df = out.df[m];
    auto& dg = out.dg[m];
    if (q >= 1) {
      df.fill(0);
      for (auto& row : dg) row.fill(0);
      continue;
    }
    KernelDerivatives kd = kernel_derivatives(ctx.params, q);
    K[m] = s * kd.k;
    GK[m] = (2 * s * rho * kd.k1) * d;
    s1 += K[m];
    h1 += GK[m];
    s2 += K[m] * K[m];
    h2 += (2 * K[m]) * GK[m];
    if (!derivatives) continue;
    double a = -2 * s * rho * kd.k1;
    df = {a * d.x, a * d.y, a * d.z, -2 * s * kd.k1 * q, kd.k};
    double b = -4 * s * rho * rho * kd.k2;
    double du = -4 * s * rho * (kd.k1 + q * kd.k2);
    double ds = 2 * rho * kd.k1;
    for (int r = 0; r < 3; ++r) {
      for (int j = 0; j < 3; ++j) dg[r][j] = (r == j ? a : 0) + b * d[r] * d[j];
      dg[r][3] = du * d[r];
      dg[r][4] = ds * d[r];
    }
  }
  if (ctx.mode == BC_MODE_SUM) {
    out.f = s1;
    out.g = h1;
    return;
  }
  if (!(s1 > 0)) {  // ratio mode with no contribution: F = 0 and flat
    out.f = 0;
    out.g = glm::dvec3(0);
    for (int m = 0; m < node_count; ++m) {
      out.df[m].fill(0);
      for (auto& row : out.dg[m]) row.fill(0);
    }
    return;
  }
  double f = s2 / s1;
  glm::dvec3 g = (h2 - f * h1) / s1;
  out.f = f;
  out.g = g;
  if (!derivatives) return;
  // F = S2/S1, G = (H2 - F H1)/S1:
  //   dF = (2K - F) dK / S1
  //   dG = (2 dK gradK + 2K d gradK - dF H1 - F d gradK - G dK) / S1
  for (int m = 0; m < node_count; ++m) {
    auto dk = out.df[m];
    auto dgk = out.dg[m];
    for (int p = 0; p < kNodeParameters; ++p) {
      double dfp = (2 * K[m] - f) * dk[p] / s1;
      out.df[m][p] = dfp;
      for (int r = 0; r < 3; ++r)
        out.dg[m][r][p] = (2 * dk[p] * GK[m][r] + (2 * K[m] - f) * dgk[r][p] - dfp * h1[r] - g[r] * dk[p]) / s1;
    }
  }
}

namespace {

// A sample's F - T over |G|~ = sqrt(|G|^2 + g0^2), the first-order signed distance both
// residual kinds are made of, and its derivatives.
struct ScaledExcess {
  const SampleField& sf;
  double gs2, gs, e;
  ScaledExcess(const SampleField& field, const ResidualContext& c) : sf(field)
  {
    double g0 = c.gradient_floor;
    gs2 = glm::dot(sf.g, sf.g) + g0 * g0;
    gs = std::sqrt(gs2);
    e = sf.f - c.threshold;
  }
  // G . dG/dp for parameter p of node m: half the derivative of |G|^2.
  double g_dot_dg(int m, int p) const { return sf.g.x * sf.dg[m][0][p] + sf.g.y * sf.dg[m][1][p] + sf.g.z * sf.dg[m][2][p]; }
  // d(e / |G|~)/dp.
  double derivative(int m, int p, double g_dg) const { return sf.df[m][p] / gs - e * g_dg / (gs2 * gs); }
};

}  // namespace

SurfaceSampleCost::SurfaceSampleCost(const ResidualContext* ctx, glm::dvec3 point, glm::dvec3 normal, SampleNodes nodes)
    : SampleCost(ctx, 4, std::move(nodes)), point_(point), normal_(normal)
{
}

bool SurfaceSampleCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const
{
  SampleField& sf = tls_field;
  field_at(point_, parameters, jacobians, sf, tls_jacobians);
  const ResidualContext& c = *ctx_;
  const ScaledExcess x(sf, c);
  const double gs2 = x.gs2, gs = x.gs, e = x.e;
  double wd = c.distance_weight * c.inv_diagonal, wn = c.normal_weight;
  residuals[0] = wd * e / gs;
  for (int r = 0; r < 3; ++r) residuals[1 + r] = wn * (sf.g[r] / gs + normal_[r]);
  if (!jacobians) return std::isfinite(residuals[0]);
  double** jac = tls_jacobians.data();
  for (int m = 0; m < nodes_.count; ++m) {
    std::array<double, kNodeParameters> row0, row[3];
    for (int p = 0; p < kNodeParameters; ++p) {
      double g_dg = x.g_dot_dg(m, p);
      row0[p] = wd * x.derivative(m, p, g_dg);
      for (int r = 0; r < 3; ++r) row[r][p] = wn * (sf.dg[m][r][p] / gs - sf.g[r] * g_dg / (gs2 * gs));
    }
    write_jacobian_row(jac, m, 0, row0);
    for (int r = 0; r < 3; ++r) write_jacobian_row(jac, m, 1 + r, row[r]);
  }
  return std::isfinite(residuals[0]);
}

VolumeSampleCost::VolumeSampleCost(const ResidualContext* ctx, glm::dvec3 point, int side, SampleNodes nodes, double margin,
                                   double weight)
    : SampleCost(ctx, 1, std::move(nodes)), point_(point), side_(side), margin_(margin), weight_(weight)
{
}

bool VolumeSampleCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const
{
  SampleField& sf = tls_field;
  field_at(point_, parameters, jacobians, sf, tls_jacobians);
  const ResidualContext& c = *ctx_;
  const ScaledExcess x(sf, c);
  double signed_distance = side_ * x.e * c.inv_diagonal / x.gs;
  bool active = signed_distance < margin_;
  residuals[0] = active ? weight_ * (margin_ - signed_distance) : 0;
  if (!jacobians) return std::isfinite(residuals[0]);
  double w = active ? -weight_ * side_ * c.inv_diagonal : 0;
  double** jac = tls_jacobians.data();
  for (int m = 0; m < nodes_.count; ++m) {
    std::array<double, kNodeParameters> row;
    for (int p = 0; p < kNodeParameters; ++p) row[p] = w * x.derivative(m, p, x.g_dot_dg(m, p));
    write_jacobian_row(jac, m, 0, row);
  }
  return std::isfinite(residuals[0]);
}

}  // namespace bc::fit
