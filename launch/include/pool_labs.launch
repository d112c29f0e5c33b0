<?xml version="1.0"?>
<!-- (internal) the labs of lab_pool.launch: lab_{workers-1}, then this file again with workers - 1 (roslaunch
     XML has no loop). Every argument comes from lab_pool.launch, which users launch; this file's arguments are
     not for the command line. -->
<launch>
  <arg name="workers"/>
  <arg name="remote"/>
  <arg name="threads"/>
  <arg name="labs_per_remote_host"/>
  <arg name="labs_here"/>
  <arg name="config"/>
  <arg name="overrides"/>
  <arg name="output_dir"/>
  <arg name="logger"/>
  <arg name="nmr"/>
  <arg name="omp_wait_policy"/>

  <arg name="lab" value="$(eval 'lab_%d' % (int(workers) - 1))"/>
  <include file="$(find pcc_lab)/launch/lab.launch">
    <arg name="ns" value="$(arg lab)"/>
    <arg name="machine" value="$(eval lab if lab in remote.split() else '')"/>
    <arg name="sim_respawn" value="true"/>
    <arg name="load_frame" value="false"/>
    <arg name="logger" value="$(arg logger)"/>
    <arg name="nmr" value="$(arg nmr)"/>
    <arg name="threads" value="$(arg threads)"/>
    <arg name="host_share" value="$(eval int(labs_per_remote_host) if lab in remote.split() else max(1, int(labs_here)))"/>
    <arg name="omp_wait_policy" value="$(arg omp_wait_policy)"/>
    <arg name="config" value="$(arg config)"/>
    <arg name="overrides" value="$(arg overrides)"/>
    <arg name="output_dir" value="$(arg output_dir)/$(arg lab)"/>
    <arg name="test_name" value=""/>
    <arg name="sim_output" value="log"/>
  </include>
  <include if="$(eval int(workers) > 1)" file="$(find pcc_lab)/launch/include/pool_labs.launch">
    <arg name="workers" value="$(eval int(workers) - 1)"/>
    <arg name="remote" value="$(arg remote)"/>
    <arg name="threads" value="$(arg threads)"/>
    <arg name="labs_per_remote_host" value="$(arg labs_per_remote_host)"/>
    <arg name="labs_here" value="$(arg labs_here)"/>
    <arg name="config" value="$(arg config)"/>
    <arg name="overrides" value="$(arg overrides)"/>
    <arg name="output_dir" value="$(arg output_dir)"/>
    <arg name="logger" value="$(arg logger)"/>
    <arg name="nmr" value="$(arg nmr)"/>
    <arg name="omp_wait_policy" value="$(arg omp_wait_policy)"/>
  </include>
</launch>
