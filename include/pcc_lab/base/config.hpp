// pcc_lab core: configuration (ROS-free).
// Every key, its unit and default is declared once in the X-macro tables below (the defaults are the
// calibrated limestone: Table 4 targets at Rmin 0.27 mm and 1.25 /s, docs/calibration_run.json); the shipped
// config/default.yaml documents the same keys (test_config checks that the two agree).
// All values are SI (m, kg, s, Pa, rad) inside the program.
#pragma once
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace pcc {

/// Error in user input (config, CLI, sample file). The message names the offending field.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// X(type, name, default, unit, doc)
#define PCC_SAMPLE_KEYS(X)                                                                      \
  X(double, width, 0.05, "m", "sample width (lateral, x)")                                       \
  X(double, height, 0.10, "m", "sample height (axial, y)")                                       \
  X(double, thickness, 1.0, "m", "disk thickness t (PFC2D convention t = 1 m)")                  \
  X(double, rmin, 0.27e-3, "m", "minimum particle radius Rmin (~10 000 disks; Table 3's 1.5e-2 mm is read as 0.15 mm, ~33 000, docs/model.md section 4)") \
  X(double, radius_ratio, 1.66, "-", "Rmax/Rmin, radii uniform in [Rmin, ratio*Rmin] (Table 3)")  \
  X(double, density, 2650.0, "kg/m^3", "particle density (Table 3)")                             \
  X(std::string, shape, "rectangle", "-", "specimen shape: rectangle (width x height; biaxial, ucs, direct_tension) or disc (a Brazilian disc of `diameter`, carved from a square genesis of that side, lab/specimen.hpp)") \
  X(double, diameter, 0.05, "m", "disc diameter D (shape: disc; ISRM 1978 Brazilian: 54 mm core, D = 2 x thickness in the real test)") \
  X(double, loading_angle, 0.3490658503988659, "rad", "shape: disc: the disc is flattened where the platens load it, each flat spanning this angle 2 alpha of the circle (20 deg: a contact arc like that of the ISRM curved jaws, spreading the platen load; the flattened Brazilian disc of Wang et al. 2004; 0: a round disc)")

#define PCC_MATERIAL_KEYS(X)                                                                    \
  X(double, contact_modulus, 39725123115.56614, "Pa", "ball-ball contact modulus E*, kn = 2*min(R)*t*E*/(R1+R2) (calibrated; Table 3: 35 GPa)") \
  X(double, stiffness_ratio, 1.715299377735894, "-", "contact stiffness ratio kn/ks (calibrated; Table 3: 1)")                \
  X(double, friction, 0.5, "-", "ball-ball friction coefficient mu (Table 3)")                   \
  X(double, wall_modulus, 35e9, "Pa", "ball-wall contact modulus, kn = 2*t*E_w (L = R)")         \
  X(double, wall_friction, 0.0, "-", "ball-wall friction coefficient (frictionless platens)")   \
  X(double, bond_radius_multiplier, 1.0, "-", "parallel-bond radius multiplier lambda, Rbar = lambda*min(R1,R2) (Table 3)") \
  X(double, bond_modulus, 39725123115.56614, "Pa", "parallel-bond modulus Ebar, kbar_n = Ebar/(R1+R2) (calibrated; Table 3: 35 GPa)") \
  X(double, bond_stiffness_ratio, 1.715299377735894, "-", "parallel-bond stiffness ratio kbar_n/kbar_s (calibrated; Table 3: 1)") \
  X(double, bond_normal_strength_mean, 157636791.84124082, "Pa", "parallel-bond tensile strength mean (calibrated; Table 3: 185 MPa)") \
  X(double, bond_normal_strength_std, 38344084.50192345, "Pa", "parallel-bond tensile strength std (calibrated; Table 3: 45 MPa)") \
  X(double, bond_shear_strength_mean, 157636791.84124082, "Pa", "parallel-bond shear strength mean (calibrated; Table 3: 185 MPa)") \
  X(double, bond_shear_strength_std, 38344084.50192345, "Pa", "parallel-bond shear strength std (calibrated; Table 3: 45 MPa)") \
  X(double, strength_truncation_sigmas, 0.0, "-", "bond strengths drawn from the normal truncated at mean +- this many std (0: truncated at 0 only)")

// The genesis recipe is relative (docs/model.md "Genesis recipe"): stresses are fractions of the contact
// modulus, the walls' speed a fraction of Rmin per time step, cycle counts multiples of the sample's size in
// mean particle diameters; the absolute keys (isotropic_stress, wall_velocity, relax_stress, *_steps) are
// explicit overrides when > 0.
#define PCC_GENESIS_KEYS(X)                                                                     \
  X(double, target_porosity, 0.15, "-", "2D porosity that sets the particle count; the walls then servo the packing to isotropic_stress")         \
  X(double, initial_radius_factor, 0.5, "-", "particles are placed at this fraction of their radius, then grown") \
  X(int, expansion_steps, 0, "steps", "steps over which radii grow to full size (0: expansion_cycles_per_diameter x the sample's larger side in mean diameters)") \
  X(double, expansion_cycles_per_diameter, 30.0, "-", "expansion cycles per mean particle diameter of the sample's larger side (expansion_steps = 0)") \
  X(double, isotropic_stress, 0.0, "Pa", "isotropic stress installed by the radius and wall servo before bonding (0: isotropic_stress_ratio x material.contact_modulus)") \
  X(double, isotropic_stress_ratio, 2.28e-5, "-", "isotropic stress before bonding as a fraction of the contact modulus E* (an overlap strain of about 2e-5; 0.91 MPa for the default limestone) (isotropic_stress = 0)") \
  X(double, stress_tolerance, 0.1, "-", "relative tolerance on the isotropic stress")            \
  X(int, max_steps, 0, "steps", "step limit for each isotropic-stress installation (0: max_cycles_per_diameter x the sample's larger side in mean diameters)") \
  X(double, max_cycles_per_diameter, 430.0, "-", "isotropic-stress cycle limit per mean particle diameter of the sample's larger side (max_steps = 0)") \
  X(double, wall_velocity, 0.0, "m/s", "speed limit of the genesis walls' servo (0: wall_speed_ratio target overlaps per time step)") \
  X(double, wall_speed_ratio, 20.0, "-", "genesis wall speed limit in target overlaps (isotropic stress / E* x Rmin) per time step (about 5 m/s for the default limestone) (wall_velocity = 0)") \
  X(double, friction, 0.0, "-", "friction during packing (0 gives a dense packing)")             \
  X(int, min_contacts, 3, "-", "floaters (fewer neighbours within the bond gap than this) are grown and the stress re-installed, up to 5 passes; those left stay in place as rattlers (never removed: no holes)") \
  X(double, bond_gap, 0.05, "-", "bonds on pairs with gap <= bond_gap*Rmin (contacts and near-contacts); floaters counted alike") \
  X(double, relax_stress, 0.0, "Pa", "wall stress held while the bonded sample relaxes (0: relax_stress_ratio x the isotropic stress)") \
  X(double, relax_stress_ratio, 0.1, "-", "relaxation wall stress as a fraction of the isotropic stress (relax_stress = 0)") \
  X(int, relax_steps, 0, "steps", "relaxation steps after bond installation (0: relax_cycles_per_diameter x the sample's larger side in mean diameters)") \
  X(double, relax_cycles_per_diameter, 15.0, "-", "relaxation cycles per mean particle diameter of the sample's larger side (relax_steps = 0)") \
  X(bool, keep_failed, false, "-", "keep a sample that misses a quality tolerance, marked converged: false, instead of refusing it (pcc_lab --force)")

#define PCC_SIMULATION_KEYS(X)                                                                  \
  X(double, damping, 0.7, "-", "Cundall local damping coefficient alpha")                        \
  X(double, timestep_safety, 0.8, "-", "safety factor on the critical time step sqrt(m/k)")      \
  X(double, timestep, 0.0, "s", "forced time step (0: automatic from masses and stiffnesses)")   \
  X(bool, density_scaling, false, "-", "scale masses so every particle has the same critical step") \
  X(double, density_scaling_factor, 4.0, "-", "density_scaling: the time step is this multiple of the unscaled critical step; masses are raised to suit (only ever increased)") \
  X(double, skin, 0.3, "-", "Verlet skin as a fraction of Rmin; list rebuilt when a particle moved skin/2") \
  X(int, threads, 0, "-", "OpenMP threads (0: all cores); results do not depend on it (bit-identical on 1 or N threads)") \
  X(int, blocks, 0, "-", "particle blocks of the force loops (0: automatic, the largest power of two <= N/4096, at most 16); the summation order, and so the result, depends on it; at most this many threads work at once") \
  X(std::string, backend, "auto", "-", "engine backend of the force loops: auto (the widest this CPU runs), scalar, avx2 or avx512; all give bit-identical results") \
  X(int, check_interval, 50, "steps", "interval of the numerical blow-up check (NaN, runaway motion)") \
  X(double, max_cycles, 2e8, "cycles", "refuse a test whose estimated cycles (confinement + loading to test.max_axial_strain at the sample's time step) exceed this (0: no limit; pcc_lab --force)") \
  X(double, max_memory, 8e9, "B", "refuse a sample whose estimated memory (particles from the geometry x 1200 B) exceeds this (0: no limit; pcc_lab --force)")

#define PCC_TEST_KEYS(X)                                                                        \
  X(std::string, type, "biaxial", "-", "test type (docs/model.md \"Test types\"): biaxial (the paper's: confined compression), ucs (uniaxial compression, ISRM 1979), brazilian (diametral compression of a disc, ISRM 1978), direct_tension (pulled by bonded grips, ISRM 1978)") \
  X(double, confining_stress, 10e6, "Pa", "confining (lateral) stress of the biaxial test (ucs, brazilian, direct_tension: 0)") \
  X(double, grip_fraction, 0.1, "-", "direct_tension: each grip is the end layer of particles within this fraction of the height from a platen; grips are rigid (infinite mass) and move apart at rate*H/2 each") \
  X(double, servo_gain, 0.5, "-", "servo relaxation factor alpha_s, G = alpha_s/(K_wall*dt)")   \
  X(double, servo_max_velocity, 0.0, "m/s", "speed limit of the servo-controlled lateral walls (0: automatic, servo_speed_factor x the platen speed rate*H, at least 0.05 m/s)") \
  X(double, servo_feed_forward, 1.0, "-", "lateral servo during loading: weight of the feed-forward term (the mean velocity of the particles touching the wall)") \
  X(double, servo_integral, 0.0, "-", "integral gain of the lateral servo during loading, per cycle, relative to the proportional gain (0: proportional only)") \
  X(double, servo_speed_factor, 20.0, "-", "automatic lateral-wall speed limit as a multiple of the platen closing speed rate*H (servo_max_velocity = 0)") \
  X(double, confine_tolerance, 0.005, "-", "relative stress tolerance to end confinement")       \
  X(int, confine_max_steps, 100000, "steps", "step limit of the confinement phase")              \
  X(int, release_steps, 20000, "steps", "a confining stress below the sample's initial wall stress (e.g. 0, uniaxial) is approached linearly over this many steps, then held: the genesis stress is released quasi-statically") \
  X(double, axial_strain_rate, 1.25, "1/s", "platen strain rate (numerical, quasi-static: halving it changes peak and E < 1 %, intact and flawed; platens move at rate*H/2 each)") \
  X(int, peak_min_cracks, 10, "-", "the post-peak stop is armed only after this many load-induced cracks (a drop before them is a start-up transient); a test that stops with fewer is flagged in warnings: no failure strength") \
  X(double, stop_at_fraction_of_peak, 0.5, "-", "stop when the axial stress falls below this fraction of its peak (residual branch; old name test.stop_peak_fraction)") \
  X(double, max_axial_strain, 0.02, "-", "stop at this axial strain")                            \
  X(double, record_strain_interval, 2e-5, "-", "axial strain between two stress-strain samples") \
  X(double, onset_crack_fraction, 0.01, "-", "crack-initiation stress sigma_ci: the axial stress at which the load-induced cracks reach this fraction of those at the peak (at least 2 cracks); the first break is first_bond_break_stress_mpa (docs/model.md section 6)") \
  X(double, modulus_fraction, 0.5, "-", "E and nu are read around this fraction of peak deviatoric stress") \
  X(double, modulus_window, 0.1, "-", "half-width (fraction of peak) of the regression window for E and nu")

#define PCC_CORROSION_KEYS(X)                                                                   \
  X(std::string, solution, "air", "-", "air (no corrosion), pH3, pH5, pH7, distilled_water (Table 6, corrected) or custom") \
  X(double, days, 0.0, "d", "immersion time t of Eq. 9 (days: the paper's unit; 0-3650)")             \
  X(int, increments, 10, "-", "corrosion runs in this many damage increments, re-equilibrating after each") \
  X(int, relax_steps, 1000, "steps", "mechanical re-equilibration cycles after each increment")  \
  X(double, confining_stress, 0.0, "Pa", "wall stress held during corrosion (0: stress-free immersion, as in the paper)") \
  X(std::string, bond_force, "scale", "-", "a corroding bond's stored force and moment: scale (with A_c/A and I_c/I, the paper's Sec. 3.3.2: the force is reduced with the bond) or keep") \
  X(double, custom_b1, 0.0, "1/d^2", "Eq. 9 b1 for solution: custom")                         \
  X(double, custom_b2, 0.0, "1/d", "Eq. 9 b2 for solution: custom")                           \
  X(double, custom_c, 0.0, "-", "Eq. 9 c for solution: custom")                             \
  X(std::string, model, "uniform", "-", "uniform (the paper's: every bond at D_p(t) of Eq. 9 at once) or front (the solution diffuses in from the exposed faces with first-order consumption; each bond's damage follows its local exposure, pcc/front.hpp, docs/model.md \"Corrosion front\")") \
  X(std::string, exposed_faces, "all", "-", "model front: faces the bath touches: all (an immersed cylinder, cut through its axis: the 2D sample), lateral (ends sealed) or top_bottom (side sealed)") \
  X(double, front_diffusivity, 0.0, "m^2/s", "model front: effective diffusivity D of the solution in the pore space (0: the solution's value fitted to Eq. 9 on the reference sample, pcc/front.cpp)") \
  X(double, front_cell_size, 1.25e-3, "m", "model front: cell size of the transport grid (the reference fit uses the same)") \
  X(double, front_reference_width, 0.05, "m", "model front: width of the sample Eq. 9 was measured on (the paper's 50 x 100 mm cores); the local rate factor is fitted on it") \
  X(double, front_reference_height, 0.10, "m", "model front: height of that reference sample") \
  X(double, axial_stress, 0.0, "Pa", "axial (platen) stress held during corrosion (0: the confining_stress on all four walls; > 0: corrosion under load, the strain against simulated time recorded, failure ends it with time_to_failure_days)") \
  X(double, axial_stress_ratio, 0.0, "-", "corrosion under load as a fraction of the sample's measured peak deviatoric stress at corrosion.confining_stress (> 0: measured first on a copy of the sample; overrides axial_stress)")

// Stress-corrosion creep (Potyondy 2007, the PSC model) and the held-load process (lab/creep.hpp).
#define PCC_CREEP_KEYS(X)                                                                       \
  X(double, stress_ratio, 0.8, "-", "creep test: held deviatoric stress as a fraction R of the sample's peak deviatoric stress at test.confining_stress") \
  X(double, beta1, 1e-16, "m/s", "PSC rate constant beta1: a bond's diameter shrinks at beta1 exp(beta2 sigma/sigma_c) (Potyondy 2007; this lab's value, chosen for days to failure at R 0.8-0.9: docs/model.md \"Stress corrosion\")") \
  X(double, beta2, 20.0, "-", "PSC stress sensitivity beta2") \
  X(double, activation_ratio, 0.4, "-", "PSC activation stress sigma_a as a fraction of the bond's tensile strength sigma_c: below it a bond does not corrode") \
  X(double, air_rate_factor, 1.0, "-", "PSC rate factor in air (humid lab air, the environment of the PSC law); a bath multiplies beta1 by b2_s / b2_water (its initial Eq. 9 rate over distilled water's)") \
  X(double, max_days, 365.0, "d", "creep and corrosion under load: end the hold after this simulated time (no failure: time_to_failure_days null)") \
  X(double, step_fraction, 0.1, "-", "chemical step: this fraction of the smallest frozen-force time to failure of a corroding bond (psc.fis's estimate; 0.1 reaches the closed-form time to failure of a single bond within 1 %)") \
  X(double, max_damage_step, 0.02, "-", "chemical step: largest damage increment of any bond in one step (Eq. 9 and PSC together)") \
  X(double, equilibrium_ratio, 1e-4, "-", "mechanical equilibrium after a chemical step: max unbalanced force / max contact force below this (PFC's solve ratio)") \
  X(int, max_equilibrium_cycles, 50000, "steps", "equilibrium not regained within this many cycles: the sample is failing (tertiary creep), the test ends with time_to_failure") \
  X(double, failure_strain, 0.005, "-", "creep strain (axial, since the start of the hold) that also counts as failure") \
  X(int, max_steps, 20000, "-", "limit on the chemical steps of one hold") \
  X(std::string, bond_force, "keep", "-", "a stress-corroding bond's stored force and moment: keep (the load it carries stays while its section shrinks: the frozen-force assumption of the closed-form time to failure) or scale (with the section, as corrosion.bond_force; the next equilibrium restores what the load path demands)")

#define PCC_PROBE_KEYS(X)                                                                       \
  X(double, nmr_offset, 0.049587086570976914, "-", "virtual NMR probe calibration: NMR porosity = nmr_offset + nmr_gain x DEM void fraction (fitted on intact and pH3 60 d of Table 2, docs/nmr.md)") \
  X(double, nmr_gain, 0.21680142991553875, "-", "virtual NMR probe calibration gain (see nmr_offset; 1 and offset 0 give the raw DEM void fraction)") \
  X(int, profile_bins, 10, "-", "bins of the probe's profile from the exposed faces inwards (depth from the nearest exposed face)") \
  X(int, map_cells, 40, "-", "cells across the width of the probe's MRI-like map (damage and void fraction per cell)")

#define PCC_OUTPUT_KEYS(X)                                                                      \
  X(bool, progress, true, "-", "print a progress line on stderr during long runs")               \
  X(double, progress_seconds, 2.0, "s", "wall-clock interval between progress lines")

#define PCC_DECLARE_FIELD(type, name, def, unit, doc) type name = def;

struct SampleConfig { PCC_SAMPLE_KEYS(PCC_DECLARE_FIELD) };
struct MaterialConfig { PCC_MATERIAL_KEYS(PCC_DECLARE_FIELD) };
struct GenesisConfig { PCC_GENESIS_KEYS(PCC_DECLARE_FIELD) };
struct SimulationConfig { PCC_SIMULATION_KEYS(PCC_DECLARE_FIELD) };
struct TestConfig { PCC_TEST_KEYS(PCC_DECLARE_FIELD) };
struct CorrosionConfig { PCC_CORROSION_KEYS(PCC_DECLARE_FIELD) };
struct CreepConfig { PCC_CREEP_KEYS(PCC_DECLARE_FIELD) };
struct ProbeCalibrationConfig { PCC_PROBE_KEYS(PCC_DECLARE_FIELD) };
struct OutputConfig { PCC_OUTPUT_KEYS(PCC_DECLARE_FIELD) };

struct Config {
  std::int64_t seed = 1;  ///< RNG seed: fixes the sample and the strengths, bit for bit
  SampleConfig sample;
  MaterialConfig material;
  GenesisConfig genesis;
  SimulationConfig simulation;
  TestConfig test;
  CorrosionConfig corrosion;
  CreepConfig creep;
  ProbeCalibrationConfig probe;
  OutputConfig output;

  /// Load a YAML file over the defaults. Unknown keys, bad types and malformed YAML throw
  /// InputError naming the key (or the file and line).
  static Config from_file(const std::string& path);
  static Config from_yaml_string(const std::string& text, const std::string& origin = "<string>");
  /// Apply a YAML file's keys on top of this config (same checks as from_file).
  void merge_file(const std::string& path);
  /// Apply one `section.key=value` override (the CLI's --set).
  void set(const std::string& assignment);
  void set(const std::string& key, const std::string& value);
  /// Throws InputError naming the first invalid field.
  void validate() const;
  /// Full config as YAML text (stored in every HDF5 result).
  std::string to_yaml() const;
  /// The same with a comment per key: [unit] meaning (default). config/default.yaml is this output.
  std::string to_commented_yaml() const;
  std::string get(const std::string& key) const;
};

/// The configuration a genesis of cfg's specimen runs with: a disc (sample.shape: disc) is carved from the
/// square of side sample.diameter (lab/specimen.hpp carve_disc); a rectangle is width x height.
Config specimen_box(const Config& cfg);
/// Particles a genesis of `cfg` places (for a disc: of its square box): N = (1 - genesis.target_porosity)*W*H / (pi*E[R^2]), radii uniform
/// in [Rmin, radius_ratio*Rmin] (genesis.cpp uses this count).
std::size_t estimated_particles(const Config& cfg);
/// Memory of a sample of `cfg` [B]: estimated_particles x 1200 B (measured 787 B per disk at 1 M disks with
/// 2.1 bonds each, docs/benchmark.md, plus the genesis' neighbour lists).
double estimated_memory(const Config& cfg);

/// How quasi-static a platen strain rate is: the axial strain the platens apply while an elastic wave
/// crosses the sample once, rate * H / c, with c = sqrt(material.contact_modulus / sample.density) [-].
/// The calibrated tests run at 3e-5 (0.27 mm: 1.25 /s, H 0.1 m) to 4e-5 (the small test sample at 5 /s);
/// on the small sample (16 x 32 mm) the peak rises 1.6 % at 1.6e-4 (20 /s), 9 % at 3.9e-4 (50 /s) and 33 % at
/// 1.6e-3 (200 /s) over the 5 /s value (docs/model.md, "Quasi-static loading").
double strain_per_wave_transit(const Config& cfg, double strain_rate);
/// Above this the summary's `warnings` say the loading is not quasi-static.
constexpr double kQuasiStaticWarn = 1e-4;
/// Above this a rate is refused (Config::validate, Lab::start_loading).
constexpr double kQuasiStaticMax = 1e-3;
/// The refusal / warning text for `strain_rate` (names the key, the measure, the bound and the largest rate).
std::string quasi_static_message(const Config& cfg, double strain_rate, double bound, const std::string& key);

struct ConfigKeyInfo {
  std::string key, type, unit, doc, default_value;
};
/// Every registered key (dotted), in declaration order.
const std::vector<ConfigKeyInfo>& config_keys();

}  // namespace pcc
