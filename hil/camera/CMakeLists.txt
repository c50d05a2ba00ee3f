# rapl-hil-camera: the simulated camera. Renders episodes of the 2D pushing world or the tabletop
# arm and serves them to one reader over the camera protocol of shared/camera (docs/camera.md,
# docs/hil.md). The firmware reads it as a process across a socket (ARCHITECTURE.md section 2).
add_library(rapl_hil_camera simulated_scene.cc send_queue.cc camera_server.cc)
target_link_libraries(rapl_hil_camera PUBLIC rapl_hil_push2d rapl_hil_arm rapl_shared_camera Threads::Threads)
add_executable(rapl-hil-camera main.cc)
target_link_libraries(rapl-hil-camera PRIVATE rapl_hil_camera CLI11::CLI11)
