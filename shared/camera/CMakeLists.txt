# rapl_shared_camera: the HIL camera wire protocol (versioned stream header, episode / frame /
# end-of-stream messages; encoder and bounds-checked reader) and the Unix / TCP stream sockets it
# travels on. STL and POSIX only. docs/camera.md.
add_library(rapl_shared_camera camera_encoder.cc camera_stream_reader.cc stream_socket.cc)
target_link_libraries(rapl_shared INTERFACE rapl_shared_camera)
