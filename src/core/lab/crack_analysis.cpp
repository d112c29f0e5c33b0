// pcc_lab core: crack analysis (Section 4 of the paper).
#include "pcc_lab/lab/crack_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace pcc {

namespace {
struct DSU {
  std::vector<int> p, sz;
  std::vector<unsigned> flaws;  // bit set of flaws a cluster touches
  explicit DSU(int n) : p(n), sz(n, 1), flaws(n, 0) { std::iota(p.begin(), p.end(), 0); }
  int find(int a) { return p[a] == a ? a : p[a] = find(p[a]); }
  int unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a == b) return a;
    if (sz[a] < sz[b]) std::swap(a, b);
    p[b] = a;
    sz[a] += sz[b];
    flaws[a] |= flaws[b];
    return a;
  }
};
int popcount(unsigned v) {
  int c = 0;
  for (; v; v &= v - 1) ++c;
  return c;
}
}  // namespace

double crack_onset_stress(const std::vector<const CrackEvent*>& load, double strain_at_peak, double fraction) {
  std::size_t at_peak = 0;
  for (const auto* e : load)
    if (e->axial_strain <= strain_at_peak) ++at_peak;
  const std::size_t n = std::max<std::size_t>(2, static_cast<std::size_t>(std::ceil(fraction * static_cast<double>(at_peak))));
  return load.size() >= n ? load[n - 1]->axial_stress : std::numeric_limits<double>::quiet_NaN();
}

