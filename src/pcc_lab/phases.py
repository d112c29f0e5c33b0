"""The lab's phases as ROS publishes them (pcc_lab/LabStatus constants: the core's pcc::LabPhase names,
pcc::phase_name), and the groups the nodes act on. Written once for every node."""
from pcc_lab.msg import LabStatus

RUNNING = (LabStatus.CONFINING, LabStatus.CONFINED, LabStatus.LOADING, LabStatus.POST_PEAK)  # a test is on
OVER = (LabStatus.DONE, LabStatus.ERROR)  # the test has ended (its summary, or the error)
