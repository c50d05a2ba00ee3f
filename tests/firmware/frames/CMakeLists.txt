# Tests of firmware/frames: every FrameSource backend on files written by the test.
rapl_add_test(NAME frames_sources_test SOURCES frame_sources_test.cc
  LIBS rapl_firmware_frames LABELS unit)
rapl_add_test(NAME frames_hil_stream_allocation_test SOURCES hil_stream_allocation_test.cc
  LIBS rapl_firmware_frames rapl_test_allocation_guard LABELS unit)
