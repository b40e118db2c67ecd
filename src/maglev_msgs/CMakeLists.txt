cmake_minimum_required(VERSION 3.16)
project(maglev_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(std_msgs REQUIRED)
find_package(geometry_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/SensorFrame.msg"
  "msg/ControlVoltage.msg"
  "msg/ControlVoltageBatch.msg"
  "msg/ControlPoint.msg"
  "msg/VehicleLayout.msg"
  "msg/BodyAccelerations.msg"
  "msg/MagnetForces.msg"
  "msg/SimulationEvent.msg"
  "msg/ChannelDn.msg"
  "msg/DnArray.msg"
  "msg/CdnStatus.msg"
  "msg/CdnAlarm.msg"
  "msg/RideComfort.msg"
  "msg/GuidewayLoad.msg"
  "msg/GuidewayDeflection.msg"
  "msg/GuidewaySpans.msg"
  DEPENDENCIES builtin_interfaces std_msgs geometry_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
