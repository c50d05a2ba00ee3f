#include "hil/sim/arm/behaviour.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>
#include <stdexcept>

#include "hil/sim/arm/controller.h"

namespace rapl::arm {
namespace {

using Point2 = std::array<double, 2>;
using GoalFn = std::function<Point2(const Snapshot&)>;
using DoneFn = std::function<bool(const Snapshot&)>;

constexpr double kTravelSpeed = 0.50;   // m/s, tool speed in the air
constexpr double kDescendSpeed = 0.30;  // m/s
constexpr double kPushSpeed = 0.30;     // m/s, tool speed while pushing
constexpr double kClearance = 0.025;    // m, gap between tool and object before a push
constexpr double kPushDepth = 0.03;     // m, how far into the object the push waypoint lies

// How a robot pushes. The iiwa stands 0.3 m further back and its tool lags its set-point more:
// with the Panda's numbers it moves an object about 1.5 cm per step and runs out of the 45
// frames, so its waypoint lies deeper in the object and its set-point moves faster.
struct PushPace {
  double speed;  // m/s, tool speed while pushing
  double depth;  // m, waypoint depth into the object
};
PushPace push_pace(Robot robot) {
  if (robot == Robot::kIiwa) return {0.50, 0.07};
  return {kPushSpeed, kPushDepth};
}

// One step of a script: push an object towards a (moving) goal point, lift the tool, or visit a
// waypoint in the air.
struct Skill {
  enum class Kind { kPush, kLift, kVisit } kind = Kind::kLift;
  int object = 0;
  GoalFn goal;  // push: where the object should go; visit: the tool's waypoint (x, y)
  DoneFn done;  // push: finished when true
};

Skill push(int object, GoalFn goal, DoneFn done) {
  return {Skill::Kind::kPush, object, std::move(goal), std::move(done)};
}
Skill lift() { return {Skill::Kind::kLift, 0, nullptr, nullptr}; }
Skill visit(Point2 p) { return {Skill::Kind::kVisit, 0, [p](const Snapshot&) { return p; }, nullptr}; }

Vec3 move_towards(const Vec3& from, const Vec3& to, double max_step) {
  const double d = std::sqrt((to[0] - from[0]) * (to[0] - from[0]) +
                             (to[1] - from[1]) * (to[1] - from[1]) +
                             (to[2] - from[2]) * (to[2] - from[2]));
  if (d <= max_step) return to;
  const double k = max_step / d;
  return {from[0] + k * (to[0] - from[0]), from[1] + k * (to[1] - from[1]),
          from[2] + k * (to[2] - from[2])};
}

Point2 xy(const Vec3& p) { return {p[0], p[1]}; }
double norm2(double x, double y) { return std::hypot(x, y); }

// A tool waypoint and the speed to approach it at.
struct Waypoint {
  Vec3 p;
  double speed;
  std::optional<std::array<double, 2>> push_dir = std::nullopt;  // horizontal, while pushing
};

// Runs skills in order and turns them into tool waypoints, one per control step.
class Script {
 public:
  Script(Task task, Robot robot, std::vector<Skill> skills, const BehaviourParams& params)
      : task_(task), tool_(tool_geometry(robot)), pace_(push_pace(robot)),
        skills_(std::move(skills)), params_(params), noise_(Rng(params.seed).fork(1)) {}

  /// The waypoint of step t, or nothing when the policy holds still (gave up).
  std::optional<Waypoint> target(const Snapshot& s, int t) {
    const Vec3& tool = s.tool_W;
    if (t >= params_.stop_step) return std::nullopt;
    while (current_ < skills_.size()) {
      if (auto w = step_skill(skills_[current_], s)) {
        w->p = jitter(w->p, tool);
        return w;
      }
      ++current_;
      phase_ = Phase::kApproach;
    }
    // Script finished: lift the tool and stay.
    if (!rest_) rest_ = Vec3{tool[0], tool[1], table_z(tool_.travel_height_m)};
    return Waypoint{*rest_, kTravelSpeed};
  }

 private:
  enum class Phase { kApproach, kDescend, kPush };

