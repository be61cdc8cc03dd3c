<!-- The closed loop in XML: the three nodes with their params files, under a namespace.
     ros2 launch sernn_experiment closed_loop.launch.xml [namespace:=/arm1] [mode:=realtime]
         [sim_params:=F] [ident_params:=F] [controller_params:=F] [duration:=S]
     (scenarios, recording, exit with the sim: closed_loop.launch.py). Under a namespace the
     loop's sim time is <namespace>/clock; give namespace with a leading '/'. -->
<launch>
  <arg name="namespace" default="" description="namespace of the loop (e.g. /arm1)"/>
  <arg name="sim_params" default="$(find-pkg-share puma_sim)/config/puma_sim.yaml"/>
  <arg name="ident_params" default="$(find-pkg-share sernn_ident)/config/sernn_ident.yaml"/>
  <arg name="controller_params"
       default="$(find-pkg-share loq_controller)/config/loq_controller.yaml"/>
  <arg name="mode" default="lockstep" description="the sim's timing: lockstep or realtime"/>
  <arg name="duration" default="0.0" description="the sim's duration [s]; 0: until stopped"/>
  <group>
    <push-ros-namespace namespace="$(var namespace)"/>
    <set_remap from="/clock" to="$(var namespace)/clock"/>
    <node pkg="sernn_ident" exec="sernn_ident" output="screen">
      <param from="$(var ident_params)"/>
    </node>
    <node pkg="loq_controller" exec="loq_controller" output="screen">
      <param from="$(var controller_params)"/>
    </node>
    <node pkg="puma_sim" exec="puma_sim" output="screen">
      <param from="$(var sim_params)"/>
      <param name="mode" value="$(var mode)"/>
      <param name="min_state_subscribers" value="2"/>
      <param name="duration" value="$(var duration)"/>
    </node>
  </group>
</launch>
