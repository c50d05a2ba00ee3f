# The real-kernel HIL run (docs/hil.md, "Real kernel: qemu").
# Unit: the capture check on hand-made logs (every way the bus can be wrong is caught).
rapl_add_test(NAME hil_qemu_capture_check_test SOURCES capture_check_test.cc LIBS rapl_hil_qemu_check
  LABELS unit TIMEOUT 30)
# Unit: which failed scenarios count as emulation timing.
rapl_add_test(NAME hil_qemu_verdict_test SOURCES verdict_test.cc LIBS rapl_hil_qemu_check LABELS unit TIMEOUT 30)
# qemu: boots Debian's kernel under TCG, runs the scenario suite on vcan0 with candump recording
# the bus, then checks every capture against rapl-arm's own frame log. Alone on the machine
# (RUN_SERIAL): the scenarios run in real time inside an emulator.
rapl_add_cli_test(NAME hil_qemu_scenarios
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_qemu_scenarios.sh ${PROJECT_SOURCE_DIR}/hil/qemu/run ${PROJECT_BINARY_DIR}
          $<TARGET_FILE:rapl-hil-qemu-check> ${CMAKE_CURRENT_BINARY_DIR}/qemu-results
  LABELS qemu TIMEOUT 240)
set_tests_properties(hil_qemu_scenarios PROPERTIES RUN_SERIAL TRUE)
# qemu: the kernel's vivid V4L2 test driver read by rapl-runtime's camera source (OpenCV CAP_V4L2):
# 30 frames rewarded in order, the device named, /dev/video9 refused naming it. About 45 s.
# Needs the firmware's test files (left out when RAPL_EXCLUDE_DIRS drops firmware).
if(TARGET make_runtime_test_files)
  rapl_add_cli_test(NAME hil_qemu_camera
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_qemu_camera.sh ${PROJECT_SOURCE_DIR}/hil/qemu/run ${PROJECT_BINARY_DIR}
            $<TARGET_FILE:make_runtime_test_files> ${CMAKE_CURRENT_BINARY_DIR}/qemu-camera-results
    LABELS qemu TIMEOUT 300)
  set_tests_properties(hil_qemu_camera PROPERTIES RUN_SERIAL TRUE)
endif()
