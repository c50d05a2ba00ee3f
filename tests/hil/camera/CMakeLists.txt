# Tests of hil/camera (rapl-hil-camera) and of the runtime's source for it
# (firmware/frames/socket_camera_source.h), docs/hil.md "Camera".
rapl_add_test(NAME hil_camera_send_queue_test SOURCES send_queue_test.cc LIBS rapl_hil_camera LABELS unit TIMEOUT 60)
rapl_add_test(NAME hil_camera_server_test SOURCES camera_server_test.cc LIBS rapl_hil_camera LABELS unit TIMEOUT 180)
rapl_add_test(NAME hil_camera_socket_source_test SOURCES socket_camera_source_test.cc
  LIBS rapl_firmware_frames rapl_shared_camera LABELS unit TIMEOUT 60)
# The camera as a process with a reader that stops reading (hang guards only, no timing asserts).
rapl_add_test(NAME hil_camera_process_test SOURCES camera_process_test.cc LIBS rapl_shared_camera LABELS hil TIMEOUT 180)
target_compile_definitions(hil_camera_process_test PRIVATE RAPL_HIL_CAMERA="$<TARGET_FILE:rapl-hil-camera>")
add_dependencies(hil_camera_process_test rapl-hil-camera)
# rapl-hil-camera feeding rapl-runtime reward --source hil:... with a small synthetic artifact.
if(TARGET rapl-runtime AND TARGET make_runtime_test_files)
  rapl_add_cli_test(NAME hil_camera_runtime_test
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/camera_runtime_test.sh $<TARGET_FILE:rapl-hil-camera>
            $<TARGET_FILE:rapl-runtime> $<TARGET_FILE:make_runtime_test_files>
    LABELS integration hil TIMEOUT 300)
endif()
