# Regression figures of test_specimen Specimen.TestTypeGoldens: the small samples of test/small_sample.hpp
# (Rmin 0.4 mm, 5 /s, one thread, seed 1, the calibrated limestone of config/default.yaml): ucs and tension on
# the 20 x 40 mm rectangle, brazilian on a 30 mm disc. Produced 2026-12-22 (issue 27) by the CLI:
#   pcc_lab ucs --set sample.width=0.02 --set sample.height=0.04 --set sample.rmin=0.4e-3 \
#       --set test.axial_strain_rate=5 --threads 1 --quiet --seed 1
#   pcc_lab tension (the same), pcc_lab brazilian --set sample.diameter=0.03 --set sample.rmin=0.4e-3 ...
# rel_tol 1e-9: every backend and thread count gives these bits; a 1 % change of a law moves them by far more.
tests:
  ucs:
    ucs_mpa: {value: 193.86744448063865, rel_tol: 1.0e-9}
    youngs_modulus_gpa: {value: 52.608708530548526, rel_tol: 1.0e-9}
    poisson_ratio: {value: 0.3437889570090604, rel_tol: 1.0e-9}
    tensile_cracks: {value: 101, rel_tol: 1.0e-9}
    shear_cracks: {value: 19, rel_tol: 1.0e-9}
    particles: {value: 749, rel_tol: 1.0e-9}
    bonds: {value: 1543, rel_tol: 1.0e-9}
  brazilian:
    tensile_strength_mpa: {value: 46.698282359311406, rel_tol: 1.0e-9}
    peak_axial_stress_mpa: {value: 73.35349039763727, rel_tol: 1.0e-9}
    tensile_cracks: {value: 163, rel_tol: 1.0e-9}
    shear_cracks: {value: 23, rel_tol: 1.0e-9}
    particles: {value: 614, rel_tol: 1.0e-9}
    bonds: {value: 1279, rel_tol: 1.0e-9}
  tension:
    tensile_strength_mpa: {value: 52.6979085136655, rel_tol: 1.0e-9}
    youngs_modulus_gpa: {value: 40.47331632642388, rel_tol: 1.0e-9}
    tensile_cracks: {value: 38, rel_tol: 1.0e-9}
    shear_cracks: {value: 0, rel_tol: 1.0e-9}
    particles: {value: 749, rel_tol: 1.0e-9}
    bonds: {value: 1543, rel_tol: 1.0e-9}
