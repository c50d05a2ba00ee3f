// GT rewards, goal distance and privileged state of the arm tasks on hand-built states.
#include "hil/sim/arm/task.h"

#include <gtest/gtest.h>

#include <cmath>

namespace rapl::arm {
namespace {

Snapshot group_state(Vec3 red, Vec3 green) {
  Snapshot s;
  s.task = Task::kGroup;
  s.objects_W = {red, green};
  s.objects_start_W = s.objects_W;
  return s;
}

TEST(ArmTask, GoalDistanceIsZeroOnTheStripAndHorizontalOutside) {
  EXPECT_EQ(goal_distance({0.30, 0.0, 0.4}), 0.0);
  EXPECT_EQ(goal_distance({0.40, 0.7, 0.4}), 0.0);  // on the goal line, near the table edge
  EXPECT_NEAR(goal_distance({0.55, 0.1, 0.4}), 0.15, 1e-12);
  EXPECT_NEAR(goal_distance({0.10, 0.0, 0.9}), 0.10, 1e-12);  // height does not count
  EXPECT_NEAR(goal_distance({0.43, 0.79, 0.4}), std::hypot(0.03, 0.04), 1e-12);
  EXPECT_TRUE(in_goal({0.35, 0.0, 0.4}));
  EXPECT_FALSE(in_goal({0.41, 0.0, 0.4}));
}

TEST(ArmTask, GroupRewardIsWorstGoalDistancePlusSeparation) {
  // Both on the strip, touching: only the separation counts.
  EXPECT_NEAR(gt_reward(group_state({0.35, 0.0, 0.40}, {0.30, 0.0, 0.40})), -0.05, 1e-12);
  // Start-like layout: red 0.25 from the goal, green 0.13; 3-D separation.
  const Snapshot s = group_state({0.65, 0.0, 0.40}, {0.53, 0.05, 0.395});
  const double sep = std::sqrt(0.12 * 0.12 + 0.05 * 0.05 + 0.005 * 0.005);
  EXPECT_NEAR(gt_reward(s), -0.25 - sep, 1e-12);
  // Moving the far object closer to the goal and to the other one raises the reward.
  EXPECT_GT(gt_reward(group_state({0.58, 0.04, 0.40}, {0.53, 0.05, 0.395})), gt_reward(s));
}

TEST(ArmTask, ClutterPenalisesMovedCubesByAColumnOfTheirDisplacement) {
  Snapshot s;
  s.task = Task::kClutter;
  s.objects_W = {{0.34, 0.0, 0.386}, {0.30, 0.0, 0.386}, {0.48, -0.26, 0.39},
                 {0.48, 0.28, 0.39}, {0.74, -0.29, 0.39}, {0.74, 0.27, 0.39}};
  s.objects_start_W = s.objects_W;
  EXPECT_NEAR(gt_reward(s), -0.04, 1e-12);
  s.objects_W[3][0] -= 0.3;   // one cube pushed 0.3 m
  s.objects_W[5][1] += 0.04;  // another nudged 4 cm
  EXPECT_NEAR(gt_reward(s), -0.04 - 0.1 * (0.3 + 0.04), 1e-12);
  // Moving a target does not count as a cube penalty.
  Snapshot t = s;
  t.objects_start_W[0][0] = 0.66;
  EXPECT_EQ(gt_reward(t), gt_reward(s));
}

TEST(ArmTask, PrivilegedStateHasThePapersSizesAndLayout) {
  EXPECT_EQ(state_names(Task::kGroup).size(), 18u);
  EXPECT_EQ(state_names(Task::kClutter).size(), 34u);
  Snapshot s = group_state({0.65, 0.01, 0.40}, {0.53, -0.05, 0.395});
  s.q_rad = {0.1, 0.2, 0.3, -1.4, 0.5, 1.6, 0.7};
  s.tool_W = {0.7, 0.0, 0.5};
  const std::vector<double> x = privileged_state(s);
  ASSERT_EQ(x.size(), 18u);
  EXPECT_EQ(x[3], -1.4);
  EXPECT_EQ(x[7], 0.7);                     // tool_x
  EXPECT_EQ(x[10], 0.65);                   // red_x
  EXPECT_EQ(x[14], -0.05);                  // green_y
  EXPECT_NEAR(x[16], 0.25, 1e-12);          // d_goal_red
  EXPECT_NEAR(x[17], 0.13, 1e-12);          // d_goal_green
  EXPECT_EQ(state_names(Task::kGroup)[16], "d_goal_red");
}

TEST(ArmTask, StartStatesFollowThePaperLayoutWithSeededJitter) {
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    Rng rng(seed);
    const InitialState init = initial_state(Task::kGroup, Robot::kPanda, rng);
    ASSERT_EQ(init.objects_W.size(), 2u);
    const Vec3 red = init.objects_W[0], green = init.objects_W[1];
    EXPECT_NEAR(red[0], 0.65, 0.02);
    EXPECT_NEAR(red[1], 0.0, 0.02);
    EXPECT_NEAR(green[0], red[0] - 0.12, 1e-12);
    EXPECT_LE(std::abs(green[1]), 0.12);
    EXPECT_NEAR(red[2], WorldSpec::kTableTopZ + 0.03, 0.001);
  }
  // Clutter (docs/arm-world.md "Scene and numbers"): the two targets, then the four cubes, each
  // within 0.02 of its place, resting on the table.
  const double clutter_xy[6][2] = {{0.66, -0.05}, {0.55, 0.06}, {0.48, -0.26}, {0.48, 0.28}, {0.74, -0.29}, {0.74, 0.27}};
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    Rng rng(seed);
    const InitialState init = initial_state(Task::kClutter, Robot::kPanda, rng);
    ASSERT_EQ(init.objects_W.size(), 6u);
    for (int i = 0; i < 6; ++i) {
      EXPECT_LE(std::abs(init.objects_W[i][0] - clutter_xy[i][0]), 0.02 + 1e-12) << "object " << i;
      EXPECT_LE(std::abs(init.objects_W[i][1] - clutter_xy[i][1]), 0.02 + 1e-12) << "object " << i;
      EXPECT_NEAR(init.objects_W[i][2], 0.37 + object_size(Task::kClutter, i)[2] / 2, 0.001) << "object " << i;
    }
  }
  Rng a(5), b(5), c(6);
  EXPECT_EQ(initial_state(Task::kClutter, Robot::kIiwa, a).objects_W,
            initial_state(Task::kClutter, Robot::kIiwa, b).objects_W);
  Rng a2(5);
  EXPECT_NE(initial_state(Task::kClutter, Robot::kIiwa, a2).objects_W,
            initial_state(Task::kClutter, Robot::kIiwa, c).objects_W);
}

TEST(ArmSpec, UnknownNamesListTheValidOnes) {
  EXPECT_EQ(parse_task("clutter"), Task::kClutter);
  EXPECT_EQ(parse_robot("iiwa"), Robot::kIiwa);
  try {
    parse_task("avoid");
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("valid: group, clutter"), std::string::npos) << e.what();
  }
  try {
    parse_robot("ur5");
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("valid: panda, iiwa"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace rapl::arm
