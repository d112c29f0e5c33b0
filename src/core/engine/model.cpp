// pcc_lab core: particle and bond containers.
#include <cmath>

#include "pcc_lab/engine/model.hpp"

namespace pcc {

void Particles::resize(std::size_t n) {
  for (auto* v : {&x, &y, &vx, &vy, &w, &theta, &r, &m, &I, &fx, &fy, &mz}) v->resize(n, 0.0);
  id.resize(n, 0);
}

void Particles::add(double px, double py, double radius, double mass, double inertia, std::int64_t pid) {
  x.push_back(px);
  y.push_back(py);
  for (auto* v : {&vx, &vy, &w, &theta, &fx, &fy, &mz}) v->push_back(0.0);
  r.push_back(radius);
  m.push_back(mass);
  I.push_back(inertia);
  id.push_back(pid);
}

std::vector<int> Particles::compact(const std::vector<char>& keep) {
  const std::size_t n = size();
  std::vector<int> map(n, -1);
  std::size_t k = 0;
  for (std::size_t a = 0; a < n; ++a) {
    if (!keep[a]) continue;
    map[a] = static_cast<int>(k);
    if (k != a) {
      for (auto* v : {&x, &y, &vx, &vy, &w, &theta, &r, &m, &I, &fx, &fy, &mz}) (*v)[k] = (*v)[a];
      id[k] = id[a];
    }
    ++k;
  }
  resize(k);
  return map;
}

std::size_t Bonds::count_intact() const {
  std::size_t c = 0;
  for (auto v : intact) c += v;
  return c;
}

void Bonds::add(int a, int b, double rbar_intact, double kn_area, double ks_area, double sc, double tc, double t) {
  i.push_back(a < b ? a : b);
  j.push_back(a < b ? b : a);
  rbar0.push_back(rbar_intact);
  damage.push_back(0.0);
  rbar.push_back(0.0);
  area.push_back(0.0);
  inertia.push_back(0.0);
  kn.push_back(kn_area);
  ks.push_back(ks_area);
  fn.push_back(0.0);
  fs.push_back(0.0);
  mom.push_back(0.0);
  sigma_c.push_back(sc);
  tau_c.push_back(tc);
  intact.push_back(1);
  mode.push_back(0);
  update_geometry(size() - 1, t);
}

void Bonds::update_geometry(std::size_t k, double t) {
  // paper Eq. 8: R_c = (1 - D_p)*R; Eq. 5 / consistent Eq. 10: A = 2*Rbar*t, I = (2/3)*Rbar^3*t
  rbar[k] = (1.0 - damage[k]) * rbar0[k];
  area[k] = 2.0 * rbar[k] * t;
  inertia[k] = 2.0 / 3.0 * rbar[k] * rbar[k] * rbar[k] * t;
}

}  // namespace pcc
