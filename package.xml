<?xml version="1.0"?>
<package format="2">
  <name>pcc_lab</name>
  <version>0.1.0</version>
  <description>
    pcc_lab: a virtual rock-testing laboratory implementing the parallel-bonded chemical corrosion
    (PCC) model - a 2D bonded-particle model (PFC2D-style parallel bonds) of limestone whose cement
    bonds are dissolved by acidic or neutral solutions, then loaded in confined biaxial compression.
    A ROS-free core library holds the physics; a CLI and ROS 1 nodes wrap it.
  </description>
  <maintainer email="pcc_lab@example.org">pcc_lab developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <exec_depend>message_runtime</exec_depend>
  <depend>roscpp</depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>geometry_msgs</depend>
  <depend>visualization_msgs</depend>
  <!-- the static TF of the sample frame (/tf_static) and the simulated /clock (use_sim_clock) -->
  <depend>tf2_msgs</depend>
  <!-- the long phases as actions (GenerateSample, Corrode, RunTest, CreepTest) -->
  <depend>actionlib</depend>
  <depend>actionlib_msgs</depend>
  <!-- /diagnostics of the sim node and the data logger -->
  <depend>diagnostic_updater</depend>
  <depend>diagnostic_msgs</depend>
  <!-- the visualisation parameters, reconfigurable while the node runs -->
  <depend>dynamic_reconfigure</depend>
  <depend>rosgraph_msgs</depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>rosbag</exec_depend>
  <exec_depend>roslaunch</exec_depend>
  <exec_depend>rosgraph</exec_depend>
  <exec_depend>roslib</exec_depend>
  <exec_depend>rostopic</exec_depend>
  <exec_depend>rosservice</exec_depend>
  <!-- rosrun: run_campaign.py starts each pool case's load frame with it; `rosrun pcc_lab bag_to_csv` -->
  <exec_depend>rosbash</exec_depend>
  <exec_depend>genpy</exec_depend>
  <!-- roslaunch <machine> launches over ssh (lab_pool.launch machines:=...) -->
  <exec_depend>python3-paramiko</exec_depend>
  <!-- scripts/rviz_screenshot.sh: rviz under Xvfb, captured with ImageMagick -->
  <exec_depend>xvfb</exec_depend>
  <exec_depend>imagemagick</exec_depend>
  <exec_depend>x11-utils</exec_depend>
  <test_depend>rostest</test_depend>

  <depend>eigen</depend>
  <depend>hdf5</depend>
  <depend>yaml-cpp</depend>
  <depend>libssl-dev</depend>
  <depend>nlohmann-json-dev</depend>
  <!-- CLI11 (header-only, Debian libcli11-dev): the pcc_lab command line -->
  <build_depend>libcli11-dev</build_depend>

  <exec_depend>python3-h5py</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-rospkg</exec_depend>
  <!-- rviz:=true and scripts/rviz_screenshot.sh (the lab runs without it) -->
  <exec_depend>rviz</exec_depend>

  <test_depend>gtest</test_depend>
</package>
