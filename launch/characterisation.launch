<?xml version="1.0"?>
<!-- The characterisation of one condition in the virtual lab, as a pipeline of load-frame tests
     (nodes/characterisation_node.py): for each seed the UCS, the Brazilian disc, direct tension and the
     triaxial series, then the summary of the CLI's characterisation campaign (summary only):
     <output_dir>/characterisation.csv (UCS, sigma_t, Mohr-Coulomb c and phi, Hoek-Brown sigma_ci and m_i,
     with the seed intervals) and characterisation_points.csv; each run in <output_dir>/runs/<case>.json
     (the CLI campaign's names: the two read each other's runs; a finished case is skipped on a rerun).
       roslaunch pcc_lab characterisation.launch solution:=pH3 days:=60 seeds:=3
       roslaunch pcc_lab characterisation.launch overrides:="sample.width=0.02 sample.height=0.04 sample.rmin=0.0004 sample.diameter=0.03 test.axial_strain_rate=5" seeds:=1 confinements:=10e6
     See docs/ros.md. -->
<launch>
  <arg name="solution" default="air" doc="corrosive solution: air (none), pH3, pH5, pH7, distilled_water"/>
  <arg name="days" default="0" doc="[d] immersion time (0 = no corrosion)"/>
  <arg name="seed" default="1" doc="first seed; seeds seed, seed+1, ..."/>
  <arg name="seeds" default="3" doc="seeds per test"/>
  <arg name="confinements" default="5e6,10e6,20e6,30e6" doc="[Pa] the triaxial series, comma-separated (the ucs is its 0)"/>
  <arg name="tests" default="ucs,brazilian,direct_tension" doc="the standard tests, comma-separated"/>
  <arg name="output_dir" default="$(env HOME)/pcc_lab_results/characterisation" doc="the study folder (created if missing)"/>
  <arg name="threads" default="0" doc="OpenMP threads of pcc_sim_node (0 = all cores)"/>
  <arg name="overrides" default=" " doc="config overrides for pcc_sim_node, 'key=value key=value'"/>
  <arg name="config" default="default" doc="pcc_sim_node config YAML ('default' = the package's config/default.yaml, on the node's host)"/>
  <arg name="max_test_seconds" default="3600" doc="[s] wall-clock limit of each test (0 = none)"/>
  <arg name="ns" default="/" doc="namespace of the whole lab ('/' = the root namespace)"/>
  <arg name="required" default="true" doc="end the launch when the pipeline ends (a rostest sets false)"/>

  <env name="ROS_HOSTNAME" value="$(optenv ROS_HOSTNAME localhost)"/>
  <include file="$(find pcc_lab)/launch/lab.launch">
    <arg name="ns" value="$(arg ns)"/>
    <arg name="config" value="$(arg config)"/>
    <arg name="overrides" value="$(arg overrides)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="threads" value="$(arg threads)"/>
    <arg name="load_frame" value="false"/>
    <arg name="output_dir" value="$(arg output_dir)"/>
    <arg name="logger" value="false"/>
    <arg name="nmr" value="false"/>
  </include>
  <group ns="$(eval ns if ns else '/')">
  <node clear_params="true" pkg="pcc_lab" type="characterisation_node.py" name="characterisation" output="screen" required="$(arg required)">
    <param name="solution" type="str" value="$(arg solution)"/>
    <param name="days" type="double" value="$(arg days)"/>
    <param name="seed" type="int" value="$(arg seed)"/>
    <param name="seeds" type="int" value="$(arg seeds)"/>
    <param name="confinements" type="str" value="$(arg confinements)"/>
    <param name="tests" type="str" value="$(arg tests)"/>
    <param name="output_dir" type="str" value="$(arg output_dir)"/>
    <param name="max_test_seconds" type="double" value="$(arg max_test_seconds)"/>
    <param name="plot" value="false"/>
    <param name="shutdown_on_done" value="false"/>
  </node>
  </group>
</launch>
