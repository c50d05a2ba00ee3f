# rapl_firmware_frames: the FrameSource interface and its backends (video file, image folder,
# V4L2 camera through OpenCV, in-process HIL stream, and the HIL camera's socket feeding such a
# stream from rapl-hil-camera over shared/camera's protocol), docs/runtime.md. OpenCV for capture only.
# rapl_firmware_frame_view: the cv-free FrameView the reward pipeline consumes (header only).
add_library(rapl_firmware_frame_view INTERFACE)
add_library(rapl_firmware_frames
  frame_source.cc video_file_source.cc image_folder_source.cc v4l2_camera_source.cc hil_frame_stream.cc
  socket_camera_source.cc)
target_link_libraries(rapl_firmware_frames PUBLIC rapl_firmware_frame_view opencv_core opencv_imgcodecs
  opencv_videoio rapl_shared_camera Threads::Threads)
target_include_directories(rapl_firmware_frames SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
