# Float encoder graphs (FloatGraph): ONNX import, trainer backbones -> FloatGraph, the float
# reference executor, and a torch Backbone running a FloatGraph.
#  - rapl_trainer_graph_float: no torch (FloatGraph, executor, protobuf/ONNX import); what a
#    cross-check tool, the fuzz target and the benchmark need.
#  - rapl_trainer_graph: adds from_backbone and graph_backbone (libtorch, via rapl_trainer_learn).
add_library(rapl_trainer_graph_float float_graph.cc float_executor.cc protobuf_wire.cc onnx_proto.cc onnx_import.cc)
target_link_libraries(rapl_trainer_graph_float PUBLIC opencv_core opencv_imgproc Eigen3::Eigen rapl_shared)
target_include_directories(rapl_trainer_graph_float SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})

add_library(rapl_trainer_graph from_backbone.cc graph_backbone.cc)
target_link_libraries(rapl_trainer_graph PUBLIC rapl_trainer_graph_float rapl_trainer_learn)
