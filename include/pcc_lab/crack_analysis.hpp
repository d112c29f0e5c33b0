// pcc_lab core: crack analysis of a biaxial test (paper Section 4): first-crack initiation stress and
// n1 = sigma_i/sigma_p (Eq. 11), flaw-tip (wing) cracks, crack clusters and flaw coalescence, and the three
// stages of crack development.
#pragma once
#include <string>
#include <vector>

#include "pcc_lab/biaxial.hpp"
#include "pcc_lab/flaws.hpp"
#include "pcc_lab/model.hpp"

namespace pcc {

struct CrackAnalysisParams {
  double tip_distance = 0;     ///< a crack "starts at a tip" within this distance [m] (0: 3 mean diameters)
  double link_distance = 0;    ///< cracks closer than this (centre to centre) join a cluster [m] (0: 1.5 mean diameters)
  int early_cracks = 20;       ///< how many first load cracks are checked for wing-crack origin
  double stage2_fraction = 0.1;  ///< stage II starts when the cumulative load cracks reach this fraction of those at peak
};

struct Stage {
  std::string name;            ///< initiation, secondary, failure
  double start_strain = 0, end_strain = 0;      ///< axial strain bounds
  double start_stress = 0, end_stress = 0;      ///< axial stress at the bounds [Pa]
  int tensile = 0, shear = 0;  ///< load cracks in the stage
};

struct CrackAnalysis {
  double sigma_i = 0;          ///< axial stress at the first load-induced break [Pa] (NaN: none)
  double sigma_p = 0;          ///< peak axial stress [Pa]
  double n1 = 0;               ///< Eq. 11: sigma_i / sigma_p
  CrackMode first_mode = CrackMode::none;
  int early_tensile = 0, early_shear = 0;       ///< modes among the early cracks
  int early_at_tips = 0;       ///< early cracks within tip_distance of a flaw tip
  std::vector<int> early_tip;  ///< per early crack: 2*flaw + end (0/1) of the nearest tip, -1 if none near
  int clusters = 0, largest_cluster = 0;
  bool coalescence = false;    ///< a cluster touches two different flaws
  double coalescence_stress = 0, coalescence_strain = 0;  ///< when it first did [Pa, -] (NaN: never)
  std::vector<Stage> stages;   ///< initiation, secondary, failure
};

/// cracks: all events of the sample (only cause = load from index `first` on are analysed);
/// mean_diameter sets the default distances.
CrackAnalysis analyse_cracks(const std::vector<CrackEvent>& cracks, std::size_t first,
                             const std::vector<StressStrainSample>& record, const std::vector<Flaw>& flaws,
                             double mean_diameter, const CrackAnalysisParams& p = {});

}  // namespace pcc
