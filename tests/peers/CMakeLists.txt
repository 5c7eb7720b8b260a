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

# link_emulator: delay and loss on a link for kernels without tc's netem, from netfilter's NFQUEUE
# (Debian's libnetfilter-queue); used by the two-hosts tests (tests/integration/multiprocess).
find_package(PkgConfig REQUIRED)
pkg_check_modules(NETFILTER_QUEUE IMPORTED_TARGET libnetfilter_queue)
if(NETFILTER_QUEUE_FOUND)
  add_executable(link_emulator link_emulator.c)
  target_link_libraries(link_emulator PRIVATE PkgConfig::NETFILTER_QUEUE)
  set_target_properties(link_emulator PROPERTIES C_STANDARD 11)
else()
  message(STATUS "libnetfilter-queue not found: no link_emulator (scripts/setup installs it)")
endif()
