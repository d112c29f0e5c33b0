# The test being set up, typed, in SI units (REP 103): published latched on `test_info_typed` beside the JSON
# string on `test_info` (which the data logger and older tools read) when a test or creep test starts.
std_msgs/Header header
uint64 test_id
string program            # pcc_lab
string version
int64 seed                # genesis seed of the sample
string solution           # air, pH3, pH5, pH7, distilled_water, custom
float64 days              # [d] immersion time
float64 bond_damage       # D_p of Eq. 9 [-]
float64 confining_stress  # [Pa]
string test_type          # biaxial, ucs, brazilian, direct_tension
string shape              # rectangle or disc
uint32 particles
uint32 bonds
uint32 flaws
string config_yaml        # the whole effective config (the HDF5 files' `config` attribute)
