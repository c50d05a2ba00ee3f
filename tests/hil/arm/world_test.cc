// The MuJoCo scene: composition, start state, actuators tracking set-points, objects at rest.
#include "hil/sim/arm/world.h"

#include <gtest/gtest.h>

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>

#include "hil/sim/arm/controller.h"
#include "hil/sim/arm/scene.h"
#include "hil/sim/arm/task.h"

namespace rapl::arm {
namespace {

class ArmWorldTest : public ::testing::TestWithParam<Robot> {};

TEST_P(ArmWorldTest, ObjectsRestOnTheTableAndTheArmHoldsStill) {
  Rng rng(3);
  const InitialState init = initial_state(Task::kClutter, GetParam(), rng);
  World world(Task::kClutter, GetParam(), init);
  const Snapshot s0 = world.snapshot();
  ASSERT_EQ(s0.objects_W.size(), 6u);
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(s0.objects_W[i][2], WorldSpec::kTableTopZ + object_size(Task::kClutter, i)[2] / 2, 0.002);
    EXPECT_EQ(s0.objects_W[i], s0.objects_start_W[i]);
  }
  for (int t = 0; t < 10; ++t) world.step(init.q_rad);
  const Snapshot s1 = world.snapshot();
  for (int j = 0; j < 7; ++j) EXPECT_NEAR(s1.q_rad[j], init.q_rad[j], 0.01) << "joint " << j;
  for (int i = 0; i < 6; ++i)
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(s1.objects_W[i][k], s0.objects_W[i][k], 1e-3);
  EXPECT_EQ(gt_reward(s1) < 0, true);
}

TEST_P(ArmWorldTest, DifferentialIkMovesTheToolWhereAsked) {
  Rng rng(4);
  const InitialState init = initial_state(Task::kGroup, GetParam(), rng);
  World world(Task::kGroup, GetParam(), init);
  const DiffIkController ik(GetParam());
  // A point in the air, 5 cm nearer the goal, 10 cm to the side and lower than the start,
  // but well above the table.
  const Vec3 start = world.snapshot().tool_W;
  const Vec3 goal{start[0] - 0.05, start[1] + 0.10,
                  std::max(start[2] - 0.05, WorldSpec::kTableTopZ + 0.08)};
  JointVector q = init.q_rad;
  for (int t = 0; t < 20; ++t) {
    q = ik.command(q, goal);
    world.step(q);
  }
  const Vec3 tool = world.snapshot().tool_W;
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(tool[k], goal[k], 0.01) << "axis " << k;
}

TEST_P(ArmWorldTest, SceneHasTheRobotAtItsBaseAndTheCamera) {
  const std::string xml = scene_mjcf(Task::kGroup, GetParam());
  EXPECT_NE(xml.find("name=\"third_person\""), std::string::npos);
  EXPECT_NE(xml.find("fovy=\"57\""), std::string::npos);
  const std::array<double, 3> base = robot_base(GetParam());
  const std::string mount = GetParam() == Robot::kPanda ? "pos=\"1 0 0\"" : "pos=\"1.3 0 0\"";
  EXPECT_NE(xml.find("name=\"robot_mount\" " + mount), std::string::npos);
  // Tool position from the shared kinematic model equals the world's at the start.
  Rng rng(1);
  const InitialState init = initial_state(Task::kGroup, GetParam(), rng);
  World world(Task::kGroup, GetParam(), init);
  const Vec3 tool = tool_position(GetParam(), init.q_rad);
  EXPECT_NEAR(world.snapshot().tool_W[0], tool[0], 1e-3);
  // The arm reaches towards -x: the tool is between the base and the table's far edge.
  EXPECT_LT(tool[0], base[0]);
}

// The compiled scene against the numbers of ARCHITECTURE.md §4 and docs/arm-world.md, written
// out here rather than taken from WorldSpec: table, goal strip and camera.
TEST_P(ArmWorldTest, CompiledSceneHasTheTableStripAndCameraOfTheDesign) {
  for (const Task task : {Task::kGroup, Task::kClutter}) {
    const mjModel* m = scene_model(task, GetParam());
    ASSERT_NE(m, nullptr);
    const int table = mj_name2id(m, mjOBJ_GEOM, "table"), strip = mj_name2id(m, mjOBJ_GEOM, "goal_strip");
    ASSERT_GE(table, 0);
    ASSERT_GE(strip, 0);
    ASSERT_EQ(m->geom_bodyid[table], 0);  // both in the world body: geom_pos is in the world frame
    ASSERT_EQ(m->geom_bodyid[strip], 0);
    const mjtNum* ts = m->geom_size + 3 * table;
    const mjtNum* tp = m->geom_pos + 3 * table;
    EXPECT_NEAR(2 * ts[0], 0.6, 1e-9);  // 0.6 x 1.5 m top centred at (0.5, 0)
    EXPECT_NEAR(2 * ts[1], 1.5, 1e-9);
    EXPECT_NEAR(tp[0], 0.5, 1e-9);
    EXPECT_NEAR(tp[1], 0.0, 1e-9);
    EXPECT_NEAR(tp[2] + ts[2], 0.37, 1e-9);  // top surface at z = 0.37
    const mjtNum* ss = m->geom_size + 3 * strip;
    const mjtNum* sp = m->geom_pos + 3 * strip;
    EXPECT_NEAR(sp[0] - ss[0], 0.2, 1e-9);  // the strip spans x in [0.2, 0.4], the table's width
    EXPECT_NEAR(sp[0] + ss[0], 0.4, 1e-9);
    EXPECT_NEAR(2 * ss[1], 1.5, 1e-9);
    EXPECT_NEAR(sp[2] - ss[2], 0.37, 1e-9);  // lying on the table top
    EXPECT_EQ(m->geom_contype[strip], 0);    // visual only
    EXPECT_EQ(m->geom_conaffinity[strip], 0);

    const int cam = mj_name2id(m, mjOBJ_CAMERA, "third_person");
    ASSERT_GE(cam, 0);
    EXPECT_NEAR(m->cam_pos[3 * cam + 0], 0.35, 1e-6);
    EXPECT_NEAR(m->cam_pos[3 * cam + 1], 0.0, 1e-6);
    EXPECT_NEAR(m->cam_pos[3 * cam + 2], 1.1, 1e-6);
    EXPECT_NEAR(m->cam_fovy[cam], 57.0, 1e-9);
    // A MuJoCo camera looks along its frame's -z; image right is its +x.
    mjtNum r[9];
    mju_quat2Mat(r, m->cam_quat + 4 * cam);
    const double n = std::sqrt(0.8 * 0.8 + 1.5 * 1.5);
    EXPECT_NEAR(-r[2], 0.8 / n, 1e-3);  // column z of the rotation, negated: the view direction
    EXPECT_NEAR(-r[5], 0.0, 1e-3);
    EXPECT_NEAR(-r[8], -1.5 / n, 1e-3);
    EXPECT_NEAR(r[3], -1.0, 1e-3);      // column x (row-major r): image right = world -y
  }
}

INSTANTIATE_TEST_SUITE_P(Robots, ArmWorldTest, ::testing::Values(Robot::kPanda, Robot::kIiwa),
                         [](const auto& info) { return std::string(robot_name(info.param)); });

TEST(ArmWorld, WrongObjectCountIsRejected) {
  Rng rng(0);
  InitialState init = initial_state(Task::kGroup, Robot::kPanda, rng);
  EXPECT_THROW(World(Task::kClutter, Robot::kPanda, init), std::invalid_argument);
}

}  // namespace
}  // namespace rapl::arm
