# Helpers shared by every folder of the build.

# Adds every direct child folder of the current source folder that holds a CMakeLists.txt,
# in sorted order, so that a new domain folder joins the build without editing its parent.
# RAPL_EXCLUDE_DIRS (a list of paths relative to the repository root) leaves folders out, for
# partial builds while a folder is being worked on.
set(RAPL_EXCLUDE_DIRS "" CACHE STRING "Folders (relative to the repo root) left out of the build")
macro(rapl_add_child_dirs)
  file(GLOB _rapl_children LIST_DIRECTORIES true CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*")
  list(SORT _rapl_children)
  foreach(_rapl_child IN LISTS _rapl_children)
    file(RELATIVE_PATH _rapl_rel "${PROJECT_SOURCE_DIR}" "${_rapl_child}")
    if(IS_DIRECTORY "${_rapl_child}" AND EXISTS "${_rapl_child}/CMakeLists.txt"
       AND NOT _rapl_rel IN_LIST RAPL_EXCLUDE_DIRS)
      add_subdirectory("${_rapl_child}")
    endif()
  endforeach()
endmacro()

# rapl_add_test(NAME <name> SOURCES <files...> [LIBS <targets...>] LABELS <labels...>
#               [TIMEOUT <seconds>] [WORKING_DIRECTORY <dir>])
# One GoogleTest executable; every TEST in it becomes a ctest test carrying the labels
# (unit, integration, hil, qemu, slow).
function(rapl_add_test)
  cmake_parse_arguments(T "" "NAME;TIMEOUT;WORKING_DIRECTORY" "SOURCES;LIBS;LABELS" ${ARGN})
  if(NOT T_NAME OR NOT T_SOURCES OR NOT T_LABELS)
    message(FATAL_ERROR "rapl_add_test needs NAME, SOURCES and LABELS")
  endif()
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  if(NOT T_WORKING_DIRECTORY)
    set(T_WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
  endif()
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${T_NAME} PRIVATE
    RAPL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    RAPL_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${T_NAME}
    DISCOVERY_MODE PRE_TEST
    # Listing a libtorch test's cases loads libtorch; on a busy 2-core machine that alone can
    # take longer than CMake's default 5 s.
    DISCOVERY_TIMEOUT 120
    WORKING_DIRECTORY "${T_WORKING_DIRECTORY}"
    PROPERTIES LABELS "${T_LABELS}" TIMEOUT ${T_TIMEOUT})
endfunction()

# rapl_add_cli_test(NAME <name> COMMAND <cmd...> LABELS <labels...>
#                   [PASS_REGEX <regex>] [FAIL_REGEX <regex>] [WILL_FAIL])
# A test that runs one of the project's programs, for command-line behaviour and exit codes.
function(rapl_add_cli_test)
  cmake_parse_arguments(T "WILL_FAIL" "NAME;PASS_REGEX;FAIL_REGEX;TIMEOUT" "COMMAND;LABELS" ${ARGN})
  add_test(NAME ${T_NAME} COMMAND ${T_COMMAND})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  set_tests_properties(${T_NAME} PROPERTIES LABELS "${T_LABELS}" TIMEOUT ${T_TIMEOUT})
  if(T_PASS_REGEX)
    set_tests_properties(${T_NAME} PROPERTIES PASS_REGULAR_EXPRESSION "${T_PASS_REGEX}")
  endif()
  if(T_FAIL_REGEX)
    set_tests_properties(${T_NAME} PROPERTIES FAIL_REGULAR_EXPRESSION "${T_FAIL_REGEX}")
  endif()
  if(T_WILL_FAIL)
    set_tests_properties(${T_NAME} PROPERTIES WILL_FAIL TRUE)
  endif()
endfunction()

# rapl_add_benchmark(NAME <name> SOURCES <files...> [LIBS <targets...>])
# A Google Benchmark program in tests/bench: built, never run by ctest.
function(rapl_add_benchmark)
  cmake_parse_arguments(B "" "NAME" "SOURCES;LIBS" ${ARGN})
  if(NOT RAPL_BUILD_BENCHMARKS)
    return()
  endif()
  add_executable(${B_NAME} ${B_SOURCES})
  target_link_libraries(${B_NAME} PRIVATE ${B_LIBS} benchmark::benchmark benchmark::benchmark_main)
  target_compile_definitions(${B_NAME} PRIVATE RAPL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set_target_properties(${B_NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bench")
endfunction()
