<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>maglev_monitor</name>
  <version>0.1.0</version>
  <description>Rolling Degree of Nonlinearity and CDN by the Hilbert-Huang transform (pure library), the monitor node and offline analysis.</description>
  <maintainer email="maintainers@maglev.example.org">maglev maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>maglev_msgs</exec_depend>
  <exec_depend>maglev_common</exec_depend>
  <exec_depend>maglev_bag</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
