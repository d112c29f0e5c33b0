// pcc_lab core: reaction-diffusion of the aggressive solution (transport.hpp).
#include "pcc_lab/pcc/transport.hpp"

#include <algorithm>
#include <cmath>

#include "pcc_lab/base/config.hpp"

namespace pcc {

TransportGrid::TransportGrid(double x0, double y0, double width, double height, int nx, int ny, const TransportParams& p)
    : x0_(x0), y0_(y0), hx_(width / nx), hy_(height / ny), nx_(nx), ny_(ny), p_(p) {
  if (nx < 1 || ny < 1 || !(width > 0) || !(height > 0))
    throw InputError("transport grid: needs at least one cell and a positive box");
  if (!(p.diffusivity >= 0) || !(p.consumption >= 0))
    throw InputError("transport: diffusivity and consumption must be >= 0");
  c_.assign(static_cast<std::size_t>(nx) * ny, 0.0);
  next_ = c_;
  expo_ = c_;
}

double TransportGrid::stable_dt() const {
  const double a = 2 * p_.diffusivity * (1 / (hx_ * hx_) + 1 / (hy_ * hy_)) + p_.consumption;  // [1/s]
  return a > 0 ? 1.0 / a : 1e300;
}

void TransportGrid::substep(double dt) {
  // FTCS: c' = c + dt (D (d2c/dx2 + d2c/dy2) - k c). An exposed face holds c = 1 at the cell boundary, half
  // a cell from the centre (a ghost value 2 - c); a closed face has no flux (ghost value c).
  const double D = p_.diffusivity, k = p_.consumption;
  for (int j = 0; j < ny_; ++j)
    for (int i = 0; i < nx_; ++i) {
      const double ci = c_[static_cast<std::size_t>(j) * nx_ + i];
      auto at = [&](int ii, int jj, bool exposed) {
        if (ii < 0 || ii >= nx_ || jj < 0 || jj >= ny_) return exposed ? 2.0 - ci : ci;
        return c_[static_cast<std::size_t>(jj) * nx_ + ii];
      };
      const double lap = (at(i - 1, j, p_.faces.left) - 2 * ci + at(i + 1, j, p_.faces.right)) / (hx_ * hx_) +
                         (at(i, j - 1, p_.faces.bottom) - 2 * ci + at(i, j + 1, p_.faces.top)) / (hy_ * hy_);
      next_[static_cast<std::size_t>(j) * nx_ + i] = ci + dt * (D * lap - k * ci);
    }
  // the exposure by the trapezoid rule over the sub-step
  for (std::size_t q = 0; q < c_.size(); ++q) expo_[q] += 0.5 * dt * (c_[q] + next_[q]);
  c_.swap(next_);
  t_ += dt;
}

int TransportGrid::advance(double interval) {
  if (!(interval >= 0)) throw InputError("transport: the interval must be >= 0");
  if (interval == 0) return 0;
  const int n = static_cast<int>(std::ceil(interval / (0.9 * stable_dt())));
  const double dt = interval / n;
  for (int s = 0; s < n; ++s) substep(dt);
  return n;
}

double TransportGrid::sample(const std::vector<double>& f, double x, double y) const {
  // bilinear between cell centres, clamped to the outermost centres
  const double u = std::min(std::max((x - x0_) / hx_ - 0.5, 0.0), nx_ - 1.0);
  const double v = std::min(std::max((y - y0_) / hy_ - 0.5, 0.0), ny_ - 1.0);
  const int i = std::min(static_cast<int>(u), std::max(nx_ - 2, 0)), j = std::min(static_cast<int>(v), std::max(ny_ - 2, 0));
  const double fu = nx_ > 1 ? u - i : 0.0, fv = ny_ > 1 ? v - j : 0.0;
  auto F = [&](int ii, int jj) {
    return f[static_cast<std::size_t>(std::min(jj, ny_ - 1)) * nx_ + std::min(ii, nx_ - 1)];
  };
  return (1 - fu) * (1 - fv) * F(i, j) + fu * (1 - fv) * F(i + 1, j) + (1 - fu) * fv * F(i, j + 1) + fu * fv * F(i + 1, j + 1);
}

double TransportGrid::concentration(double x, double y) const { return sample(c_, x, y); }
double TransportGrid::exposure(double x, double y) const { return sample(expo_, x, y); }

double semi_infinite_concentration(double x, double t, double D, double k) {
  if (!(t > 0)) return x <= 0 ? 1.0 : 0.0;
  const double s = x / (2 * std::sqrt(D * t));
  if (k == 0) return std::erfc(s);
  const double m = x * std::sqrt(k / D), r = std::sqrt(k * t);
  // Danckwerts: 1/2 [exp(-m) erfc(s - r) + exp(m) erfc(s + r)]; the second term as exp(m) erfc(..) may
  // overflow far from the face, where it vanishes: evaluated in logs
  const double a = std::exp(-m) * std::erfc(s - r);
  const double e = std::erfc(s + r);
  const double b = e > 0 ? std::exp(m + std::log(e)) : 0.0;
  return 0.5 * (a + b);
}

}  // namespace pcc
