// pcc_lab core: the strength envelope of a rock from its triaxial series (peak sigma_1 at confinements
// sigma_3): Mohr-Coulomb and the Hoek-Brown intact criterion, fitted by least squares (Eigen), with the
// seed scatter as confidence intervals. Stresses in Pa, compression positive.
#pragma once
#include <cstdint>
#include <vector>

namespace pcc {

/// One failure point of a series: confinement sigma_3 and peak axial stress sigma_1 [Pa], and its seed.
struct FailurePoint {
  double sigma3 = 0, sigma1 = 0;
  std::int64_t seed = 0;
};

/// Mohr-Coulomb in principal stresses: sigma_1 = sigma_c + q sigma_3, q = (1 + sin phi)/(1 - sin phi),
/// cohesion c = sigma_c (1 - sin phi)/(2 cos phi) (Jaeger, Cook & Zimmerman 2007, Sec. 4.5).
struct MohrCoulombFit {
  double sigma_c = 0;       ///< unconfined strength of the line [Pa]
  double q = 0;             ///< slope d sigma_1 / d sigma_3 [-]
  double cohesion = 0;      ///< [Pa]
  double friction_angle = 0;  ///< [rad]
  double rms_residual = 0;  ///< of sigma_1 [Pa]
  int points = 0;
};
/// Hoek-Brown intact rock: sigma_1 = sigma_3 + sigma_ci (m_i sigma_3 / sigma_ci + 1)^0.5 (Hoek & Brown 1980,
/// 1997), fitted as Hoek's linear regression of y = (sigma_1 - sigma_3)^2 = sigma_ci^2 + m_i sigma_ci sigma_3.
struct HoekBrownFit {
  double sigma_ci = 0;      ///< [Pa]
  double m_i = 0;           ///< [-]
  double rms_residual = 0;  ///< of sigma_1 [Pa]
  int points = 0;
};

/// Least squares over the points (at least 2 distinct confinements; throws InputError otherwise).
MohrCoulombFit fit_mohr_coulomb(const std::vector<FailurePoint>& pts);
HoekBrownFit fit_hoek_brown(const std::vector<FailurePoint>& pts);

/// Both fits over all seeds, and the seed scatter: each seed's own series fitted alone, the 95 % interval
/// of the mean over seeds (Student t, n - 1 degrees of freedom; NaN with one seed).
struct EnvelopeFit {
  MohrCoulombFit mc;
  HoekBrownFit hb;
  double cohesion_ci95 = 0, friction_angle_ci95 = 0, sigma_c_ci95 = 0;  ///< [Pa], [rad], [Pa]
  double hb_sigma_ci_ci95 = 0, hb_m_i_ci95 = 0;
  int seeds = 0;
};
EnvelopeFit fit_envelope(const std::vector<FailurePoint>& pts);

/// The two-sided 95 % Student t quantile for n - 1 degrees of freedom (n >= 2).
double student_t95(int n);

}  // namespace pcc
