// pcc_lab core: pre-existing open flaws (paper Section 4): straight slots made by deleting the particles a
// flaw segment crosses. Conventions (the paper gives none; documented in docs/model.md):
//   - angles are measured from the +x (horizontal) axis, counter-clockwise, in radians internally
//     (layout names use degrees);
//   - flaw angle alpha: the flaw's direction; bridge angle beta: the direction of the ligament joining
//     the inner tips of two neighbouring flaws; bridge length: the distance between those inner tips;
//   - layouts are centred in the sample.
#pragma once
#include <string>
#include <vector>

#include "pcc_lab/engine/simulation.hpp"

namespace pcc {

struct Flaw {
  double cx = 0, cy = 0;   ///< centre [m]
  double length = 0;       ///< [m]
  double aperture = 0;     ///< opening [m] (0: a particle is removed when the centre line crosses it)
  double angle = 0;        ///< from +x [rad]
  static Flaw from_segment(double x0, double y0, double x1, double y1, double aperture);
  void endpoints(double& x0, double& y0, double& x1, double& y1) const;
  /// Distance from a point to the flaw's centre segment [m].
  double distance(double x, double y) const;
};

struct FlawLayoutParams {
  double length = 4e-3;     ///< flaw length [m] (paper: 4 mm)
  double alpha = 0.7853981633974483;  ///< flaw angle [rad] (45 deg)
  double beta = 0.7853981633974483;   ///< bridge angle [rad]
  double bridge = 4e-3;     ///< bridge (ligament) length between inner tips [m]
  double aperture = 0;      ///< [m]; 0: one Rmin
  int count = 2;            ///< 2 or 3 flaws in echelon
};

/// Flaws of an echelon layout centred in the sample: consecutive flaws are collinear with their own
/// direction alpha, and the inner tip of flaw k+1 lies `bridge` from the inner tip of flaw k along beta.
std::vector<Flaw> echelon_layout(const Simulation& sim, const FlawLayoutParams& p);
/// Named layouts: "two_flaw_beta45", "two_flaw_beta75", "two_flaw_beta105", "three_flaw_beta45", ...
/// (any "two_flaw_beta<deg>" / "three_flaw_beta<deg>"; alpha 45 deg, 4 mm flaws, 4 mm bridge).
std::vector<Flaw> flaw_layout(const std::string& name, const Simulation& sim);
/// The parameters a layout name stands for (two_flaw_beta<deg>, three_flaw_beta<deg>, plain decimal degrees
/// in (0, 180)); InputError naming the layout otherwise. Checks a name before any sample exists.
FlawLayoutParams parse_flaw_layout(const std::string& name);
/// Remove every particle the flaws cross (disk within aperture/2 of the centre segment; bonds to removed
/// particles go with them). Throws InputError if a flaw leaves the sample or two flaws overlap.
/// Returns the number of particles removed.
/// `existing`: flaws already cut in this sample; a new flaw that overlaps one of them is an error too.
std::size_t create_flaws(Simulation& sim, const std::vector<Flaw>& flaws, const std::vector<Flaw>& existing = {});

}  // namespace pcc
