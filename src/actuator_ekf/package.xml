<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>actuator_ekf</name>
  <version>0.1.0</version>
  <description>Continuous-discrete EKF parameter estimation for the actuator's DDV and tandem cylinder (Crepin and Kress, section 3), as a ROS-free core and an ekf_node.</description>
  <maintainer email="fdi-team@example.org">FDI team</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>actuator_sim</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-numba</exec_depend>
  <exec_depend>python3-filterpy</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
