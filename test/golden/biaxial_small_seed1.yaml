# Regression figures of test_biaxial Biaxial.RegressionFiguresSeed1: the small test sample (test/small_sample.hpp:
# 20 x 40 mm, Rmin 0.4 mm, ~750 disks, 5 /s, one thread), seed 1, default config (the calibrated limestone).
# Produced 2026-12-16 by the CLI with the same settings:
#   pcc_lab biaxial --set sample.width=0.02 --set sample.height=0.04 --set sample.rmin=0.4e-3 \
#       --set test.axial_strain_rate=5 --threads 1 --quiet --seed 1
# (or PCC_PRINT_REGRESSION=1 test_biaxial --gtest_filter=*Regression*). rel_tol: relative tolerance; they allow
# for compiler/CPU rounding (the AVX-512 and scalar paths sum in another order), not for a changed law: a 5 %
# change of the bond stiffness moves E by ~3 %, of the bond strength the peak by ~4 %.
figures:
  peak_axial_stress_mpa: {value: 236.1267541507231, rel_tol: 0.005}
  youngs_modulus_gpa: {value: 52.002056306177344, rel_tol: 0.005}
  poisson_ratio: {value: 0.2283456103054696, rel_tol: 0.01}
  particles: {value: 748, rel_tol: 0}
  bonds: {value: 1501, rel_tol: 0}
  crack_initiation_stress_mpa: {value: 90.38689468001168, rel_tol: 0.01}
  axial_strain_at_peak: {value: 0.004600050753687071, rel_tol: 0.01}
