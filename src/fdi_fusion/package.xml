<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>fdi_fusion</name>
  <version>0.1.0</version>
  <description>EKF-to-parity coupling and fault/isolation decisions for the actuator (Crepin and Kress, section 5): a ROS-free decision core; the fusion_node follows.</description>
  <maintainer email="fdi-team@example.org">FDI team</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>actuator_sim</exec_depend>
  <exec_depend>actuator_ekf</exec_depend>
  <exec_depend>actuator_parity</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-numba</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <!-- pip only (Dask distributed, with dask): installed by ros2_ws/setup.sh -->
  <exec_depend>python3-distributed</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
