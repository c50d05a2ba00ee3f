#include "hil/sim/arm/spec.h"

#include <stdexcept>

#include "hil/sim/name_table.h"

namespace rapl::arm {
namespace {

constexpr sim::NameTable<Task, 2> kTasks{{
    {Task::kGroup, "group"}, {Task::kClutter, "clutter"}}};
constexpr sim::NameTable<Robot, 2> kRobots{{
    {Robot::kPanda, "panda"}, {Robot::kIiwa, "iiwa"}}};

}  // namespace

std::string_view task_name(Task task) { return sim::name_of(kTasks, task, "arm::Task"); }
std::string_view robot_name(Robot robot) { return sim::name_of(kRobots, robot, "arm::Robot"); }
Task parse_task(std::string_view name) { return sim::parse_name(kTasks, name, "arm task"); }
Robot parse_robot(std::string_view name) { return sim::parse_name(kRobots, name, "robot"); }
std::vector<std::string> task_names() { return sim::names_of(kTasks); }
std::vector<std::string> robot_names() { return sim::names_of(kRobots); }

std::array<double, 3> robot_base(Robot robot) {
  return robot == Robot::kPanda ? WorldSpec::kPandaBase : WorldSpec::kIiwaBase;
}

int object_count(Task task) { return task == Task::kGroup ? 2 : 6; }

BoxSize object_size(Task task, int i) {
  if (i < 0 || i >= object_count(task)) throw std::out_of_range("object index out of range");
  if (task == Task::kGroup) return i == 0 ? WorldSpec::kGroupRed : WorldSpec::kGroupGreen;
  return i < kTargetCount ? WorldSpec::kClutterTarget : WorldSpec::kClutterCube;
}

std::vector<std::string> state_names(Task task) {
  std::vector<std::string> names;
  names = {"q1", "q2", "q3", "q4", "q5", "q6", "q7", "tool_x", "tool_y", "tool_z"};
  const std::vector<std::string_view> objects =
      task == Task::kGroup
          ? std::vector<std::string_view>{"red", "green"}
          : std::vector<std::string_view>{"target1", "target2", "cube1", "cube2", "cube3", "cube4"};
  for (std::string_view o : objects) {
    for (std::string_view axis : {"_x", "_y", "_z"}) {
      std::string name(o);
      name.append(axis);
      names.push_back(std::move(name));
    }
  }
  for (std::string_view o : objects) {
    std::string name("d_goal_");
    name.append(o);
    names.push_back(std::move(name));
  }
  return names;
}

}  // namespace rapl::arm
