<?xml version="1.0"?>
<!-- pcc_lab virtual rock lab: the simulation node, the load frame, the data logger and the NMR probe.
     roslaunch pcc_lab lab.launch                       the whole lab; the load frame runs $(arg protocol)
     roslaunch pcc_lab lab.launch load_frame:=false     an idle lab to drive with rosservice (docs/ros.md)
     Everything stays on loopback (ROS_HOSTNAME=localhost); roslaunch starts its own master if none runs
     (pick its port with roslaunch -p PORT, or ROS_MASTER_URI). See docs/ros.md. -->
<launch>
  <!-- loopback unless told otherwise: the caller's ROS_HOSTNAME if set (e.g. this machine's name, for rviz on
       another machine; docs/ros.md), else localhost -->
  <arg name="machine" default=" " doc="roslaunch &lt;machine&gt; the lab's nodes run on (' ' = this one; lab_pool.launch)"/>
  <!-- not for a lab on another machine: there the env-loader's ROS_IP / ROS_HOSTNAME must count -->
  <env if="$(eval machine == '')" name="ROS_HOSTNAME" value="$(optenv ROS_HOSTNAME localhost)"/>
  <arg name="ns" default="/" doc="namespace of the whole lab ('/' = the root namespace: /lab_status, /generate_sample, ...); two labs in two namespaces share one master without crosstalk"/>

  <arg name="host_share" default="1" doc="labs sharing this host (lab_pool.launch): with threads 0 each sim node takes cores / host_share threads"/>
  <arg name="sim_respawn" default="false" doc="restart pcc_sim_node when it dies (a lab of a pool comes back) instead of ending the launch"/>
  <arg name="sim_required" default="true" doc="end the launch when pcc_sim_node dies (scripts/run_test sets false: a node that refused its config must not end the launch before the load frame has written why)"/>

  <!-- simulation node -->
  <arg name="config" default="default" doc="pcc_sim_node ~config: YAML config file ('default' = the package's config/default.yaml, on the node's host)"/>
  <arg name="overrides" default=" " doc="pcc_sim_node ~overrides: 'key=value key=value' config overrides, e.g. 'sample.rmin=0.0004 test.axial_strain_rate=2'"/>
  <arg name="seed" default="1" doc="pcc_sim_node ~seed: random seed of genesis (-1 = config seed)"/>
  <arg name="threads" default="0" doc="pcc_sim_node ~threads: OpenMP threads (0 = all cores, -1 = config)"/>
  <arg name="omp_wait_policy" default="PASSIVE" doc="OMP_WAIT_POLICY of pcc_sim_node: PASSIVE (idle OpenMP threads sleep) or ACTIVE (they spin; faster on an otherwise idle machine, very slow when other processes compete for the cores, docs/ros.md)"/>
  <arg name="frame_id" default="$(eval (ns.strip('/') + '/sample') if ns.strip('/') else 'sample')" doc="frame of every stamped message: the sample's (x lateral, y axial, metres, origin at the sample box's lower-left corner); '&lt;ns&gt;/sample' in a namespace"/>
  <arg name="parent_frame" default="map" doc="the frame the sample frame hangs from: pcc_sim_node publishes a static TF parent_frame -> frame_id (identity) on /tf_static, so rviz's fixed frame map resolves"/>
  <arg name="use_sim_clock" default="false" doc="pcc_sim_node publishes /clock in simulated time (the DEM time; days while a held load runs) and stamps its messages with it (docs/ros.md 'Frames and time')"/>
  <arg name="marker_period" default="0.5" doc="[s] minimum interval between two marker updates"/>
  <arg name="color_field" default="displacement" doc="particle colour of the markers: displacement, stress or damage"/>
  <arg name="sim_output" default="screen" doc="output of pcc_sim_node: screen or log"/>

  <!-- load frame -->
  <arg name="load_frame" default="true" doc="start load_frame_node (runs the protocol)"/>
  <arg name="protocol" default="$(find pcc_lab)/config/protocol_default.yaml" doc="load-frame protocol YAML file"/>
  <arg name="end_on_done" default="false" doc="true: the load frame exits when the test is done and ends the whole launch (required)"/>
  <arg name="max_test_seconds" default="3600" doc="[s] wall-clock limit of confinement + loading (0 = none)"/>

  <!-- results -->
  <arg name="output_dir" default="$(env HOME)/pcc_lab_results" doc="folder of the result files (created if missing)"/>
  <arg name="test_name" default="lab_test" doc="base name of the result files: &lt;output_dir&gt;/&lt;test_name&gt;.{h5,json,png}"/>
  <arg name="plot" default="true" doc="the load frame plots &lt;test_name&gt;.h5 (if the logger wrote it) to &lt;test_name&gt;.png"/>

  <!-- data logger and NMR probe (nodes/data_logger_node.py, nodes/nmr_probe_node.py) -->
  <arg name="logger" default="true" doc="start data_logger_node (writes &lt;output_dir&gt;/&lt;test_name&gt;.h5)"/>
  <arg name="flush_period" default="1.0" doc="[s] data logger ~flush_period"/>
  <arg name="nmr" default="true" doc="start nmr_probe_node (virtual NMR porosity probe)"/>

  <group ns="$(eval ns if ns else '/')">
  <node clear_params="true" pkg="pcc_lab" type="pcc_sim_node" name="pcc_sim_node" output="$(arg sim_output)" machine="$(eval machine.strip())"
        required="$(eval bool(sim_required and not sim_respawn) if isinstance(sim_required, bool) and isinstance(sim_respawn, bool) else 'sim_required and sim_respawn must be true or false, got %r and %r' % (sim_required, sim_respawn))" respawn="$(arg sim_respawn)" respawn_delay="1">
    <env name="OMP_WAIT_POLICY" value="$(arg omp_wait_policy)"/>
    <param name="config" type="str" value="$(arg config)"/>
    <param name="overrides" type="str" value="$(arg overrides)"/>
    <param name="seed" type="int" value="$(arg seed)"/>
    <param name="threads" type="int" value="$(arg threads)"/>
    <param name="host_share" type="int" value="$(arg host_share)"/>
    <param name="frame_id" type="str" value="$(arg frame_id)"/>
    <param name="parent_frame" type="str" value="$(arg parent_frame)"/>
    <param name="use_sim_clock" value="$(arg use_sim_clock)"/>
    <param name="marker_period" type="double" value="$(arg marker_period)"/>
    <param name="color_field" type="str" value="$(arg color_field)"/>
    <!-- save_sample writes only here; load_sample and material_file read from here or the config's folder -->
    <param name="files_dir" type="str" value="$(arg output_dir)"/>
  </node>

  <node clear_params="true" if="$(arg load_frame)" pkg="pcc_lab" type="load_frame_node.py" name="load_frame" output="screen" machine="$(eval machine.strip())"
        required="$(arg end_on_done)">
    <param name="protocol" type="str" value="$(arg protocol)"/>
    <param name="shutdown_on_done" value="$(arg end_on_done)"/>
    <param name="max_test_seconds" type="double" value="$(arg max_test_seconds)"/>
    <param name="output_dir" type="str" value="$(arg output_dir)"/>
    <param name="test_name" type="str" value="$(arg test_name)"/>
    <param name="plot" value="$(arg plot)"/>
    <param name="wait_for_logger" value="$(arg logger)"/>
    <param name="wait_for_nmr" value="$(arg nmr)"/>
    <param name="frame_id" type="str" value="$(arg frame_id)"/>
  </node>

  <node clear_params="true" if="$(arg logger)" pkg="pcc_lab" type="data_logger_node.py" name="data_logger" output="screen" machine="$(eval machine.strip())">
    <param name="output_dir" type="str" value="$(arg output_dir)"/>
    <param name="test_name" type="str" value="$(arg test_name)"/>
    <param name="flush_period" type="double" value="$(arg flush_period)"/>
  </node>

  <node clear_params="true" if="$(arg nmr)" pkg="pcc_lab" type="nmr_probe_node.py" name="nmr_probe" output="screen" machine="$(eval machine.strip())">
    <param name="frame_id" type="str" value="$(arg frame_id)"/>
  </node>
  </group>
</launch>
