# A porosity measurement of the virtual NMR probe (or a replayed lab value). SI units.
std_msgs/Header header
string source                 # "dem" (virtual probe) or "lab_table2" (replayed Table 2 data)
string solution               # pH3, pH5, pH7, distilled_water, air
float64 days                  # immersion time [d]
float64 porosity              # pore area fraction [-]
float64 reference_porosity    # uncorroded porosity n0 [-] (NaN if unknown)
float64 damage                # Eq. 1: (n - n0)/(1 - n0) [-] (NaN if no reference)
float64 bond_damage           # D_p applied to the bonds [-]
float64[] pore_size_edges     # equivalent pore diameter bin edges [m]
float64[] pore_size_counts    # pores per bin
float64[] t2_edges            # T2 bin edges [s]
float64[] t2_amplitude        # pore area fraction per T2 bin [-]
