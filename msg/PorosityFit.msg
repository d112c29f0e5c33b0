# The damage law of paper Eq. 2, D = a1*t^2 + a2*t + c (t in days, D of Eq. 1), fitted by the NMR probe node to
# one series (source, solution) of porosity measurements: latched on `porosity_fit_typed` beside the JSON on
# `porosity_fit` (issue 31).
std_msgs/Header header
string source        # dem (the probe's measurements) or lab_table2 (the replayed Table 2)
string solution
float64 a1           # [1/d^2]
float64 a2           # [1/d]
float64 c            # [-]
float64 rms_residual
float64 max_abs_residual
uint32 n             # points fitted (the untouched state t = 0, D = 0 included)
float64[] t          # [d] the points
float64[] D          # [-] Eq. 1 damage
float64[] fitted     # [-] the law at t
