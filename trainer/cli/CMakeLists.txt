add_library(rapl_trainer_cli_support progress.cc)

# One file per group of subcommands; see commands.h.
add_executable(rapl main.cc sim_commands.cc data_commands.cc prefs_commands.cc learn_commands.cc export_commands.cc)
target_link_libraries(rapl PRIVATE
  rapl_trainer_sim rapl_trainer_prefs rapl_trainer_viz rapl_trainer_data rapl_trainer_cli_support
  rapl_trainer_learn rapl_trainer_report rapl_trainer_export rapl_trainer_graph rapl_trainer_io
  nlohmann_json::nlohmann_json
  CLI11::CLI11)
set_target_properties(rapl PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bin")
# The default --backbone of features, train rapl and eval: the file shipped in this source tree.
target_compile_definitions(rapl PRIVATE RAPL_SHIPPED_BACKBONE="${PROJECT_SOURCE_DIR}/trainer/models/small-resnet.pt")
