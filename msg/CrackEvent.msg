# One broken parallel bond (a micro-crack). SI units.
uint8 TENSILE=1
uint8 SHEAR=2
uint8 CAUSE_LOAD=0
uint8 CAUSE_CORROSION=1
std_msgs/Header header
uint64 seq_no          # 0, 1, 2, ... within a test
int64 step             # DEM cycle of the break
float64 time           # simulated time [s]
float64 axial_strain   # at the break [-]
float64 axial_stress   # at the break [Pa]
float64 x              # crack centre (bond contact point) [m]
float64 y              # [m]
float64 orientation    # crack-line direction from +x [rad], in [0, pi)
float64 size           # crack length 2*Rbar [m]
uint8 mode             # TENSILE or SHEAR
uint8 cause            # CAUSE_LOAD or CAUSE_CORROSION
int64 bond_id          # index of the broken bond in the lab's state at the break (a test re-sorts the bonds:
                       # the result file's /cracks names each bond by its index in that file's /bonds)
