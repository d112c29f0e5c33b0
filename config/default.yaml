# pcc_lab configuration: every key, its unit and its default (SI units throughout).
# The defaults are THE limestone of this project: the paper's Table 3 micro parameters calibrated in this
# engine to the lab's Table 4 (peak 230.32 MPa, E 55.45 GPa, nu 0.23 at 10 MPa) at the default resolution
# (sample.rmin 0.27 mm, ~10 000 disks; Table 3's "1.5e-2 mm" is read as 0.15 mm, docs/model.md section 4)
# and loading rate (1.25 /s: halving it changes peak and E < 1 %, intact and flawed), by
#   pcc_lab calibrate --seeds 5 --max-iter 6 --workers 2   (2026-12-21, after the genesis of issue 25; log
#   docs/calibration_run.json): seeds 1-5 give peak 232.77 +- 5.53 MPa (+1.1 %), E 55.36 +- 0.75 GPa (-0.2 %),
#   nu 0.228 (-0.002): within 3 % / 3 % / 0.03 of Table 4. (Before issue 25: E* = Ebar = 43.88 GPa, bond
#   strengths 189 +- 46 MPa on the genesis that removed floaters and left holes.)
# Other rocks: config/materials/. Table 3 as printed: config/materials/table3_pfc2d.yaml.
# Regenerate with: pcc_lab config > config/default.yaml   (test_config checks they agree)
# Override any key on the command line: pcc_lab biaxial --set test.confining_stress=5e6
seed: 1                            # [-] random seed (sample, bond strengths; >= 0) (default 1)

sample:
  width: 0.05                      # [m] sample width (lateral, x) (default 0.05)
  height: 0.1                      # [m] sample height (axial, y) (default 0.1)
  thickness: 1                     # [m] disk thickness t (PFC2D convention t = 1 m) (default 1)
  rmin: 0.00027                    # [m] minimum particle radius Rmin (~10 000 disks; Table 3's 1.5e-2 mm is read as 0.15 mm, ~33 000, docs/model.md section 4) (default 0.00027)
  radius_ratio: 1.66               # [-] Rmax/Rmin, radii uniform in [Rmin, ratio*Rmin] (Table 3) (default 1.66)
  density: 2650                    # [kg/m^3] particle density (Table 3) (default 2650)
  shape: rectangle                 # [-] specimen shape: rectangle (width x height; biaxial, ucs, direct_tension) or disc (a Brazilian disc of `diameter`, carved from a square genesis of that side, lab/specimen.hpp) (default rectangle)
  diameter: 0.05                   # [m] disc diameter D (shape: disc; ISRM 1978 Brazilian: 54 mm core, D = 2 x thickness in the real test) (default 0.05)
  loading_angle: 0.3490658503988659 # [rad] shape: disc: the disc is flattened where the platens load it, each flat spanning this angle 2 alpha of the circle (20 deg: a contact arc like that of the ISRM curved jaws, spreading the platen load; the flattened Brazilian disc of Wang et al. 2004; 0: a round disc) (default 0.3490658503988659)

material:
  contact_modulus: 39725123115.56614 # [Pa] ball-ball contact modulus E*, kn = 2*min(R)*t*E*/(R1+R2) (calibrated; Table 3: 35 GPa) (default 39725123115.56614)
  stiffness_ratio: 1.715299377735894 # [-] contact stiffness ratio kn/ks (calibrated; Table 3: 1) (default 1.715299377735894)
  friction: 0.5                    # [-] ball-ball friction coefficient mu (Table 3) (default 0.5)
  wall_modulus: 3.5e+10            # [Pa] ball-wall contact modulus, kn = 2*t*E_w (L = R) (default 3.5e+10)
  wall_friction: 0                 # [-] ball-wall friction coefficient (frictionless platens) (default 0)
  bond_radius_multiplier: 1        # [-] parallel-bond radius multiplier lambda, Rbar = lambda*min(R1,R2) (Table 3) (default 1)
  bond_modulus: 39725123115.56614  # [Pa] parallel-bond modulus Ebar, kbar_n = Ebar/(R1+R2) (calibrated; Table 3: 35 GPa) (default 39725123115.56614)
  bond_stiffness_ratio: 1.715299377735894 # [-] parallel-bond stiffness ratio kbar_n/kbar_s (calibrated; Table 3: 1) (default 1.715299377735894)
  bond_normal_strength_mean: 157636791.84124082 # [Pa] parallel-bond tensile strength mean (calibrated; Table 3: 185 MPa) (default 157636791.84124082)
  bond_normal_strength_std: 38344084.50192345 # [Pa] parallel-bond tensile strength std (calibrated; Table 3: 45 MPa) (default 38344084.50192345)
  bond_shear_strength_mean: 157636791.84124082 # [Pa] parallel-bond shear strength mean (calibrated; Table 3: 185 MPa) (default 157636791.84124082)
  bond_shear_strength_std: 38344084.50192345 # [Pa] parallel-bond shear strength std (calibrated; Table 3: 45 MPa) (default 38344084.50192345)
  strength_truncation_sigmas: 0    # [-] bond strengths drawn from the normal truncated at mean +- this many std (0: truncated at 0 only) (default 0)

