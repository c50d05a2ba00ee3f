# Tests of firmware/reward (the per-frame reward pipeline) and of rapl-runtime (docs/runtime.md).
rapl_add_test(NAME reward_image_resizer_test SOURCES image_resizer_test.cc
  LIBS rapl_firmware_reward rapl_shared_random opencv_imgproc opencv_core LABELS unit)
target_include_directories(reward_image_resizer_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
rapl_add_test(NAME reward_pipeline_test SOURCES reward_pipeline_test.cc
  LIBS rapl_firmware_reward rapl_shared_random LABELS unit)
# Counts allocations (tests/support/allocation_guard.h) around the whole per-frame path.
rapl_add_test(NAME reward_allocation_test SOURCES reward_allocation_test.cc
  LIBS rapl_firmware_reward rapl_shared_random rapl_test_allocation_guard LABELS unit)
# rapl-runtime end to end (firmware/runtime_cli), on files written by make_runtime_test_files.
if(NOT TARGET rapl-runtime)
  return()  # firmware/runtime_cli left out of a partial build (RAPL_EXCLUDE_DIRS)
endif()
add_executable(make_runtime_test_files make_runtime_test_files.cc)
target_link_libraries(make_runtime_test_files PRIVATE rapl_firmware_nn rapl_shared_artifact rapl_shared_random
  opencv_core opencv_imgcodecs opencv_videoio)
target_include_directories(make_runtime_test_files SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
rapl_add_cli_test(NAME runtime_cli_test
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/runtime_cli_test.sh $<TARGET_FILE:rapl-runtime>
          $<TARGET_FILE:make_runtime_test_files>
  LABELS integration TIMEOUT 120)
# The two load failures of issue 4 also as their own ctest entries (exit code 2 and the reader's
# message naming the check); a fixture writes the files once.
set(_rt_files ${CMAKE_CURRENT_BINARY_DIR}/runtime_cli_files)
add_test(NAME runtime_cli_files COMMAND make_runtime_test_files ${_rt_files})
set_tests_properties(runtime_cli_files PROPERTIES FIXTURES_SETUP runtime_files LABELS integration)
foreach(_case "truncated;truncated: file has [0-9]+ bytes, header says" "corrupt;bad checksum: section [0-9] .* CRC32C mismatch")
  list(GET _case 0 _name)
  list(GET _case 1 _regex)
  rapl_add_cli_test(NAME runtime_rejects_${_name}_artifact
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/exit_and_output.sh $<TARGET_FILE:rapl-runtime> reward
            --artifact ${_rt_files}/${_name}.rapl --video ${_rt_files}/ep.avi
    LABELS integration PASS_REGEX "exit=2 rapl-runtime: [^ ]*${_name}.rapl: ${_regex}")
  set_tests_properties(runtime_rejects_${_name}_artifact PROPERTIES FIXTURES_REQUIRED runtime_files)
endforeach()
