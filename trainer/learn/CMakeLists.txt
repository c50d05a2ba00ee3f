# Reward learning on libtorch (Debian's libtorch-dev). Torch headers stay inside this folder.
add_library(rapl_trainer_learn backbone.cc features.cc standardise.cc pretrain.cc ot_torch.cc rapl_model.cc rlhf.cc tcc.cc evaluate.cc experiment.cc
            report_figures.cc runs_report.cc)
target_link_libraries(rapl_trainer_learn
  PUBLIC ${TORCH_LIBRARIES} ${OpenCV_LIBS} rapl_trainer_data rapl_trainer_prefs
  PRIVATE rapl_trainer_io rapl_trainer_cli_support rapl_trainer_report rapl_shared
          nlohmann_json::nlohmann_json)
target_include_directories(rapl_trainer_learn SYSTEM PUBLIC ${TORCH_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
target_precompile_headers(rapl_trainer_learn PRIVATE <torch/torch.h>)