namespace {

/// What every stage of the crack analysis reads: the load-induced events in order, the record and its peak
/// (index ip), the flaws and the analysis distances.
struct CrackContext {
  const std::vector<const CrackEvent*>& ev;
  const std::vector<StressStrainSample>& record;
  const std::vector<Flaw>& flaws;
  const CrackAnalysisParams& prm;
  std::size_t ip;
  double mean_diameter, tip_d, link_d, strain_peak;
  double nan = std::numeric_limits<double>::quiet_NaN();
};

/// The first prm.early_cracks cracks: mode and origin (the nearest flaw tip within tip_d).
void early_cracks(const CrackContext& ctx, CrackAnalysis& a) {
  // early cracks: mode and origin (nearest flaw tip)
  const std::size_t ne = std::min<std::size_t>(ctx.ev.size(), static_cast<std::size_t>(std::max(0, ctx.prm.early_cracks)));
  for (std::size_t k = 0; k < ne; ++k) {
    const auto& e = *ctx.ev[k];
    if (e.mode == CrackMode::tensile) ++a.early_tensile;
    else ++a.early_shear;
    int best = -1;
    double bd = ctx.tip_d;
    for (std::size_t f = 0; f < ctx.flaws.size(); ++f) {
      double x0, y0, x1, y1;
      ctx.flaws[f].endpoints(x0, y0, x1, y1);
      const double d0 = std::hypot(e.x - x0, e.y - y0), d1 = std::hypot(e.x - x1, e.y - y1);
      if (d0 <= bd) { bd = d0; best = static_cast<int>(2 * f); }
      if (d1 <= bd) { bd = d1; best = static_cast<int>(2 * f + 1); }
    }
    a.early_tip.push_back(best);
    if (best >= 0) ++a.early_at_tips;
  }
}

/// Wing cracks at each flaw tip: the first load crack within tip_d and the pre-peak count there; the first tip crack over all tips.
void tip_cracks(const CrackContext& ctx, CrackAnalysis& a) {
  // wing cracks: the first load crack within ctx.tip_d of each flaw tip, and the pre-peak count there
  a.first_tip_stress = ctx.nan;
  for (std::size_t f = 0; f < ctx.flaws.size(); ++f) {
    double x[2], y[2];
    ctx.flaws[f].endpoints(x[0], y[0], x[1], y[1]);
    for (int end = 0; end < 2; ++end) {
      TipCracks t;
      t.flaw = static_cast<int>(f);
      t.end = end;
      t.first_stress = ctx.nan;
      t.first_ratio = ctx.nan;
      for (const auto* e : ctx.ev) {
        if (std::hypot(e->x - x[end], e->y - y[end]) > ctx.tip_d) continue;
        if (t.first_mode == CrackMode::none) {
          t.first_stress = e->axial_stress;
          t.first_ratio = e->axial_stress / a.sigma_p;
          t.first_mode = e->mode;
        }
        if (e->axial_strain <= ctx.strain_peak) {
          ++t.pre_peak;
          t.pre_peak_tensile += e->mode == CrackMode::tensile;
        }
      }
      a.tips.push_back(t);
    }
  }
  {
    // the first tip crack over all tips (in event order)
    for (const auto* e : ctx.ev) {
      bool at_tip = false;
      for (const auto& f : ctx.flaws) {
        double x0, y0, x1, y1;
        f.endpoints(x0, y0, x1, y1);
        at_tip = at_tip || std::hypot(e->x - x0, e->y - y0) <= ctx.tip_d || std::hypot(e->x - x1, e->y - y1) <= ctx.tip_d;
      }
      if (at_tip) {
        a.first_tip_stress = e->axial_stress;
        a.first_tip_mode = e->mode;
        break;
      }
    }
    for (const auto& t : a.tips) a.tips_first_tensile += t.first_mode == CrackMode::tensile;
  }
}

/// Coalescence in the rock bridge of each pair of consecutive flaws.
void bridge_coalescence(const CrackContext& ctx, CrackAnalysis& a) {
  // coalescence in the rock bridge of each pair of consecutive ctx.flaws: the facing tips are the closest pair of
  // endpoints; the bridge region is the band of half-width hw around the segment joining them; load cracks in
  // it are clustered in time order (ctx.link_d), and the bridge has coalesced when one cluster touches both ctx.flaws
  a.coalescence_stress = a.coalescence_strain = a.coalescence_ratio = ctx.nan;
  std::vector<char> in_bridge(ctx.ev.size(), 0);
  for (std::size_t f = 0; f + 1 < ctx.flaws.size(); ++f) {
    double p[4], q[4];
    ctx.flaws[f].endpoints(p[0], p[1], p[2], p[3]);
    ctx.flaws[f + 1].endpoints(q[0], q[1], q[2], q[3]);
    int bi = 0, bj = 0;
    double bd = std::numeric_limits<double>::infinity();
    for (int i = 0; i < 2; ++i)
      for (int k = 0; k < 2; ++k) {
        const double dd = std::hypot(p[2 * i] - q[2 * k], p[2 * i + 1] - q[2 * k + 1]);
        if (dd < bd) { bd = dd; bi = i; bj = k; }
      }
    a.tips[2 * f + bi].inner = true;
    a.tips[2 * (f + 1) + bj].inner = true;
    const Flaw bridge = Flaw::from_segment(p[2 * bi], p[2 * bi + 1], q[2 * bj], q[2 * bj + 1], 0);
    const double hw = ctx.prm.bridge_halfwidth > 0 ? ctx.prm.bridge_halfwidth : 0.5 * bd;
    const double t0 = ctx.prm.touch_distance > 0 ? ctx.prm.touch_distance : ctx.mean_diameter;
    const double touch_f = t0 + 0.5 * ctx.flaws[f].aperture, touch_g = t0 + 0.5 * ctx.flaws[f + 1].aperture;
    std::vector<int> zone;
    for (std::size_t k = 0; k < ctx.ev.size(); ++k)
      if (bridge.distance(ctx.ev[k]->x, ctx.ev[k]->y) <= hw) {
        zone.push_back(static_cast<int>(k));
        in_bridge[k] = 1;
      }
    DSU z(static_cast<int>(zone.size()));
    for (std::size_t m = 0; m < zone.size(); ++m) {
      const auto& e = *ctx.ev[zone[m]];
      z.flaws[m] = (ctx.flaws[f].distance(e.x, e.y) <= touch_f ? 1u : 0u) | (ctx.flaws[f + 1].distance(e.x, e.y) <= touch_g ? 2u : 0u);
      for (std::size_t o = 0; o < m; ++o)
        if (std::hypot(ctx.ev[zone[o]]->x - e.x, ctx.ev[zone[o]]->y - e.y) <= ctx.link_d) z.unite(static_cast<int>(m), static_cast<int>(o));
      if (z.flaws[z.find(static_cast<int>(m))] == 3u) {
        if (!a.coalescence || e.axial_strain < a.coalescence_strain) {
          a.coalescence = true;
          a.coalescence_stress = e.axial_stress;
          a.coalescence_strain = e.axial_strain;
        }
        break;
      }
    }
  }
  for (std::size_t k = 0; k < ctx.ev.size(); ++k)
    if (in_bridge[k]) {
      ++a.bridge_cracks;
      a.bridge_cracks_pre_peak += ctx.ev[k]->axial_strain <= ctx.strain_peak;
    }
  if (a.coalescence) {
    a.coalescence_ratio = a.coalescence_stress / a.sigma_p;
    a.coalescence_pre_peak = a.coalescence_strain <= ctx.strain_peak;
  }
}

/// Crack clusters over the whole sample in time order; flaws_linked when one cluster touches two flaws.
void sample_clusters(const CrackContext& ctx, CrackAnalysis& a) {
  // clusters over the whole sample in time order (incremental union-find on a cell grid); flaws_linked when a
  // cluster first touches two different ctx.flaws
  const int n = static_cast<int>(ctx.ev.size());
  DSU dsu(n);
  for (int k = 0; k < n; ++k)
    for (std::size_t f = 0; f < ctx.flaws.size() && f < 32; ++f)
      if (ctx.flaws[f].distance(ctx.ev[k]->x, ctx.ev[k]->y) <= ctx.tip_d * 0.5 + 0.5 * ctx.flaws[f].aperture) dsu.flaws[k] |= 1u << f;
  a.flaws_linked_stress = ctx.nan;
  const double cell = ctx.link_d;
  std::vector<std::pair<long long, int>> placed;  // (cell key, crack) for neighbour lookup
  auto key = [&](double x, double y) {
    return (static_cast<long long>(std::floor(x / cell)) << 32) ^ (static_cast<long long>(std::floor(y / cell)) & 0xffffffffLL);
  };
  std::vector<std::vector<int>> grid_items;
  std::vector<long long> grid_keys;
  auto find_cell = [&](long long kk) -> std::vector<int>* {
    auto it = std::lower_bound(grid_keys.begin(), grid_keys.end(), kk);
    if (it != grid_keys.end() && *it == kk) return &grid_items[it - grid_keys.begin()];
    return nullptr;
  };
  for (int k = 0; k < n; ++k) {
    const auto& e = *ctx.ev[k];
    const long long cx = static_cast<long long>(std::floor(e.x / cell)), cy = static_cast<long long>(std::floor(e.y / cell));
    for (long long dx = -1; dx <= 1; ++dx)
      for (long long dy = -1; dy <= 1; ++dy) {
        auto* items = find_cell(((cx + dx) << 32) ^ ((cy + dy) & 0xffffffffLL));
        if (!items) continue;
        for (int o : *items)
          if (std::hypot(ctx.ev[o]->x - e.x, ctx.ev[o]->y - e.y) <= ctx.link_d) dsu.unite(k, o);
      }
    const long long kk = key(e.x, e.y);
    auto it = std::lower_bound(grid_keys.begin(), grid_keys.end(), kk);
    if (it != grid_keys.end() && *it == kk) grid_items[it - grid_keys.begin()].push_back(k);
    else {
      const auto pos = it - grid_keys.begin();
      grid_keys.insert(it, kk);
      grid_items.insert(grid_items.begin() + pos, std::vector<int>{k});
    }
    if (!a.flaws_linked && popcount(dsu.flaws[dsu.find(k)]) >= 2) {
      a.flaws_linked = true;
      a.flaws_linked_stress = e.axial_stress;
    }
  }
  std::vector<int> sizes;
  for (int k = 0; k < n; ++k)
    if (dsu.find(k) == k) sizes.push_back(dsu.sz[k]);
  a.clusters = static_cast<int>(sizes.size());
  a.largest_cluster = sizes.empty() ? 0 : *std::max_element(sizes.begin(), sizes.end());
}

/// Crack stages I-III (initiation, secondary, failure) and the stage of coalescence.
void crack_stages(const CrackContext& ctx, CrackAnalysis& a) {
  // stages: I from the first crack until the cumulative count reaches stage2_fraction of the count at
  // peak; II to the peak; III after the peak
  if (!ctx.ev.empty() && !ctx.record.empty()) {
    std::size_t at_peak = 0;
    for (const auto* e : ctx.ev) at_peak += e->axial_strain <= ctx.strain_peak;
    const std::size_t k2 = std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(ctx.prm.stage2_fraction * at_peak)));
    const double s1 = ctx.ev.front()->axial_strain;
    const double s2 = std::min(ctx.strain_peak, ctx.ev[std::min(k2, ctx.ev.size()) - 1]->axial_strain);
    const double s3 = ctx.record.back().axial_strain;
    auto stress_at = [&](double strain) {
      for (const auto& r : ctx.record)
        if (r.axial_strain >= strain) return r.axial_stress;
      return ctx.record.back().axial_stress;
    };
    a.stages = {{"initiation", s1, s2, stress_at(s1), stress_at(s2), 0, 0},
                {"secondary", s2, ctx.strain_peak, stress_at(s2), ctx.record[ctx.ip].axial_stress, 0, 0},
                {"failure", ctx.strain_peak, s3, ctx.record[ctx.ip].axial_stress, ctx.record.back().axial_stress, 0, 0}};
    for (const auto* e : ctx.ev) {
      Stage& st = e->axial_strain <= s2 ? a.stages[0] : (e->axial_strain <= ctx.strain_peak ? a.stages[1] : a.stages[2]);
      if (e->mode == CrackMode::tensile) ++st.tensile;
      else ++st.shear;
    }
    if (a.coalescence)
      a.coalescence_stage = a.coalescence_strain <= s2 ? "initiation" : (a.coalescence_strain <= ctx.strain_peak ? "secondary" : "failure");
  }
}

}  // namespace

