<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>maglev_bringup</name>
  <version>0.1.0</version>
  <description>Launch files and parameter files that bring up the maglev network for each vehicle, and a bridge that shows the live topics in Foxglove.</description>
  <maintainer email="maintainers@maglev.example.org">maglev maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>maglev_sim</exec_depend>
  <exec_depend>maglev_control</exec_depend>
  <exec_depend>maglev_monitor</exec_depend>
  <exec_depend>maglev_bag</exec_depend>
  <exec_depend>maglev_common</exec_depend>
  <exec_depend>maglev_msgs</exec_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