genesis:
  target_porosity: 0.15            # [-] 2D porosity that sets the particle count; the walls then servo the packing to isotropic_stress (default 0.15)
  initial_radius_factor: 0.5       # [-] particles are placed at this fraction of their radius, then grown (default 0.5)
  expansion_steps: 0               # [steps] steps over which radii grow to full size (0: expansion_cycles_per_diameter x the sample's larger side in mean diameters) (default 0)
  expansion_cycles_per_diameter: 30 # [-] expansion cycles per mean particle diameter of the sample's larger side (expansion_steps = 0) (default 30)
  isotropic_stress: 0              # [Pa] isotropic stress installed by the radius and wall servo before bonding (0: isotropic_stress_ratio x material.contact_modulus) (default 0)
  isotropic_stress_ratio: 2.28e-05 # [-] isotropic stress before bonding as a fraction of the contact modulus E* (an overlap strain of about 2e-5; 0.91 MPa for the default limestone) (isotropic_stress = 0) (default 2.28e-05)
  stress_tolerance: 0.1            # [-] relative tolerance on the isotropic stress (default 0.1)
  max_steps: 0                     # [steps] step limit for each isotropic-stress installation (0: max_cycles_per_diameter x the sample's larger side in mean diameters) (default 0)
  max_cycles_per_diameter: 430     # [-] isotropic-stress cycle limit per mean particle diameter of the sample's larger side (max_steps = 0) (default 430)
  wall_velocity: 0                 # [m/s] speed limit of the genesis walls' servo (0: wall_speed_ratio target overlaps per time step) (default 0)
  wall_speed_ratio: 20             # [-] genesis wall speed limit in target overlaps (isotropic stress / E* x Rmin) per time step (about 5 m/s for the default limestone) (wall_velocity = 0) (default 20)
  friction: 0                      # [-] friction during packing (0 gives a dense packing) (default 0)
  min_contacts: 3                  # [-] floaters (fewer neighbours within the bond gap than this) are grown and the stress re-installed, up to 5 passes; those left stay in place as rattlers (never removed: no holes) (default 3)
  bond_gap: 0.05                   # [-] bonds on pairs with gap <= bond_gap*Rmin (contacts and near-contacts); floaters counted alike (default 0.05)
  relax_stress: 0                  # [Pa] wall stress held while the bonded sample relaxes (0: relax_stress_ratio x the isotropic stress) (default 0)
  relax_stress_ratio: 0.1          # [-] relaxation wall stress as a fraction of the isotropic stress (relax_stress = 0) (default 0.1)
  relax_steps: 0                   # [steps] relaxation steps after bond installation (0: relax_cycles_per_diameter x the sample's larger side in mean diameters) (default 0)
  relax_cycles_per_diameter: 15    # [-] relaxation cycles per mean particle diameter of the sample's larger side (relax_steps = 0) (default 15)
  keep_failed: false               # [-] keep a sample that misses a quality tolerance, marked converged: false, instead of refusing it (pcc_lab --force) (default false)

simulation:
  damping: 0.7                     # [-] Cundall local damping coefficient alpha (default 0.7)
  timestep_safety: 0.8             # [-] safety factor on the critical time step sqrt(m/k) (default 0.8)
  timestep: 0                      # [s] forced time step (0: automatic from masses and stiffnesses) (default 0)
  density_scaling: false           # [-] scale masses so every particle has the same critical step (default false)
  density_scaling_factor: 4        # [-] density_scaling: the time step is this multiple of the unscaled critical step; masses are raised to suit (only ever increased) (default 4)
  skin: 0.3                        # [-] Verlet skin as a fraction of Rmin; list rebuilt when a particle moved skin/2 (default 0.3)
  threads: 0                       # [-] OpenMP threads (0: all cores); results do not depend on it (bit-identical on 1 or N threads) (default 0)
  blocks: 0                        # [-] particle blocks of the force loops (0: automatic, the largest power of two <= N/4096, at most 16); the summation order, and so the result, depends on it; at most this many threads work at once (default 0)
  backend: auto                    # [-] engine backend of the force loops: auto (the widest this CPU runs), scalar, avx2 or avx512; all give bit-identical results (default auto)
  check_interval: 50               # [steps] interval of the numerical blow-up check (NaN, runaway motion) (default 50)
  max_cycles: 2.0e+08              # [cycles] refuse a test whose estimated cycles (confinement + loading to test.max_axial_strain at the sample's time step) exceed this (0: no limit; pcc_lab --force) (default 2.0e+08)
  max_memory: 8.0e+09              # [B] refuse a sample whose estimated memory (particles from the geometry x 1200 B) exceeds this (0: no limit; pcc_lab --force) (default 8.0e+09)

