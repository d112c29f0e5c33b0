# pcc_lab load-frame test protocol (read by nodes/load_frame_node.py, parameter ~protocol).
# Every key, its unit and its default. SI units (Pa, m, 1/s) except days. Any key can be overridden by a
# private parameter of load_frame_node with the same name (e.g. _confining_stress:=5e6, or
# <param name="solution" value="pH3"/> in a launch file). 0 / '' means "keep pcc_sim_node's config value"
# (pcc_sim_node's ~config YAML and ~overrides) where noted.
#
# Sequence: load_sample (if sample_file) or generate_sample (if generate; a disc for test_type brazilian)
# -> create_flaws (if flaws_layout) -> corrode (if solution != air and days > 0) -> set_test_type ->
# set_confinement (0 unless biaxial) -> start_loading at once -> watch lab_status until done -> get_summary;
# with creep_stress_ratio > 0: set_test_type -> creep_test (blocking) instead of confinement and loading.

# ---- the test (docs/model.md "Test types")
test_type: biaxial           # [-] biaxial (confined compression, the paper's), ucs (uniaxial compression, ISRM 1979), brazilian (a disc, ISRM 1978) or direct_tension (rigid grips, ISRM 1978); all but biaxial run unconfined (confining_stress is not used) (default biaxial)
diameter: 0.0                # [m] test_type brazilian: disc diameter (0: sim config sample.diameter, 0.05) (default 0)

# ---- sample preparation
generate: true               # [-] build a new sample with generate_sample (false: test the sample already in the sim node) (default true)
sample_file: ''              # [-] HDF5 sample to load with load_sample instead of generating one ('' = generate) (default '')
seed: -1                     # [-] genesis random seed (< 0: the sim node's seed, i.e. its ~seed or config seed) (default -1)
width: 0.0                   # [m] sample width (0: sim config sample.width, 0.05) (default 0)
height: 0.0                  # [m] sample height (0: sim config sample.height, 0.1) (default 0)
rmin: 0.0                    # [m] resolution, minimum particle radius (0: sim config sample.rmin, 0.00027) (default 0)
material_file: ''            # [-] YAML config file with the material keys used for genesis ('' = the sim node's config) (default '')
flaws_layout: ''             # [-] named flaw layout: two_flaw_beta<deg>, three_flaw_beta<deg> (e.g. two_flaw_beta45); '' = no flaws (default '')
flaw_aperture: 0.0           # [m] flaw aperture (0: one particle diameter) (default 0)

# ---- chemical corrosion (paper Eq. 7-10, Table 6 kinetics)
solution: air                # [-] air (no corrosion), pH3, pH5, pH7, distilled_water or custom (default air)
days: 0.0                    # [d] immersion time; 0 = no corrosion (default 0)
corrosion_increments: 0      # [-] damage increments (<= 0: sim config corrosion.increments, 10) (default 0)
corrode_under_load: false    # [-] hold the walls at corrosion_stress during corrosion (false: stress-free immersion, as in the paper) (default false)
corrosion_stress: 0.0        # [Pa] wall stress during corrosion when corrode_under_load (0: confining_stress) (default 0)
corrosion_b1: 0.0            # [1/d^2] Eq. 9 coefficient b1, for solution: custom only (default 0)
corrosion_b2: 0.0            # [1/d] Eq. 9 coefficient b2, for solution: custom only (default 0)
corrosion_c: 0.0             # [-] Eq. 9 coefficient c, for solution: custom only (default 0)
corrosion_model: ''          # [-] uniform (every bond at Eq. 9's D_p) or front (the solution diffuses in from the exposed faces, docs/model.md 5b) ('' = sim config corrosion.model, uniform) (default '')
exposed_faces: ''            # [-] corrosion_model front: all (an immersed cylinder), lateral or top_bottom ('' = sim config, all) (default '')
corrosion_axial_stress: 0.0  # [Pa] > 0: corrosion under load, the platens held at this stress in simulated time (strain vs days on the topic creep; time_to_failure_days in the record) (default 0)

# ---- time under load (docs/model.md 5b): a creep test instead of the strength test
creep_stress_ratio: 0.0      # [-] > 0: a stress-corrosion creep test (creep_test) holding this fraction of the peak deviatoric stress, in [0.05, 0.99]; test_type biaxial (at confining_stress) or ucs; 0 = the strength test (default 0)
creep_max_days: 0.0          # [d] end of the hold without failure (0: sim config creep.max_days, 365) (default 0)
creep_peak: 0.0              # [Pa] the reference peak deviatoric stress (0: measured first on a copy of the sample) (default 0)

# ---- the loading (every test type) and the confinement (biaxial)
confining_stress: 1.0e+7     # [Pa] test_type biaxial: confining (lateral) stress; all four walls are servoed to it first (the former key confining_pressure is a deprecated alias) (default 1e7 = 10 MPa)
axial_strain_rate: 0.0       # [1/s] platen strain rate (0: sim config test.axial_strain_rate, 1.25) (default 0)
stop_peak_fraction: 0.0      # [-] stop when the axial stress drops below this fraction of the peak, in [0, 1) (0: sim config, test.stop_at_fraction_of_peak = 0.5) (default 0)
max_axial_strain: 0.0        # [-] stop at this axial strain, in [0, 0.5) (0: sim config test.max_axial_strain, 0.02) (default 0)
