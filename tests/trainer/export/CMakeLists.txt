rapl_add_test(NAME export_quantize_test SOURCES quantize_test.cc
  LIBS rapl_trainer_export_quant rapl_firmware_nn LABELS unit)
rapl_add_cli_test(NAME export_cli_test
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/export_cli_test.sh $<TARGET_FILE:rapl> $<TARGET_FILE:rapl-runtime>
          ${PROJECT_SOURCE_DIR}/trainer/models/small-resnet.pt
  LABELS integration TIMEOUT 600 PASS_REGEX "all export checks passed")
rapl_add_test(NAME export_onnx_fidelity_test SOURCES onnx_fidelity_test.cc
  LIBS rapl_trainer_export_quant rapl_firmware_nn LABELS integration TIMEOUT 600)
