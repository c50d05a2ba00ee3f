# int8 export (docs/export.md).
#  - rapl_trainer_export_quant: calibration and quantization of a FloatGraph (no torch).
#  - rapl_trainer_export: `rapl export` itself (model + backbone + demos -> artifact; libtorch).
add_library(rapl_trainer_export_quant calibrate.cc quantize_graph.cc)
target_link_libraries(rapl_trainer_export_quant PUBLIC rapl_trainer_graph_float rapl_shared)

add_library(rapl_trainer_export export.cc)
target_link_libraries(rapl_trainer_export
  PUBLIC rapl_trainer_export_quant
  PRIVATE rapl_trainer_graph rapl_trainer_learn rapl_trainer_data)
target_precompile_headers(rapl_trainer_export PRIVATE <torch/torch.h>)
