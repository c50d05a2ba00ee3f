rapl_add_test(NAME arm_task_test SOURCES task_test.cc LIBS rapl_hil_arm LABELS unit)
find_package(mujoco REQUIRED)  # the world test reads the compiled scene (needs libqhull-dev)
rapl_add_test(NAME arm_world_test SOURCES world_test.cc LIBS rapl_hil_arm mujoco::mujoco LABELS unit)
rapl_add_test(NAME arm_render_test SOURCES render_test.cc LIBS rapl_hil_arm LABELS unit)
rapl_add_test(NAME arm_behaviour_test SOURCES behaviour_test.cc LIBS rapl_hil_arm LABELS unit)
# Every scripted behaviour of both tasks and robots, 10 seeds each (about a minute): slow.
rapl_add_test(NAME arm_behaviour_outcomes_test SOURCES behaviour_outcomes_test.cc
  LIBS rapl_hil_arm LABELS slow)
