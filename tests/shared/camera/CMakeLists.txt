# Tests of shared/camera: the HIL camera protocol and its sockets (docs/camera.md).
rapl_add_test(NAME camera_protocol_test SOURCES camera_protocol_test.cc
  LIBS rapl_shared_camera rapl_shared_random LABELS unit TIMEOUT 60)
rapl_add_test(NAME camera_stream_socket_test SOURCES stream_socket_test.cc
  LIBS rapl_shared_camera Threads::Threads LABELS unit TIMEOUT 60)
# libFuzzer target of the reader, built when clang++ is available (as tests/firmware/fuzz does);
# the g++ build covers the same invariants with CameraProtocol.RandomCorruptionNeverCrashesOrBreaksLimits.
find_program(RAPL_CLANGXX NAMES clang++ clang++-14)
if(RAPL_CLANGXX)
  set(_cam_fuzz_src ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_camera_stream.cc)
  set(_cam_fuzz_lib ${PROJECT_SOURCE_DIR}/shared/camera/camera_stream_reader.cc
      ${PROJECT_SOURCE_DIR}/shared/camera/camera_encoder.cc)
  set(_cam_fuzz_bin ${CMAKE_CURRENT_BINARY_DIR}/fuzz_camera_stream_libfuzzer)
  add_custom_command(OUTPUT ${_cam_fuzz_bin}
    COMMAND ${RAPL_CLANGXX} -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
            -I${PROJECT_SOURCE_DIR} ${_cam_fuzz_src} ${_cam_fuzz_lib} -o ${_cam_fuzz_bin}
    DEPENDS ${_cam_fuzz_src} ${_cam_fuzz_lib}
    COMMENT "clang++ libFuzzer target fuzz_camera_stream" VERBATIM)
  add_custom_target(fuzz_camera_stream ALL DEPENDS ${_cam_fuzz_bin})
  rapl_add_cli_test(NAME fuzz_camera_stream_libfuzzer COMMAND ${_cam_fuzz_bin} -runs=20000 -seed=1 -max_len=2048
    LABELS unit TIMEOUT 120 PASS_REGEX "Done 20000 runs")
endif()
