<?xml version="1.0"?>
<!-- A pool of virtual labs under one master: lab_0 .. lab_{N-1}, each a lab.launch (sim node, data logger,
     NMR probe; no load frame) in its own namespace, driven case by case by the campaign dispatcher
     (scripts/run_campaign.py with option pool N). A lab's sim node that dies is restarted (respawn) and the
     dispatcher requeues its case. docs/ros.md, "A pool of labs".
       roslaunch pcc_lab lab_pool.launch workers:=2 threads:=1
       roslaunch pcc_lab lab_pool.launch workers:=4 machines:=$HOME/hosts.launch remote:="lab_2 lab_3"
     machines: a launch file of <machine> tags, one named after each remote lab (lab_2, lab_3 above), with
     address, user and env-loader (scripts/env_loader.sh of the install on that host); labs not listed in
     `remote` run on this machine. (roslaunch XML has no loop: launch/include/pool_labs.launch includes itself with workers - 1.) -->
<launch>
  <arg name="workers" default="2" doc="labs in the pool (lab_0 .. lab_{workers-1})"/>
  <arg name="machines" default=" " doc="launch file with the &lt;machine&gt; tags of the remote labs (' ' = every lab local)"/>
  <arg name="remote" default=" " doc="space-separated lab names that run on their &lt;machine&gt; (' ' = none: every lab here)"/>
  <arg name="threads" default="0" doc="OpenMP threads per lab (0 = the host's cores / its labs: the labs on this host, labs_per_remote_host on the others; results do not depend on it)"/>
  <arg name="labs_per_remote_host" default="1" doc="labs on each remote host (their share of its cores with threads 0)"/>
  <arg name="config" default="default" doc="pcc_sim_node config YAML of every lab ('default' = the package's config/default.yaml, on each lab's host)"/>
  <arg name="overrides" default=" " doc="config overrides of every lab, 'key=value key=value'"/>
  <arg name="output_dir" default="$(env HOME)/pcc_lab_results/pool" doc="each lab writes to &lt;output_dir&gt;/&lt;lab&gt; on its own host"/>
  <arg name="logger" default="true" doc="a data logger per lab"/>
  <arg name="nmr" default="false" doc="an NMR probe node per lab"/>
  <arg name="omp_wait_policy" default="PASSIVE" doc="OMP_WAIT_POLICY of the sim nodes (see lab.launch)"/>

  <include if="$(eval machines.strip() != '')" file="$(eval machines.strip())"/>
  <include file="$(find pcc_lab)/launch/include/pool_labs.launch">
    <arg name="workers" value="$(arg workers)"/>
    <arg name="remote" value="$(arg remote)"/>
    <arg name="threads" value="$(arg threads)"/>
    <arg name="labs_per_remote_host" value="$(arg labs_per_remote_host)"/>
    <arg name="labs_here" value="$(eval int(workers) - len(remote.split()))"/>
    <arg name="config" value="$(arg config)"/>
    <arg name="overrides" value="$(arg overrides)"/>
    <arg name="output_dir" value="$(arg output_dir)"/>
    <arg name="logger" value="$(arg logger)"/>
    <arg name="nmr" value="$(arg nmr)"/>
    <arg name="omp_wait_policy" value="$(arg omp_wait_policy)"/>
  </include>
</launch>
