rapl_add_cli_test(NAME rapl_cli_test
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:rapl>
  LABELS integration)
rapl_add_test(NAME progress_test SOURCES progress_test.cc LIBS rapl_trainer_cli_support LABELS unit)
