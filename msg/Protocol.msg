# The protocol the load frame is running, typed, in SI units (REP 103): published latched on
# `load_frame/protocol_typed` beside the JSON string on `load_frame/protocol` (which tools and bags read)
# when a test starts. One field per protocol key (config/protocol_default.yaml documents each, with its
# default; nodes/load_frame_node.py PROTOCOL_KEYS is the list, and test ros_protocol_msg keeps the two equal).
std_msgs/Header header
string test_name       # the test's name: <output_dir>/<test_name>.h5, .json, .png
string protocol_file   # the protocol YAML read ('' if none)
string test_type  # [-]
float64 diameter  # [m]
bool generate  # [-]
string sample_file  # [-]
int64 seed  # [-]
float64 width  # [m]
float64 height  # [m]
float64 rmin  # [m]
string material_file  # [-]
string flaws_layout  # [-]
float64 flaw_aperture  # [m]
string solution  # [-]
float64 days  # [d]
int64 corrosion_increments  # [-]
bool corrode_under_load  # [-]
float64 corrosion_stress  # [Pa]
float64 corrosion_b1  # [1/d^2]
float64 corrosion_b2  # [1/d]
float64 corrosion_c  # [-]
string corrosion_model  # [-]
string exposed_faces  # [-]
float64 corrosion_axial_stress  # [Pa]
float64 creep_stress_ratio  # [-]
float64 creep_max_days  # [d]
float64 creep_peak  # [Pa]
float64 confining_stress  # [Pa]
float64 axial_strain_rate  # [1/s]
float64 stop_peak_fraction  # [-]
float64 max_axial_strain  # [-]
string json            # the same protocol as the JSON of load_frame/protocol