  static double table_z(double h) { return WorldSpec::kTableTopZ + h; }


  Vec3 jitter(Vec3 target, const Vec3& tool) {
    const double n = params_.noise_m;
    target[0] += noise_.normal(0.0, n);
    target[1] += noise_.normal(0.0, n);
    // Never below the pushing height.
    target[2] = std::max(target[2], std::min(tool[2], table_z(tool_.push_height_m)));
    return target;
  }

  // The tool target of one skill, or nothing when the skill is done.
  std::optional<Waypoint> step_skill(const Skill& skill, const Snapshot& s) {
    const Vec3& tool = s.tool_W;
    const double travel_z = table_z(tool_.travel_height_m);
    if (skill.kind == Skill::Kind::kLift) {
      if (tool[2] > travel_z - 0.015) return std::nullopt;
      return Waypoint{Vec3{tool[0], tool[1], travel_z}, kTravelSpeed};
    }
    if (skill.kind == Skill::Kind::kVisit) {
      // 7 cm above the travel height: the tool sags a little when it moves fast sideways.
      const double visit_z = travel_z + 0.07;
      const Point2 w = skill.goal(s);
      if (tool[2] < visit_z - 0.03) return Waypoint{Vec3{tool[0], tool[1], visit_z}, kTravelSpeed};
      if (norm2(w[0] - tool[0], w[1] - tool[1]) < 0.02) return std::nullopt;
      return Waypoint{Vec3{w[0], w[1], visit_z}, kTravelSpeed};
    }
    // Push.
    if (skill.done(s)) return std::nullopt;
    const Point2 p = xy(s.objects_W[skill.object]);
    const Point2 g = skill.goal(s);
    const double dist = norm2(g[0] - p[0], g[1] - p[1]);
    if (dist < 1e-6) return std::nullopt;
    const double ux = (g[0] - p[0]) / dist, uy = (g[1] - p[1]) / dist;
    const BoxSize size = object_size(task_, skill.object);
    const double extent = std::abs(ux) * size[0] / 2 + std::abs(uy) * size[1] / 2 + tool_.radius_m;
    const double rx = tool[0] - p[0], ry = tool[1] - p[1];
    const double along = rx * ux + ry * uy;        // < 0: behind the object
    const double lateral = std::abs(rx * uy - ry * ux);
    const double push_z = table_z(tool_.push_height_m);
    const Vec3 pre{p[0] - ux * (extent + kClearance), p[1] - uy * (extent + kClearance), push_z};

    if (phase_ == Phase::kPush && (lateral > 0.04 || along > -0.3 * extent)) phase_ = Phase::kApproach;
    if (phase_ == Phase::kApproach && tool[2] < push_z + 0.02 && along < -0.5 * extent &&
        lateral < 0.02)
      phase_ = Phase::kPush;  // already low behind the object, on the line: push on
    if (phase_ == Phase::kApproach) {
      // Low behind the object and off the line: slide sideways at pushing height; otherwise
      // lift first and travel in the air.
      const bool low_behind = tool[2] < push_z + 0.02 && along < -extent && lateral < 0.5 * extent;
      if (low_behind) return Waypoint{pre, pace_.speed, std::array<double, 2>{ux, uy}};
      if (tool[2] < travel_z - 0.03 && norm2(pre[0] - tool[0], pre[1] - tool[1]) > 0.02)
        return Waypoint{Vec3{tool[0], tool[1], travel_z}, kTravelSpeed};  // up first
      if (norm2(pre[0] - tool[0], pre[1] - tool[1]) > 0.015)
        return Waypoint{Vec3{pre[0], pre[1], std::max(tool[2], push_z)}, kTravelSpeed,
                        std::array<double, 2>{ux, uy}};
      phase_ = Phase::kDescend;
    }
    if (phase_ == Phase::kDescend) {
      if (tool[2] > push_z + 0.012) return Waypoint{pre, kDescendSpeed, std::array<double, 2>{ux, uy}};
      phase_ = Phase::kPush;
    }
    // Aim into the object (the pace's depth past the contact) along the line through its centre.
    const Vec3 into{p[0] - ux * (extent - pace_.depth), p[1] - uy * (extent - pace_.depth), push_z};
    return Waypoint{into, pace_.speed, std::array<double, 2>{ux, uy}};
  }

