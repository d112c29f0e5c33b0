<?xml version="1.0"?>
<!-- One confined (biaxial, "triaxial" in the lab's words) compression test in the virtual lab, start to end:
     genesis -> optional flaws -> optional corrosion -> confinement -> axial loading to failure -> summary.
     The launch ends by itself when the test is done (load_frame is required="true"). roslaunch itself always
     exits 0; `rosrun pcc_lab run_test ARGS` runs this file and exits with the test's status (docs/ros.md).
       roslaunch pcc_lab triaxial_test.launch solution:=pH3 days:=60
       roslaunch pcc_lab triaxial_test.launch overrides:="sample.width=0.02 sample.height=0.04 sample.rmin=0.0004" threads:=1
     Results in $(arg output_dir): <test_name>.json (load frame: get_summary + protocol), <test_name>.h5
     (data logger), <test_name>.png (plot of the .h5), <test_name>.bag (record:=true). See docs/ros.md. -->
<launch>
  <arg name="test_type" default="biaxial" doc="test type: biaxial (confined), ucs, brazilian (a disc) or direct_tension (docs/model.md &quot;Test types&quot;)"/>
  <arg name="diameter" default="0" doc="[m] test_type brazilian: disc diameter (0 = config sample.diameter, 50 mm)"/>
  <arg name="solution" default="air" doc="corrosive solution: air (none), pH3, pH5, pH7, distilled_water"/>
  <arg name="days" default="0" doc="[d] immersion time (0 = no corrosion)"/>
  <arg name="flaws" default=" " doc="flaw layout name, e.g. two_flaw_beta45 (' ' = an intact sample)"/>
  <arg name="seed" default="1" doc="random seed of the sample (genesis)"/>
  <arg name="resolution" default="0" doc="[m] minimum particle radius rmin (0 = config sample.rmin, 0.27 mm)"/>
  <arg name="confinement" default="10e6" doc="[Pa] deprecated alias of confining_stress (kept for one release)"/>
  <arg name="confining_stress" default="$(arg confinement)" doc="[Pa] confining stress (test.confining_stress; 0: uniaxial)"/>
  <arg name="strain_rate" default="0" doc="[1/s] axial strain rate (0 = config test.axial_strain_rate)"/>
  <arg name="corrosion_model" default=" " doc="uniform or front (the corrosion front, docs/model.md 5b; ' ' = config corrosion.model)"/>
  <arg name="creep_stress_ratio" default="0" doc="&gt; 0: a stress-corrosion creep test at this fraction of the peak instead of the strength test (test_type biaxial or ucs)"/>
  <arg name="creep_max_days" default="0" doc="[d] creep test: end of the hold without failure (0 = config creep.max_days)"/>
  <arg name="output_dir" default="$(env HOME)/pcc_lab_results" doc="folder of the result files (created if missing)"/>
  <arg name="test_name" default="$(eval solution + '_' + str(days) + 'd_seed' + str(seed) + ('_' + flaws.strip() if flaws.strip() else '') + ('' if test_type == 'biaxial' else '_' + test_type) + (('_creep' + str(creep_stress_ratio)) if float(creep_stress_ratio) > 0 else ''))"
       doc="base name of the result files (default &lt;solution&gt;_&lt;days&gt;d_seed&lt;seed&gt;[_&lt;flaws&gt;])"/>
  <arg name="record" default="false" doc="rosbag record the lab topics (not markers) to &lt;output_dir&gt;/&lt;test_name&gt;.bag"/>
  <arg name="use_sim_clock" default="false" doc="pcc_sim_node publishes /clock in simulated time and stamps its messages with it; record:=true then records /clock too (replay: rosparam set use_sim_time true; rosbag play BAG)"/>
  <arg name="rviz" default="false" doc="start rviz with rviz/pcc_lab.rviz"/>
  <arg name="threads" default="0" doc="OpenMP threads of pcc_sim_node (0 = all cores)"/>
  <arg name="omp_wait_policy" default="PASSIVE" doc="OMP_WAIT_POLICY of pcc_sim_node: PASSIVE or ACTIVE (see lab.launch)"/>
  <arg name="overrides" default=" " doc="config overrides for pcc_sim_node, 'key=value key=value' (e.g. 'sample.rmin=0.0004')"/>
  <arg name="config" default="default" doc="pcc_sim_node config YAML ('default' = the package's config/default.yaml, on the node's host)"/>
  <arg name="protocol" default="$(find pcc_lab)/config/protocol_default.yaml" doc="load-frame protocol YAML (the args above override it)"/>
  <arg name="logger" default="true" doc="start the data logger (writes &lt;output_dir&gt;/&lt;test_name&gt;.h5)"/>
  <arg name="nmr" default="true" doc="start the NMR porosity probe node"/>
  <arg name="plot" default="true" doc="plot &lt;test_name&gt;.h5 to &lt;test_name&gt;.png when the test is done"/>
  <arg name="max_test_seconds" default="3600" doc="[s] wall-clock limit of confinement + loading (0 = none)"/>
  <arg name="ns" default="/" doc="namespace of the whole lab ('/' = the root namespace); see lab.launch"/>
  <arg name="load_frame_required" default="true" doc="end the launch when the load frame ends (scripts/run_test sets false and ends it itself, with the load frame's exit status)"/>
  <arg name="color_field" default="displacement" doc="marker colour: displacement, stress or damage"/>
  <arg name="sim_required" default="true" doc="end the launch when pcc_sim_node dies (scripts/run_test sets false and waits for the load frame's verdict)"/>

  <env name="ROS_HOSTNAME" value="$(optenv ROS_HOSTNAME localhost)"/>

  <include file="$(find pcc_lab)/launch/lab.launch">
    <arg name="ns" value="$(arg ns)"/>
    <arg name="config" value="$(arg config)"/>
    <arg name="overrides" value="$(arg overrides)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="threads" value="$(arg threads)"/>
    <arg name="omp_wait_policy" value="$(arg omp_wait_policy)"/>
    <arg name="color_field" value="$(arg color_field)"/>
    <arg name="sim_required" value="$(arg sim_required)"/>
    <arg name="load_frame" value="false"/>
    <arg name="output_dir" value="$(arg output_dir)"/>
    <arg name="test_name" value="$(arg test_name)"/>
    <arg name="logger" value="$(arg logger)"/>
    <arg name="nmr" value="$(arg nmr)"/>
    <arg name="use_sim_clock" value="$(arg use_sim_clock)"/>
  </include>

  <group ns="$(eval ns if ns else '/')">
  <node clear_params="true" pkg="pcc_lab" type="load_frame_node.py" name="load_frame" output="screen" required="$(arg load_frame_required)">
    <param name="protocol" type="str" value="$(arg protocol)"/>
    <param name="test_type" type="str" value="$(arg test_type)"/>
    <param name="diameter" type="double" value="$(arg diameter)"/>
    <param name="solution" type="str" value="$(arg solution)"/>
    <param name="days" type="double" value="$(arg days)"/>
    <param name="flaws_layout" type="str" value="$(arg flaws)"/>
    <param name="seed" type="int" value="$(arg seed)"/>
    <param name="rmin" type="double" value="$(arg resolution)"/>
    <param name="confining_stress" type="double" value="$(arg confining_stress)"/>
    <param name="axial_strain_rate" type="double" value="$(arg strain_rate)"/>
    <param name="corrosion_model" type="str" value="$(arg corrosion_model)"/>
    <param name="creep_stress_ratio" type="double" value="$(arg creep_stress_ratio)"/>
    <param name="creep_max_days" type="double" value="$(arg creep_max_days)"/>
    <param name="output_dir" type="str" value="$(arg output_dir)"/>
    <param name="test_name" type="str" value="$(arg test_name)"/>
    <param name="shutdown_on_done" value="true"/>
    <!-- a normal finish ends the launch as Ctrl-C does (no red "REQUIRED process has died") -->
    <param name="end_launch" value="$(arg load_frame_required)"/>
    <param name="max_test_seconds" type="double" value="$(arg max_test_seconds)"/>
    <param name="plot" value="$(arg plot)"/>
    <param name="wait_for_logger" value="$(arg logger)"/>
    <param name="wait_for_nmr" value="$(arg nmr)"/>
    <param name="logger_timeout" type="double" value="10"/>
    <!-- give rosbag time to subscribe before the first message -->
    <param name="start_delay" type="double" value="$(eval 2.0 if record else 0.0)"/>
  </node>

  <!-- rosbag through a node that execs it with an argument list: no launch arg ever goes into a shell line -->
  <node clear_params="true" if="$(arg record)" pkg="pcc_lab" type="bag_recorder.py" name="recorder" output="log">
    <param name="output_dir" type="str" value="$(arg output_dir)"/>
    <param name="test_name" type="str" value="$(arg test_name)"/>
    <rosparam param="topics">[stress_strain, cracks, crack_counts, lab_status, test_info, test_info_typed, summary, test_summary, porosity, porosity_fit, porosity_fit_typed, creep, load_frame/status, load_frame/protocol, load_frame/protocol_typed, /clock]</rosparam>
  </node>

  <node clear_params="true" if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find pcc_lab)/rviz/pcc_lab.rviz"/>
  </group>
</launch>
