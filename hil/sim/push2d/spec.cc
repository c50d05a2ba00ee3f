#include "hil/sim/push2d/spec.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "hil/sim/name_table.h"

namespace rapl::push2d {
namespace {

constexpr sim::NameTable<Task, 2> kTasks{{
    {Task::kAvoid, "avoid"}, {Task::kGroup, "group"}}};
constexpr sim::NameTable<Embodiment, 3> kEmbodiments{{
    {Embodiment::kShortStick, "short-stick"},
    {Embodiment::kMediumStick, "medium-stick"},
    {Embodiment::kGripper, "gripper"}}};

}  // namespace

std::string_view task_name(Task task) { return sim::name_of(kTasks, task, "Task"); }
std::string_view embodiment_name(Embodiment embodiment) { return sim::name_of(kEmbodiments, embodiment, "Embodiment"); }
Task parse_task(std::string_view name) { return sim::parse_name(kTasks, name, "task"); }
Embodiment parse_embodiment(std::string_view name) { return sim::parse_name(kEmbodiments, name, "embodiment"); }
std::vector<std::string> task_names() { return sim::names_of(kTasks); }
std::vector<std::string> embodiment_names() { return sim::names_of(kEmbodiments); }

double Rect::distance(double x, double y) const {
  const double dx = std::max({x0 - x, 0.0, x - x1});
  const double dy = std::max({y0 - y, 0.0, y - y1});
  return std::hypot(dx, dy);
}

int block_count(Task task) { return task == Task::kAvoid ? 1 : 2; }

std::vector<std::string> state_names(Task task) {
  if (task == Task::kAvoid)
    return {"agent_x", "agent_y", "agent_theta", "block_x", "block_y", "d_goal2obj", "d_zone2obj"};
  return {"agent_x",  "agent_y",  "agent_theta", "block1_x",   "block1_y",
          "block2_x", "block2_y", "d_goal2obj1", "d_goal2obj2"};
}

}  // namespace rapl::push2d