test:
  type: biaxial                    # [-] test type (docs/model.md "Test types"): biaxial (the paper's: confined compression), ucs (uniaxial compression, ISRM 1979), brazilian (diametral compression of a disc, ISRM 1978), direct_tension (pulled by bonded grips, ISRM 1978) (default biaxial)
  confining_stress: 1.0e+07        # [Pa] confining (lateral) stress of the biaxial test (ucs, brazilian, direct_tension: 0) (default 1.0e+07)
  grip_fraction: 0.1               # [-] direct_tension: each grip is the end layer of particles within this fraction of the height from a platen; grips are rigid (infinite mass) and move apart at rate*H/2 each (default 0.1)
  servo_gain: 0.5                  # [-] servo relaxation factor alpha_s, G = alpha_s/(K_wall*dt) (default 0.5)
  servo_max_velocity: 0            # [m/s] speed limit of the servo-controlled lateral walls (0: automatic, servo_speed_factor x the platen speed rate*H, at least 0.05 m/s) (default 0)
  servo_feed_forward: 1            # [-] lateral servo during loading: weight of the feed-forward term (the mean velocity of the particles touching the wall) (default 1)
  servo_integral: 0                # [-] integral gain of the lateral servo during loading, per cycle, relative to the proportional gain (0: proportional only) (default 0)
  servo_speed_factor: 20           # [-] automatic lateral-wall speed limit as a multiple of the platen closing speed rate*H (servo_max_velocity = 0) (default 20)
  confine_tolerance: 0.005         # [-] relative stress tolerance to end confinement (default 0.005)
  confine_max_steps: 100000        # [steps] step limit of the confinement phase (default 100000)
  release_steps: 20000             # [steps] a confining stress below the sample's initial wall stress (e.g. 0, uniaxial) is approached linearly over this many steps, then held: the genesis stress is released quasi-statically (default 20000)
  axial_strain_rate: 1.25          # [1/s] platen strain rate (numerical, quasi-static: halving it changes peak and E < 1 %, intact and flawed; platens move at rate*H/2 each) (default 1.25)
  peak_min_cracks: 10              # [-] the post-peak stop is armed only after this many load-induced cracks (a drop before them is a start-up transient); a test that stops with fewer is flagged in warnings: no failure strength (default 10)
  stop_at_fraction_of_peak: 0.5    # [-] stop when the axial stress falls below this fraction of its peak (residual branch; old name test.stop_peak_fraction) (default 0.5)
  max_axial_strain: 0.02           # [-] stop at this axial strain (default 0.02)
  record_strain_interval: 2.0e-05  # [-] axial strain between two stress-strain samples (default 2.0e-05)
  onset_crack_fraction: 0.01       # [-] crack-initiation stress sigma_ci: the axial stress at which the load-induced cracks reach this fraction of those at the peak (at least 2 cracks); the first break is first_bond_break_stress_mpa (docs/model.md section 6) (default 0.01)
  modulus_fraction: 0.5            # [-] E and nu are read around this fraction of peak deviatoric stress (default 0.5)
  modulus_window: 0.1              # [-] half-width (fraction of peak) of the regression window for E and nu (default 0.1)

