# Peers RSOI's tests talk to, built from what the other side would have — never from RSOI's code.
# crtk_psm_peer: a simulated dVRK PSM over ROS 2 topics, a native Cyclone C program compiled by
# idlc from the ROS 2 IDL RSOI ships (libraries/ros2/idl).
find_package(CycloneDDS REQUIRED)
set(rsoi_ros2_idl_dir ${PROJECT_SOURCE_DIR}/libraries/ros2/idl)
idlc_generate(TARGET rsoi_peer_ros2_idl
              FILES ${rsoi_ros2_idl_dir}/builtin_interfaces.idl ${rsoi_ros2_idl_dir}/std_msgs.idl
                    ${rsoi_ros2_idl_dir}/geometry_msgs.idl ${rsoi_ros2_idl_dir}/crtk_msgs.idl
              INCLUDES ${rsoi_ros2_idl_dir})
add_executable(crtk_psm_peer crtk_psm_peer.c)
target_link_libraries(crtk_psm_peer PRIVATE rsoi_peer_ros2_idl CycloneDDS::ddsc m)
set_target_properties(crtk_psm_peer PROPERTIES C_STANDARD 11)