  Task task_;
  ToolGeometry tool_;
  PushPace pace_;
  std::vector<Skill> skills_;
  BehaviourParams params_;
  Rng noise_;
  std::size_t current_ = 0;
  Phase phase_ = Phase::kApproach;
  std::optional<Vec3> rest_;
};

constexpr double kGoalX = 0.31;  // where pushes aim (inside the strip, 0.09 past the line)

double sign_away(double y) { return y >= 0 ? -1.0 : 1.0; }
double clamp_lane(double y) { return std::clamp(y, -0.35, 0.35); }

// Scripts. Object 0 is red / target 1 (further from the goal), 1 is green / target 2.
std::vector<Skill> script(Task task, Robot robot, const std::string& tag, const BehaviourParams& b,
                          const Snapshot& s0, Rng& rng) {
  const std::string base = tag.size() > 8 && tag.ends_with("-partial") ? tag.substr(0, tag.size() - 8) : tag;
  const double off = b.offset_m;
  const BoxSize a = object_size(task, 0), c = object_size(task, 1);
  const double behind = a[0] / 2 + c[0] / 2 + 0.006;  // centre distance of the pair, touching
  std::vector<Skill> k;
  auto to_goal = [](int o, double x_done) {
    return [o, x_done](const Snapshot& s) { return s.objects_W[o][0] <= x_done; };
  };
  auto add_disturb = [&](int cube) {
    // Shove a cube 0.08 m towards the goal on the way.
    const Vec3 start = s0.objects_W[cube];
    const Point2 g{start[0] - 0.08, start[1]};
    k.push_back(push(cube, [g](const Snapshot&) { return g; },
                     [g, cube](const Snapshot& s) { return s.objects_W[cube][0] <= g[0] + 0.01; }));
    k.push_back(lift());
  };
  if (base.starts_with("together")) {
    if (base == "together-disturb") add_disturb(2 + b.cube);
    // 1. Object 0 against the back of object 1; in clutter 2 cm short of touching it (the
    //    flat targets are easily knocked sideways on arrival).
    const double gap = behind + (task == Task::kClutter ? 0.02 : 0.0);
    // Close enough to push on: the iiwa's faster pushes end less precisely, and chasing the
    // last centimetre sends its tool round the object again.
    const double meet = robot == Robot::kIiwa ? 0.03 : 0.02;
    k.push_back(push(0,
                     [gap, off](const Snapshot& s) {
                       return Point2{s.objects_W[1][0] + gap, s.objects_W[1][1] + off};
                     },
                     [gap, off, meet](const Snapshot& s) {
                       return norm2(s.objects_W[0][0] - s.objects_W[1][0] - gap,
                                    s.objects_W[0][1] - s.objects_W[1][1] - off) < meet;
                     }));
    // 2. Both to the goal, pushing object 0 in object 1's lane.
    // The lane follows object 1 so that object 0 keeps pushing it.
    k.push_back(push(0, [behind, off](const Snapshot& s) {
                       return Point2{kGoalX - 0.02 + behind, s.objects_W[1][1] + off};
                     },
                     to_goal(0, kGoalX + behind + 0.01)));
    // 3. If object 1 slid aside and is not past the line yet, push it in beside object 0.
    k.push_back(push(1, [](const Snapshot& s) { return Point2{kGoalX + 0.02, s.objects_W[1][1]}; },
                     to_goal(1, WorldSpec::kGoalLineX - 0.025)));
    k.push_back(lift());
  } else if (base.starts_with("one-at-a-time")) {
    if (base == "one-at-a-time-disturb") add_disturb(2 + b.cube);
    if (task == Task::kGroup) {
      // Red first, diagonally into a lane away from green, then green straight.
      const double lane0 = clamp_lane(s0.objects_W[0][1] + sign_away(s0.objects_W[1][1]) * 0.2 + off);
      const double lane1 = s0.objects_W[1][1] + off;
      k.push_back(push(0, [lane0](const Snapshot&) { return Point2{kGoalX, lane0}; }, to_goal(0, kGoalX + 0.03)));
      k.push_back(lift());
      k.push_back(push(1, [lane1](const Snapshot&) { return Point2{kGoalX, lane1}; }, to_goal(1, kGoalX + 0.03)));
    } else {
      // Target 2 first (its lane is clear), then target 1, in lanes apart.
      const double lane1 = clamp_lane(s0.objects_W[1][1] + 0.08 + off);
      const double lane0 = clamp_lane(s0.objects_W[0][1] - 0.08 + off);
      k.push_back(push(1, [lane1](const Snapshot&) { return Point2{kGoalX, lane1}; }, to_goal(1, kGoalX + 0.03)));
      k.push_back(lift());
      k.push_back(push(0, [lane0](const Snapshot&) { return Point2{kGoalX, lane0}; }, to_goal(0, kGoalX + 0.03)));
    }
    k.push_back(lift());
  } else if (base == "single") {
    const double lane0 = clamp_lane(s0.objects_W[0][1] + sign_away(s0.objects_W[1][1]) * 0.2 + off);
    k.push_back(push(0, [lane0](const Snapshot&) { return Point2{kGoalX, lane0}; }, to_goal(0, kGoalX + 0.03)));
    k.push_back(lift());
  } else if (base == "cubes") {
    // The two cubes nearest the goal, to the goal.
    for (int cube : {2, 3}) {
      const Vec3 p = s0.objects_W[cube];
      k.push_back(push(cube, [p](const Snapshot&) { return Point2{kGoalX, p[1]}; }, to_goal(cube, kGoalX + 0.03)));
      k.push_back(lift());
    }
  } else if (base == "scatter") {
    // Object 0 sideways, away from object 1.
    const Vec3 p = s0.objects_W[0];
    const double side = sign_away(s0.objects_W[1][1]) * b.side;
    const Point2 g{p[0] + 0.02, clamp_lane(p[1] + side * 0.3)};
    k.push_back(push(0, [g](const Snapshot&) { return g; },
                     [g](const Snapshot& s) { return std::abs(s.objects_W[0][1] - g[1]) < 0.03; }));
    k.push_back(lift());
  } else if (base == "wander") {
    for (int i = 0; i < 5; ++i) k.push_back(visit({rng.uniform(0.35, 0.75), rng.uniform(-0.3, 0.3)}));
  } else {
    throw std::logic_error("no script for behaviour " + tag);
  }
  return k;
}

struct TagInfo {
  const char* tag;
  Category category;
  double weight;  // sampling weight of mixed sets
};

const std::vector<TagInfo>& tag_table(Task task) {
  static const std::vector<TagInfo> group{
      {"together", Category::kPreferred, 3},       {"one-at-a-time", Category::kDisliked, 2},
      {"single", Category::kDisliked, 1},          {"together-partial", Category::kPartial, 2},
      {"one-at-a-time-partial", Category::kPartial, 1.5}, {"wander", Category::kFailure, 1},
      {"scatter", Category::kFailure, 1}};
  static const std::vector<TagInfo> clutter{
      {"together", Category::kPreferred, 3},          {"together-disturb", Category::kDisliked, 1.5},
      {"one-at-a-time", Category::kDisliked, 1.5},    {"one-at-a-time-disturb", Category::kDisliked, 1},
      {"cubes", Category::kDisliked, 1},              {"together-partial", Category::kPartial, 2},
      {"one-at-a-time-partial", Category::kPartial, 1}, {"wander", Category::kFailure, 1},
      {"scatter", Category::kFailure, 1}};
  return task == Task::kGroup ? group : clutter;
}

}  // namespace

std::string_view category_name(Category c) {
  switch (c) {
    case Category::kPreferred: return "preferred";
    case Category::kDisliked: return "disliked";
    case Category::kPartial: return "partial";
    case Category::kFailure: return "failure";
  }
  return "unknown";
}

std::vector<std::string> behaviour_tags(Task task) {
  std::vector<std::string> out;
  for (const TagInfo& t : tag_table(task)) out.emplace_back(t.tag);
  return out;
}

BehaviourParams make_behaviour(Task task, const std::string& tag, std::uint64_t seed) {
  for (const TagInfo& t : tag_table(task)) {
    if (tag != t.tag) continue;
    BehaviourParams b;
    b.tag = tag;
    b.category = t.category;
    b.seed = seed;
    if (t.category == Category::kPartial) b.stop_step = 15;
    return b;
  }
  std::string valid;
  for (const std::string& name : behaviour_tags(task)) valid += (valid.empty() ? "" : ", ") + name;
  throw std::invalid_argument("unknown behaviour '" + tag + "' for the " +
                              std::string(task_name(task)) + " task (valid: " + valid + ")");
}

BehaviourParams sample_behaviour(Task task, Rng& rng, bool expert) {
  const std::vector<TagInfo>& table = tag_table(task);
  std::size_t pick = 0;
  if (!expert) {
    double total = 0;
    for (const TagInfo& t : table) total += t.weight;
    double u = rng.uniform(0.0, total);
    for (pick = 0; pick + 1 < table.size() && u >= table[pick].weight; ++pick) u -= table[pick].weight;
  }
  BehaviourParams b = make_behaviour(task, table[pick].tag, rng.next_u64());
  if (expert) {
    b.noise_m = rng.uniform(0.0, 0.002);
    b.offset_m = rng.uniform(-0.005, 0.005);
  } else {
    b.noise_m = rng.uniform(0.0, 0.008);
    b.offset_m = rng.uniform(-0.02, 0.02);
    b.side = rng.bernoulli(0.5) ? 1.0 : -1.0;
    b.cube = static_cast<int>(rng.below(4));
    if (b.category == Category::kPartial) b.stop_step = 8 + static_cast<int>(rng.below(27));
    // Some preferred and disliked episodes also stop early: a smooth spread of returns.
    if (b.category != Category::kPartial && b.category != Category::kFailure && rng.bernoulli(0.25))
      b.stop_step = 25 + static_cast<int>(rng.below(20));
  }
  return b;
}

Episode simulate_episode(Task task, Robot robot, const BehaviourParams& behaviour, int length) {
  if (length < 2) throw std::invalid_argument("episode length must be at least 2");
  make_behaviour(task, behaviour.tag, 0);  // validates the tag
  Rng rng(behaviour.seed);
  const InitialState init = initial_state(task, robot, rng);
  World world(task, robot, init);
  const DiffIkController controller(robot);
  Episode ep;
  ep.task = task;
  ep.robot = robot;
  ep.behaviour = behaviour;
  Snapshot s = world.snapshot();
  Rng script_rng = rng.fork(2);
  Script plan(task, robot, script(task, robot, behaviour.tag, behaviour, s, script_rng), behaviour);
  // The commanded configuration and its tool point: the waypoint moves the set-point at the
  // waypoint's speed, and the IK works from the set-point (so actuator lag does not slow it).
  JointVector q_cmd = init.q_rad;
  Vec3 p_cmd = tool_position(robot, q_cmd);
  for (int t = 0; t < length; ++t) {
    ep.rewards.push_back(gt_reward(s));
    ep.gt_return += ep.rewards.back();
    if (t + 1 < length) {
      if (const std::optional<Waypoint> w = plan.target(s, t)) {
        p_cmd = move_towards(p_cmd, w->p, w->speed / WorldSpec::kControlHz);
        // Never more than 6 cm ahead of the real tool (no wind-up against an obstacle).
        p_cmd = move_towards(s.tool_W, p_cmd, 0.06);
        q_cmd = controller.command(q_cmd, p_cmd, w->push_dir);
        p_cmd = tool_position(robot, q_cmd);
      }
      ep.actions.push_back(q_cmd);
      world.step(q_cmd);
    }
    ep.snapshots.push_back(std::move(s));
    if (t + 1 < length) s = world.snapshot();
  }
  return ep;
}

}  // namespace rapl::arm
