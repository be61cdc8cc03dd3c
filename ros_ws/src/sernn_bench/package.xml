<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>sernn_bench</name>
  <version>0.1.0</version>
  <description>Benchmarks of the identification cores: chapter 6 and the PUMA identification of 5.4.6, the any-units suite, the field's online learners, timing.</description>
  <maintainer email="maintainers@sernn-ros.dev">sernn_ros maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>sernn_ident</exec_depend>
  <exec_depend>puma_sim</exec_depend>
  <exec_depend>sernn_experiment</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>sernn_node_common</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
