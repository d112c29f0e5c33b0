# The result of one test, typed, in SI units (REP 103); published latched on `test_summary` beside the
# JSON string on `summary` (which has every key, and MPa/GPa in its *_mpa / *_gpa names).
std_msgs/Header header
uint64 test_id                    # lab_status.test_id of the test
int64 seed                        # genesis seed of the sample
uint32 particles
uint32 bonds                      # parallel bonds of the sample before the test
uint32 intact_bonds               # at the end of the test
string solution                   # air, pH3, pH5, pH7, distilled_water, custom
float64 days                      # [d] immersion time
float64 bond_damage               # D_p of Eq. 9 [-]
uint32 flaws                      # flaws cut into the sample (0 = intact)
float64 confining_stress          # [Pa]
float64 peak_axial_stress         # [Pa]
float64 peak_deviatoric_stress    # [Pa]
float64 axial_strain_at_peak      # [-]
float64 youngs_modulus            # [Pa]
float64 poisson_ratio             # [-]
float64 crack_initiation_stress   # [Pa] crack-initiation stress sigma_ci (1 % of the cracks at the peak)
float64 residual_stress           # [Pa]
float64 n1                        # crack initiation ratio sigma_i / sigma_peak (paper Eq. 11) [-]
uint32 tensile_cracks             # load-induced, this test
uint32 shear_cracks
uint32 corrosion_cracks
uint32 cracks_before_loading
string stop_reason                # post_peak, strain_limit or operator_stop
uint64 steps                      # DEM cycles of the test
float64 wall_seconds              # [s]
string test_type                  # biaxial, ucs, brazilian, direct_tension (docs/model.md "Test types")
float64 ucs                       # [Pa] ucs: the uniaxial compressive strength (NaN for the other types)
float64 tensile_strength          # [Pa] brazilian: 2P/(pi D t) at the peak (ISRM 1978); direct_tension: F/A (NaN otherwise)
