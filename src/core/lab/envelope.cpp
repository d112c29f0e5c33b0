// pcc_lab core: strength envelopes (envelope.hpp).
#include "pcc_lab/lab/envelope.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>

#include "pcc_lab/base/config.hpp"

namespace pcc {
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Least squares y = a + b x (Eigen, column-pivoting QR); throws unless two distinct x.
void fit_line(const std::vector<double>& x, const std::vector<double>& y, double& a, double& b, const char* what) {
  std::set<double> distinct(x.begin(), x.end());
  if (distinct.size() < 2) throw InputError(std::string(what) + ": needs failure points at two confinements at least");
  const auto n = static_cast<Eigen::Index>(x.size());
  Eigen::MatrixXd A(n, 2);
  Eigen::VectorXd r(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    A(i, 0) = 1.0;
    A(i, 1) = x[static_cast<std::size_t>(i)];
    r(i) = y[static_cast<std::size_t>(i)];
  }
  const Eigen::Vector2d s = A.colPivHouseholderQr().solve(r);
  a = s(0);
  b = s(1);
}

double mean_of(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? kNaN : s / static_cast<double>(v.size());
}
/// Half-width of the 95 % interval of the mean (NaN below two values).
double ci95(const std::vector<double>& v) {
  if (v.size() < 2) return kNaN;
  const double m = mean_of(v);
  double ss = 0;
  for (double x : v) ss += (x - m) * (x - m);
  const double sd = std::sqrt(ss / static_cast<double>(v.size() - 1));
  return student_t95(static_cast<int>(v.size())) * sd / std::sqrt(static_cast<double>(v.size()));
}
}  // namespace

double student_t95(int n) {
  // t_{0.975, n-1} for n - 1 = 1..30, then the normal limit
  static const double t[] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
                             2.201,  2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
                             2.080,  2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042};
  if (n < 2) return kNaN;
  return n - 1 <= 30 ? t[n - 2] : 1.960;
}

MohrCoulombFit fit_mohr_coulomb(const std::vector<FailurePoint>& pts) {
  std::vector<double> x, y;
  for (const auto& p : pts) { x.push_back(p.sigma3); y.push_back(p.sigma1); }
  MohrCoulombFit f;
  fit_line(x, y, f.sigma_c, f.q, "Mohr-Coulomb fit");
  f.points = static_cast<int>(pts.size());
  // q = (1 + sin phi)/(1 - sin phi)  ->  sin phi = (q - 1)/(q + 1); sigma_c = 2 c cos phi / (1 - sin phi)
  const double sphi = (f.q - 1) / (f.q + 1);
  f.friction_angle = f.q > 0 ? std::asin(std::max(-1.0, std::min(1.0, sphi))) : kNaN;
  f.cohesion = f.sigma_c * (1 - sphi) / (2 * std::cos(f.friction_angle));
  double ss = 0;
  for (const auto& p : pts) ss += std::pow(p.sigma1 - (f.sigma_c + f.q * p.sigma3), 2);
  f.rms_residual = std::sqrt(ss / static_cast<double>(pts.size()));
  return f;
}

HoekBrownFit fit_hoek_brown(const std::vector<FailurePoint>& pts) {
  std::vector<double> x, y;
  for (const auto& p : pts) { x.push_back(p.sigma3); y.push_back((p.sigma1 - p.sigma3) * (p.sigma1 - p.sigma3)); }
  HoekBrownFit f;
  double a = 0, b = 0;
  fit_line(x, y, a, b, "Hoek-Brown fit");
  f.points = static_cast<int>(pts.size());
  f.sigma_ci = a > 0 ? std::sqrt(a) : kNaN;  // y(0) = sigma_ci^2
  f.m_i = b / f.sigma_ci;                    // slope = m_i sigma_ci
  double ss = 0;
  for (const auto& p : pts) {
    const double s1 = p.sigma3 + f.sigma_ci * std::sqrt(std::max(0.0, f.m_i * p.sigma3 / f.sigma_ci + 1));
    ss += (p.sigma1 - s1) * (p.sigma1 - s1);
  }
  f.rms_residual = std::sqrt(ss / static_cast<double>(pts.size()));
  return f;
}

EnvelopeFit fit_envelope(const std::vector<FailurePoint>& pts) {
  EnvelopeFit e;
  e.mc = fit_mohr_coulomb(pts);
  e.hb = fit_hoek_brown(pts);
  std::map<std::int64_t, std::vector<FailurePoint>> by_seed;
  for (const auto& p : pts) by_seed[p.seed].push_back(p);
  std::vector<double> c, phi, sc, hs, hm;
  for (const auto& kv : by_seed) {
    std::set<double> conf;
    for (const auto& p : kv.second) conf.insert(p.sigma3);
    if (conf.size() < 2) continue;  // a seed without a series of its own
    const auto m = fit_mohr_coulomb(kv.second);
    const auto h = fit_hoek_brown(kv.second);
    c.push_back(m.cohesion);
    phi.push_back(m.friction_angle);
    sc.push_back(m.sigma_c);
    hs.push_back(h.sigma_ci);
    hm.push_back(h.m_i);
  }
  e.seeds = static_cast<int>(by_seed.size());
  e.cohesion_ci95 = ci95(c);
  e.friction_angle_ci95 = ci95(phi);
  e.sigma_c_ci95 = ci95(sc);
  e.hb_sigma_ci_ci95 = ci95(hs);
  e.hb_m_i_ci95 = ci95(hm);
  return e;
}

}  // namespace pcc
