"""pcc_lab: the shared Python of the virtual rock lab (catkin Python package; the generated messages and
services, pcc_lab.msg and pcc_lab.srv, live beside it in the devel/install space).

Modules:
  compat   std_srvs/Trigger (with a built-in fallback where python3-std-srvs is missing)
  paths    the package folder and the pcc_lab CLI of this build
  schema   the data schema (config/schema.yaml): HDF5 tables, campaign matrices
  logfile  the data logger's HDF5 file, ROS-free (unit-tested without ROS)
  phases   the LabStatus phase groups the nodes act on (RUNNING, OVER)
  nmr      the paper's Eq. 1 / Eq. 2 and Table 2 through the core (`pcc_lab nmr`)
"""
