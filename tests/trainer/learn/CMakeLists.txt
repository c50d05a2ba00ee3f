rapl_add_test(NAME backbone_test SOURCES backbone_test.cc LIBS rapl_trainer_learn rapl_test_support LABELS unit TIMEOUT 600)
rapl_add_test(NAME ot_torch_test SOURCES ot_torch_test.cc LIBS rapl_trainer_learn rapl_shared LABELS unit TIMEOUT 600)
rapl_add_test(NAME rapl_train_test SOURCES rapl_train_test.cc LIBS rapl_trainer_learn rapl_test_support LABELS unit TIMEOUT 600)
rapl_add_test(NAME standardise_test SOURCES standardise_test.cc LIBS rapl_trainer_learn LABELS unit TIMEOUT 600)
rapl_add_test(NAME tcc_test SOURCES tcc_test.cc LIBS rapl_trainer_learn rapl_shared LABELS unit TIMEOUT 600)
rapl_add_test(NAME report_test SOURCES report_test.cc LIBS rapl_trainer_learn rapl_trainer_report rapl_test_support nlohmann_json::nlohmann_json LABELS unit TIMEOUT 600)
rapl_add_cli_test(NAME e2e_eval_test
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e_eval_test.sh $<TARGET_FILE:rapl> ${PROJECT_SOURCE_DIR}/trainer/models/small-resnet.pt
  LABELS slow TIMEOUT 900 PASS_REGEX "e2e eval passed")
rapl_add_cli_test(NAME pretrain_cli_test
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/pretrain_cli_test.sh $<TARGET_FILE:rapl>
  LABELS integration TIMEOUT 300 PASS_REGEX "all pretrain checks passed")
rapl_add_cli_test(NAME reward_targets_test
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/reward_targets_test.sh ${PROJECT_SOURCE_DIR}/scripts/reward-targets
  LABELS unit TIMEOUT 60 PASS_REGEX "all reward-targets checks passed")
rapl_add_cli_test(NAME scripts_lib_test
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts_lib_test.sh ${PROJECT_SOURCE_DIR}/scripts/lib.sh
  LABELS unit TIMEOUT 60 PASS_REGEX "all scripts lib checks passed")
