# Regression figures of test_biaxial Biaxial.RegressionFiguresSeed1: the small test sample (test/small_sample.hpp:
# 20 x 40 mm, Rmin 0.4 mm, ~750 disks, 5 /s, one thread), seed 1, default config (the calibrated limestone).
# Produced 2026-12-17 by the CLI with the same settings (the portable build with run-time backends; every
# backend, scalar, avx2 and avx512, and every thread count gives these values bit for bit):
#   pcc_lab biaxial --set sample.width=0.02 --set sample.height=0.04 --set sample.rmin=0.4e-3 \
#       --set test.axial_strain_rate=5 --threads 1 --quiet --seed 1
# (or PCC_PRINT_REGRESSION=1 test_biaxial --gtest_filter=*Regression*). rel_tol: relative tolerance; they allow
# for another compiler or libm (rounding of the genesis' random draws), not for a changed law: a 5 % change
# of the bond stiffness moves E by ~3 %, of the bond strength the peak by ~4 %.
# History: 2026-12-16 values (236.13 MPa, 52.00 GPa, 1501 bonds) came from the -march=native build, whose
# compiler fused multiply-adds; the portable build without contraction rounds differently, and this small,
# chaotic sample moves by 4 % in peak (one seed's draw, well inside the seed scatter).
# 2026-12-17 (later): the test keeps its particles in spatial order (re-sorted at a list rebuild once 5 % of
# them are out of order; here 4 times), which changes the summation order: peak 246.548 -> 246.589 MPa
# (+0.017 %), E 51.433 -> 51.451 GPa; particles, bonds and the strain at peak unchanged.
# 2026-12-21 (issue 25): the genesis without holes (floaters grown, never removed; the jammed-packing servo; the
# relative recipe) and the limestone recalibrated for it (E* = Ebar = 39.73 GPa, strengths 157.6 +- 38.3 MPa);
# crack_initiation_stress_mpa is now sigma_ci (1 % of the cracks at the peak), the first break is
# first_bond_break_stress_mpa (the expansion capped at an area fraction of 0.86, which this 750-disk draw exceeds). Before: peak 246.589 MPa, E 51.451 GPa, 748 disks, 1502 bonds, first break 77.09 MPa.
# 2026-12-22 (issue 26): the tolerances are now 1e-9 (relative): the portable build gives the same bits on every
# machine, thread count and backend, and this small sample is chaotic, so a 1 % change of a law moves a figure
# by an amount of either sign that a loose band can miss. Measured (pcc_lab biaxial, the command above, one
# key +1 %): bond tensile strength -> peak -1.13 %, E +0.23 %; bond shear strength -> peak -0.44 %, nu -0.53 %;
# bond modulus -> E +0.58 %; contact modulus -> peak -2.37 %, sigma_ci +6.35 %; friction -> peak +0.12 %,
# nu -0.16 %: the former 0.5 %/1 % tolerances missed the shear strength and the friction. A change of the
# summation order (a refactor of the engine) moves these figures too: regenerate them once and say so here.
figures:
  peak_axial_stress_mpa: {value: 233.36642065842923, rel_tol: 1.0e-9}
  youngs_modulus_gpa: {value: 52.844755007162895, rel_tol: 1.0e-9}
  poisson_ratio: {value: 0.22731521943224772, rel_tol: 1.0e-9}
  particles: {value: 749, rel_tol: 0}
  bonds: {value: 1543, rel_tol: 0}
  crack_initiation_stress_mpa: {value: 142.18444542859095, rel_tol: 1.0e-9}
  first_bond_break_stress_mpa: {value: 101.94194310667073, rel_tol: 1.0e-9}
  axial_strain_at_peak: {value: 0.004480053319450253, rel_tol: 1.0e-9}
