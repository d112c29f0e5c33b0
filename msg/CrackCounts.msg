# Crack-count summary of the current sample.
std_msgs/Header header
uint32 tensile          # load-induced tensile cracks in the current test
uint32 shear            # load-induced shear cracks in the current test
uint32 corrosion        # bonds broken during corrosion
uint32 total            # all broken bonds
uint32 bonds            # bonds in the sample
uint32 intact_bonds