corrosion:
  solution: air                    # [-] air (no corrosion), pH3, pH5, pH7, distilled_water (Table 6, corrected) or custom (default air)
  days: 0                          # [d] immersion time t of Eq. 9 (days: the paper's unit; 0-3650) (default 0)
  increments: 10                   # [-] corrosion runs in this many damage increments, re-equilibrating after each (default 10)
  relax_steps: 1000                # [steps] mechanical re-equilibration cycles after each increment (default 1000)
  confining_stress: 0              # [Pa] wall stress held during corrosion (0: stress-free immersion, as in the paper) (default 0)
  bond_force: scale                # [-] a corroding bond's stored force and moment: scale (with A_c/A and I_c/I, the paper's Sec. 3.3.2: the force is reduced with the bond) or keep (default scale)
  custom_b1: 0                     # [1/d^2] Eq. 9 b1 for solution: custom (default 0)
  custom_b2: 0                     # [1/d] Eq. 9 b2 for solution: custom (default 0)
  custom_c: 0                      # [-] Eq. 9 c for solution: custom (default 0)
  model: uniform                   # [-] uniform (the paper's: every bond at D_p(t) of Eq. 9 at once) or front (the solution diffuses in from the exposed faces with first-order consumption; each bond's damage follows its local exposure, pcc/front.hpp, docs/model.md "Corrosion front") (default uniform)
  exposed_faces: all               # [-] model front: faces the bath touches: all (an immersed cylinder, cut through its axis: the 2D sample), lateral (ends sealed) or top_bottom (side sealed) (default all)
  front_diffusivity: 0             # [m^2/s] model front: effective diffusivity D of the solution in the pore space (0: the solution's value fitted to Eq. 9 on the reference sample, pcc/front.cpp) (default 0)
  front_cell_size: 0.00125         # [m] model front: cell size of the transport grid (the reference fit uses the same) (default 0.00125)
  front_reference_width: 0.05      # [m] model front: width of the sample Eq. 9 was measured on (the paper's 50 x 100 mm cores); the local rate factor is fitted on it (default 0.05)
  front_reference_height: 0.1      # [m] model front: height of that reference sample (default 0.1)
  axial_stress: 0                  # [Pa] axial (platen) stress held during corrosion (0: the confining_stress on all four walls; > 0: corrosion under load, the strain against simulated time recorded, failure ends it with time_to_failure_days) (default 0)
  axial_stress_ratio: 0            # [-] corrosion under load as a fraction of the sample's measured peak deviatoric stress at corrosion.confining_stress (> 0: measured first on a copy of the sample; overrides axial_stress) (default 0)

creep:
  stress_ratio: 0.8                # [-] creep test: held deviatoric stress as a fraction R of the sample's peak deviatoric stress at test.confining_stress (default 0.8)
  beta1: 1.0e-16                   # [m/s] PSC rate constant beta1: a bond's diameter shrinks at beta1 exp(beta2 sigma/sigma_c) (Potyondy 2007; this lab's value, chosen for days to failure at R 0.8-0.9: docs/model.md "Stress corrosion") (default 1.0e-16)
  beta2: 20                        # [-] PSC stress sensitivity beta2 (default 20)
  activation_ratio: 0.4            # [-] PSC activation stress sigma_a as a fraction of the bond's tensile strength sigma_c: below it a bond does not corrode (default 0.4)
  air_rate_factor: 1               # [-] PSC rate factor in air (humid lab air, the environment of the PSC law); a bath multiplies beta1 by b2_s / b2_water (its initial Eq. 9 rate over distilled water's) (default 1)
  max_days: 365                    # [d] creep and corrosion under load: end the hold after this simulated time (no failure: time_to_failure_days null) (default 365)
  step_fraction: 0.1               # [-] chemical step: this fraction of the smallest frozen-force time to failure of a corroding bond (psc.fis's estimate; 0.1 reaches the closed-form time to failure of a single bond within 1 %) (default 0.1)
  max_damage_step: 0.02            # [-] chemical step: largest damage increment of any bond in one step (Eq. 9 and PSC together) (default 0.02)
  equilibrium_ratio: 0.0001        # [-] mechanical equilibrium after a chemical step: max unbalanced force / max contact force below this (PFC's solve ratio) (default 0.0001)
  max_equilibrium_cycles: 50000    # [steps] equilibrium not regained within this many cycles: the sample is failing (tertiary creep), the test ends with time_to_failure (default 50000)
  failure_strain: 0.005            # [-] creep strain (axial, since the start of the hold) that also counts as failure (default 0.005)
  max_steps: 20000                 # [-] limit on the chemical steps of one hold (default 20000)
  bond_force: keep                 # [-] a stress-corroding bond's stored force and moment: keep (the load it carries stays while its section shrinks: the frozen-force assumption of the closed-form time to failure) or scale (with the section, as corrosion.bond_force; the next equilibrium restores what the load path demands) (default keep)

probe:
  nmr_offset: 0.049587086570976914 # [-] virtual NMR probe calibration: NMR porosity = nmr_offset + nmr_gain x DEM void fraction (fitted on intact and pH3 60 d of Table 2, docs/nmr.md) (default 0.049587086570976914)
  nmr_gain: 0.21680142991553875    # [-] virtual NMR probe calibration gain (see nmr_offset; 1 and offset 0 give the raw DEM void fraction) (default 0.21680142991553875)
  profile_bins: 10                 # [-] bins of the probe's profile from the exposed faces inwards (depth from the nearest exposed face) (default 10)
  map_cells: 40                    # [-] cells across the width of the probe's MRI-like map (damage and void fraction per cell) (default 40)

output:
  progress: true                   # [-] print a progress line on stderr during long runs (default true)
  progress_seconds: 2              # [s] wall-clock interval between progress lines (default 2)