CrackAnalysis analyse_cracks(const std::vector<CrackEvent>& cracks, std::size_t first,
                             const std::vector<StressStrainSample>& record, const std::vector<Flaw>& flaws,
                             double mean_diameter, const CrackAnalysisParams& prm) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CrackAnalysis a;
  std::vector<const CrackEvent*> ev;
  for (std::size_t k = first; k < cracks.size(); ++k)
    if (cracks[k].cause == CrackCause::load) ev.push_back(&cracks[k]);
  // peak from the record
  std::size_t ip = 0;
  for (std::size_t k = 0; k < record.size(); ++k)
    if (record[k].axial_stress > record[ip].axial_stress) ip = k;
  a.sigma_p = record.empty() ? nan : record[ip].axial_stress;
  a.sigma_first = ev.empty() ? nan : ev.front()->axial_stress;
  a.sigma_i = crack_onset_stress(ev, record.empty() ? 0.0 : record[ip].axial_strain, prm.onset_fraction);
  a.n1 = a.sigma_i / a.sigma_p;  // Eq. 11
  a.n1_first = a.sigma_first / a.sigma_p;
  a.first_mode = ev.empty() ? CrackMode::none : ev.front()->mode;
  const CrackContext ctx{ev, record, flaws, prm, ip, mean_diameter,
                         prm.tip_distance > 0 ? prm.tip_distance : 3.0 * mean_diameter,
                         prm.link_distance > 0 ? prm.link_distance : 1.5 * mean_diameter,
                         record.empty() ? nan : record[ip].axial_strain};
  early_cracks(ctx, a);
  tip_cracks(ctx, a);
  bridge_coalescence(ctx, a);
  sample_clusters(ctx, a);
  crack_stages(ctx, a);
  return a;
}

}  // namespace pcc
