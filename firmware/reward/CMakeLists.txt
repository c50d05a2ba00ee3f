# rapl_firmware_reward: the per-frame reward pipeline (preprocess, int8 encoder, streaming OT
# against the artifact's reference set) and its allocation-free resize. docs/runtime.md.
# Depends on firmware/nn, shared/ and the cv-free FrameView of firmware/frames (no OpenCV here).
add_library(rapl_firmware_reward frame_status.cc image_resizer.cc reward_pipeline.cc)
target_link_libraries(rapl_firmware_reward PUBLIC rapl_firmware_nn rapl_firmware_frame_view rapl_shared_ot
  rapl_shared_artifact)
