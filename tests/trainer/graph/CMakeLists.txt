# OpenCV DNN is the independent float reference for the ONNX import (tests only).
find_package(OpenCV 4 REQUIRED COMPONENTS dnn)
rapl_add_test(NAME float_graph_test SOURCES float_graph_test.cc LIBS rapl_trainer_graph_float LABELS unit)
rapl_add_test(NAME onnx_import_test SOURCES onnx_import_test.cc LIBS rapl_trainer_graph_float opencv_dnn
              LABELS integration TIMEOUT 600)
rapl_add_test(NAME graph_backbone_test SOURCES graph_backbone_test.cc LIBS rapl_trainer_graph opencv_dnn
              rapl_test_support LABELS integration TIMEOUT 600)

# Fuzz target for the ONNX importer: a seeded replay driver runs it for a fixed count in every
# build, and with libFuzzer + ASan/UBSan when clang++ is available (the pattern of
# tests/shared/artifact).
add_executable(fuzz_onnx_import_replay fuzz_onnx_import.cc fuzz_onnx_replay_main.cc)
target_link_libraries(fuzz_onnx_import_replay PRIVATE rapl_trainer_graph_float)
rapl_add_cli_test(NAME fuzz_onnx_import_replay COMMAND $<TARGET_FILE:fuzz_onnx_import_replay> 3000 1
  LABELS unit TIMEOUT 120 PASS_REGEX "no failure")
find_program(RAPL_CLANGXX NAMES clang++ clang++-14)
if(RAPL_CLANGXX)
  set(_srcs)
  foreach(_f float_graph float_executor protobuf_wire onnx_proto onnx_import)
    list(APPEND _srcs ${PROJECT_SOURCE_DIR}/trainer/graph/${_f}.cc)
  endforeach()
  set(_bin ${CMAKE_CURRENT_BINARY_DIR}/fuzz_onnx_import_libfuzzer)
  set(_corpus ${CMAKE_CURRENT_BINARY_DIR}/fuzz_onnx_corpus)
  set(_includes -I${PROJECT_SOURCE_DIR})
  foreach(_d ${OpenCV_INCLUDE_DIRS} ${EIGEN3_INCLUDE_DIRS})
    list(APPEND _includes -isystem ${_d})
  endforeach()
  add_custom_command(OUTPUT ${_bin}
    COMMAND ${RAPL_CLANGXX} -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined
            -fno-sanitize-recover=undefined ${_includes}
            ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_onnx_import.cc ${_srcs} -lopencv_imgproc -lopencv_core -o ${_bin}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_onnx_import.cc ${_srcs}
    COMMENT "clang++ libFuzzer target fuzz_onnx_import" VERBATIM)
  add_custom_target(fuzz_onnx_import ALL DEPENDS ${_bin})
  rapl_add_cli_test(NAME fuzz_onnx_import_libfuzzer
    COMMAND sh -c "mkdir -p ${_corpus} && $<TARGET_FILE:fuzz_onnx_import_replay> --write-seed ${_corpus} && ${_bin} -runs=3000 -seed=1 -max_len=16384 ${_corpus}"
    LABELS unit TIMEOUT 180 PASS_REGEX "Done 3000 runs")
endif()
