<?xml version="1.0"?>
<!-- Example machine file for launch/lab_pool.launch (machines:=FILE): one <machine> per remote lab, named after
     the lab; labs sharing an address share that host. Copy, set the addresses, users and the env-loader
     path of each host's install, then
       roslaunch pcc_lab lab_pool.launch workers:=4 machines:=$HOME/hosts.launch remote:="lab_2 lab_3" labs_per_remote_host:=2
     Each host needs ssh key access from this one (and an entry in ~/.ssh/known_hosts), the package built or
     installed, and its own address in ~/.pcc_lab_host.env (export ROS_IP=...). README, "Running a campaign
     on several machines". ROS 1 has no authentication: a trusted network only. -->
<launch>
  <machine name="lab_2" address="host-b.example" user="lab"
           env-loader="/opt/pcc_lab/share/pcc_lab/scripts/env_loader.sh" timeout="30"/>
  <machine name="lab_3" address="host-b.example" user="lab"
           env-loader="/opt/pcc_lab/share/pcc_lab/scripts/env_loader.sh" timeout="30"/>
</launch>
