# pcc_lab calibrated micro parameters (pcc_lab calibrate, 3 seeds, 2 iterations, converged: yes)
# targets: Table 4 lab values at 10 MPa: peak 230.32 MPa, E 55.45 GPa, nu 0.23
# at test.axial_strain_rate = 1.25 /s, quasi-static for flawed samples (docs/results/rate_check.md); made by
#   pcc_lab calibrate --config config/limestone_calibrated.yaml --set test.axial_strain_rate=1.25 --seeds 3 --max-iter 6 --threads 2
# iteration 2: peak 234.73 MPa, E 56.95 GPa, nu 0.236 (3 seeds; log docs/calibration_run_slow.json). Used by the Table 7 campaign.
seed: 1                            # [-] random seed (sample, bond strengths) (default 1)

sample:
  width: 0.05                      # [m] sample width (lateral, x) (default 0.05)
  height: 0.1                      # [m] sample height (axial, y) (default 0.1)
  thickness: 1                     # [m] disk thickness t (PFC2D convention t = 1 m) (default 1)
  rmin: 0.00027                    # [m] minimum particle radius Rmin (Table 3: 1.5e-5 m is ~3.3 M disks; 0.27 mm gives ~10 000) (default 0.00027)
  radius_ratio: 1.66               # [-] Rmax/Rmin, radii uniform in [Rmin, ratio*Rmin] (Table 3) (default 1.66)
  density: 2650                    # [kg/m^3] particle density (Table 3) (default 2650)

material:
  contact_modulus: 45528280511.57871 # [Pa] ball-ball contact modulus E*, kn = 2*min(R)*t*E*/(R1+R2) (Table 3) (default 3.5e+10)
  stiffness_ratio: 1.839848945034223 # [-] contact stiffness ratio kn/ks (Table 3) (default 1)
  friction: 0.5                    # [-] ball-ball friction coefficient mu (Table 3) (default 0.5)
  wall_modulus: 3.5e+10            # [Pa] ball-wall contact modulus, kn = 2*t*E_w (L = R) (default 3.5e+10)
  wall_friction: 0                 # [-] ball-wall friction coefficient (frictionless platens) (default 0)
  bond_radius_multiplier: 1        # [-] parallel-bond radius multiplier lambda, Rbar = lambda*min(R1,R2) (Table 3) (default 1)
  bond_modulus: 45528280511.57871  # [Pa] parallel-bond modulus Ebar, kbar_n = Ebar/(R1+R2) (Table 3) (default 3.5e+10)
  bond_stiffness_ratio: 1.839848945034223 # [-] parallel-bond stiffness ratio kbar_n/kbar_s (Table 3 '1') (default 1)
  bond_normal_strength_mean: 169984071.09723115 # [Pa] parallel-bond tensile strength mean (Table 3) (default 1.85e+08)
  bond_normal_strength_std: 41347476.75338056 # [Pa] parallel-bond tensile strength std (Table 3) (default 4.5e+07)
  bond_shear_strength_mean: 169984071.09723115 # [Pa] parallel-bond shear strength mean (Table 3) (default 1.85e+08)
  bond_shear_strength_std: 41347476.75338056 # [Pa] parallel-bond shear strength std (Table 3) (default 4.5e+07)

genesis:
  target_porosity: 0.15            # [-] 2D porosity that sets the particle count; the walls then servo the packing to isotropic_stress (default 0.15)
  initial_radius_factor: 0.5       # [-] particles are placed at this fraction of their radius, then grown (default 0.5)
  expansion_steps: 4000            # [steps] steps over which radii grow to full size (default 4000)
  isotropic_stress: 1.0e+06        # [Pa] isotropic stress installed by the wall servo before bonding (small against the 10 MPa confinement) (default 1.0e+06)
  stress_tolerance: 0.1            # [-] relative tolerance on the isotropic stress (default 0.1)
  max_steps: 60000                 # [steps] step limit for each isotropic-stress installation (default 60000)
  wall_velocity: 5                 # [m/s] speed limit of the genesis walls' servo (default 5)
  friction: 0                      # [-] friction during packing (0 gives a dense packing) (default 0)
  min_contacts: 3                  # [-] floaters (fewer neighbours within the bond gap than this) are removed (default 3)
  bond_gap: 0.05                   # [-] bonds on pairs with gap <= bond_gap*Rmin (contacts and near-contacts); floaters counted alike (default 0.05)
  relax_stress: 100000             # [Pa] wall stress held while the bonded sample relaxes (default 100000)
  relax_steps: 2000                # [steps] relaxation steps after bond installation (default 2000)

simulation:
  damping: 0.7                     # [-] Cundall local damping coefficient alpha (default 0.7)
  timestep_safety: 0.8             # [-] safety factor on the critical time step sqrt(m/k) (default 0.8)
  timestep: 0                      # [s] forced time step (0: automatic from masses and stiffnesses) (default 0)
  density_scaling: false           # [-] scale masses so every particle has the same critical step (default false)
  skin: 0.3                        # [-] Verlet skin as a fraction of Rmin; list rebuilt when a particle moved skin/2 (default 0.3)
  threads: 2                       # [-] OpenMP threads (0: all cores); a seed gives bit-identical results for a given count (default 0)
  check_interval: 50               # [steps] interval of the numerical blow-up check (NaN, runaway motion) (default 50)

test:
  confining_stress: 1.0e+07        # [Pa] confining (lateral) stress of the biaxial test (default 1.0e+07)
  servo_gain: 0.5                  # [-] servo relaxation factor alpha_s, G = alpha_s/(K_wall*dt) (default 0.5)
  servo_max_velocity: 0.5          # [m/s] speed limit of servo-controlled walls (default 0.5)
  confine_tolerance: 0.005         # [-] relative stress tolerance to end confinement (default 0.005)
  confine_max_steps: 100000        # [steps] step limit of the confinement phase (default 100000)
  axial_strain_rate: 1.25          # [1/s] platen strain rate (numerical, quasi-static; platens move at rate*H/2 each) (default 5)
  stop_peak_fraction: 0.8          # [-] stop when axial stress falls below this fraction of its peak (default 0.8)
  max_axial_strain: 0.02           # [-] stop at this axial strain (default 0.02)
  record_strain_interval: 2.0e-05  # [-] axial strain between two stress-strain samples (default 2.0e-05)
  modulus_fraction: 0.5            # [-] E and nu are read around this fraction of peak deviatoric stress (default 0.5)
  modulus_window: 0.1              # [-] half-width (fraction of peak) of the regression window for E and nu (default 0.1)

corrosion:
  solution: air                    # [-] air (no corrosion), pH3, pH5, pH7, distilled_water (Table 6, corrected) or custom (default air)
  days: 0                          # [d] immersion time t of Eq. 9 (days: the paper's unit) (default 0)
  increments: 10                   # [-] corrosion runs in this many damage increments, re-equilibrating after each (default 10)
  relax_steps: 1000                # [steps] mechanical re-equilibration cycles after each increment (default 1000)
  confining_stress: 0              # [Pa] wall stress held during corrosion (0: stress-free immersion, as in the paper) (default 0)
  custom_b1: 0                     # [1/d^2] Eq. 9 b1 for solution: custom (default 0)
  custom_b2: 0                     # [1/d] Eq. 9 b2 for solution: custom (default 0)
  custom_c: 0                      # [-] Eq. 9 c for solution: custom (default 0)

output:
  progress: true                   # [-] print a progress line on stderr during long runs (default true)
  progress_seconds: 2              # [s] wall-clock interval between progress lines (default 2)
