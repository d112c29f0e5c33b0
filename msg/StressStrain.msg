# One stress-strain sample of a biaxial test, published at a fixed axial-strain interval
# (test.record_strain_interval), so the record is deterministic. SI units; positive in the test's loading
# direction (LabStatus.test_type): compression for biaxial, ucs and brazilian, tension for direct_tension.
#   biaxial, ucs     axial = platen stress, lateral = lateral wall stress
#   brazilian        axial = platen force P / (D t) (the ISRM tensile stress is 2P/(pi D t) = 2/pi of it);
#                    lateral strain and stress 0 (no side walls)
#   direct_tension   axial strain = grip separation / initial height, axial stress = grip force / (W t);
#                    lateral 0
std_msgs/Header header
uint64 seq_no              # 0, 1, 2, ... within a test (the data logger detects gaps)
int64 step                 # DEM cycle
float64 time               # simulated time [s]
float64 axial_strain       # (H0 - H)/H0 [-]
float64 lateral_strain     # (W0 - W)/W0 [-] (negative while the sample bulges)
float64 volumetric_strain  # 1 - H*W/(H0*W0) [-]
float64 axial_stress       # [Pa]
float64 lateral_stress     # [Pa]
float64 deviatoric_stress  # axial - lateral [Pa]
uint32 tensile_cracks      # cumulative load-induced tensile cracks
uint32 shear_cracks        # cumulative load-induced shear cracks
