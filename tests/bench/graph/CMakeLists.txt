# Float ResNet-18 @112 on the ONNX fixture: OpenCV DNN fp32 (one thread) vs the FloatExecutor
# (built, never run by ctest). Figures and command: docs/onnx.md.
find_package(OpenCV 4 REQUIRED COMPONENTS dnn)
rapl_add_benchmark(NAME graph_float_bench SOURCES float_bench.cc LIBS rapl_trainer_graph_float rapl_trainer_export_quant rapl_firmware_nn opencv_dnn)
