# The real-kernel HIL run: hil/qemu/run (a script: boots Debian's kernel in qemu, runs the scenario
# suite on vcan0 with candump recording the bus) and rapl-hil-qemu-check, which checks candump's
# capture against rapl-arm's own frame log (docs/hil.md, "Real kernel: qemu").
add_library(rapl_hil_qemu_check capture_check.cc verdict.cc)
target_link_libraries(rapl_hil_qemu_check PUBLIC rapl_firmware_canopen rapl_firmware_can rapl_shared_can)
add_executable(rapl-hil-qemu-check main.cc)
target_link_libraries(rapl-hil-qemu-check PRIVATE rapl_hil_qemu_check CLI11::CLI11)
