// Every scripted behaviour of both tasks on both robots reaches its intended outcome in at least
// 8 of 10 seeds; a partial behaviour ends worse than the full one from the same start.
#include <gtest/gtest.h>

#include "hil/sim/arm/behaviour.h"
#include "tests/hil/arm/outcomes.h"

namespace rapl::arm {
namespace {

struct Case {
  Task task;
  Robot robot;
  std::string tag;
};

class ArmBehaviourOutcome : public ::testing::TestWithParam<Case> {};

TEST_P(ArmBehaviourOutcome, ReachesItsIntendedOutcome) {
  const Case& c = GetParam();
  int ok = 0;
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    const BehaviourParams b = make_behaviour(c.task, c.tag, seed);
    const Episode ep = simulate_episode(c.task, c.robot, b);
    if (c.tag.ends_with("-partial")) {
      const std::string full = c.tag.substr(0, c.tag.size() - 8);
      const Episode whole = simulate_episode(c.task, c.robot, make_behaviour(c.task, full, seed));
      ok += ep.rewards.back() < whole.rewards.back() - 0.01;
    } else {
      ok += testing_outcomes::intended(c.tag, ep.snapshots.back());
    }
  }
  EXPECT_GE(ok, 8) << c.tag << " on " << robot_name(c.robot);
}

std::vector<Case> all_cases() {
  std::vector<Case> cases;
  for (Task task : {Task::kGroup, Task::kClutter})
    for (Robot robot : {Robot::kPanda, Robot::kIiwa})
      for (const std::string& tag : behaviour_tags(task))
        cases.push_back({task, robot, tag});
  return cases;
}

INSTANTIATE_TEST_SUITE_P(All, ArmBehaviourOutcome, ::testing::ValuesIn(all_cases()),
                         [](const auto& info) {
                           std::string name = std::string(task_name(info.param.task)) + "_" +
                                              std::string(robot_name(info.param.robot)) + "_" +
                                              info.param.tag;
                           for (char& ch : name)
                             if (ch == '-') ch = '_';
                           return name;
                         });

}  // namespace
}  // namespace rapl::arm
