#include "hil/camera/simulated_scene.h"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include "hil/sim/arm/behaviour.h"
#include "hil/sim/arm/render.h"
#include "hil/sim/push2d/behaviour.h"
#include "hil/sim/push2d/render.h"
#include "shared/random/rng.h"

namespace rapl::hil_camera {
namespace {

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const std::string& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

void check_behaviour(const std::string& behaviour, const std::vector<std::string>& tags) {
  if (behaviour == "mixed" || behaviour == "expert") return;
  if (std::find(tags.begin(), tags.end(), behaviour) == tags.end())
    throw std::invalid_argument("unknown behaviour '" + behaviour + "' (valid: mixed, expert, " + join(tags) + ")");
}

void check_image_size(int size, int max_size, const char* world) {
  if (size < 16 || size > max_size)
    throw std::invalid_argument("image size " + std::to_string(size) + " outside [16, " + std::to_string(max_size) +
                                "] for the " + world + " world");
}

std::string episode_name(int k, const std::string& tag) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "ep-%04d", k);
  return std::string(buf) + " " + tag;
}

// The push2d world has no "behaviour by tag" constructor: draw from the mixed distribution until
// the tag comes up. Deterministic (the episode's own Rng), and the episode keeps the noise and
// jitter the mixed set would give that behaviour. Every tag has weight >= 0.08, so the bound is
// never reached in practice.
push2d::BehaviourParams push2d_behaviour(push2d::Task task, const std::string& behaviour, Rng& rng) {
  if (behaviour == "mixed" || behaviour == "expert") return push2d::sample_behaviour(task, rng, behaviour == "expert");
  for (int attempt = 0; attempt < 100000; ++attempt) {
    push2d::BehaviourParams b = push2d::sample_behaviour(task, rng, false);
    if (b.tag == behaviour) return b;
  }
  throw std::logic_error("behaviour '" + behaviour + "' never drawn");
}

class Push2dScene : public SimulatedScene {
 public:
  explicit Push2dScene(const SceneOptions& o)
      : o_(o),
        task_(push2d::parse_task(o.task)),
        embodiment_(push2d::parse_embodiment(o.embodiment.empty() ? "short-stick" : o.embodiment)) {
    check_behaviour(o.behaviour, push2d::behaviour_tags(task_));
    check_image_size(o.image_size, push2d::WorldSpec::kRenderSize, "2d");
    if (o_.length == 0) o_.length = push2d::WorldSpec::kDefaultEpisodeLength;
    if (o_.length < 2) throw std::invalid_argument("episode length " + std::to_string(o_.length) + " < 2");
  }
  void begin_episode(int k) override {
    Rng rng = Rng(o_.seed).fork(static_cast<std::uint64_t>(k));
    episode_ = push2d::simulate_episode(task_, embodiment_, push2d_behaviour(task_, o_.behaviour, rng), o_.length);
    id_ = episode_name(k, episode_.behaviour.tag);
  }
  std::string episode_id() const override { return id_; }
  int length() const override { return static_cast<int>(episode_.snapshots.size()); }
  double gt_reward(int t) const override { return episode_.rewards.at(t); }
  cv::Mat render(int t) override { return push2d::render(episode_.snapshots.at(t), o_.image_size); }
  double control_hz() const override { return push2d::WorldSpec::kControlHz; }
  std::string describe() const override {
    return "2d " + std::string(push2d::task_name(task_)) + " " + std::string(push2d::embodiment_name(embodiment_)) +
           ", behaviour " + o_.behaviour + ", " + std::to_string(o_.length) + " frames of " +
           std::to_string(o_.image_size) + "x" + std::to_string(o_.image_size);
  }

 private:
  SceneOptions o_;
  push2d::Task task_;
  push2d::Embodiment embodiment_;
  push2d::Episode episode_;
  std::string id_;
};

class ArmScene : public SimulatedScene {
 public:
  explicit ArmScene(const SceneOptions& o)
      : o_(o),
        task_(arm::parse_task(o.task)),
        robot_(arm::parse_robot(o.embodiment.empty() ? "panda" : o.embodiment)),
        renderer_(checked(o, task_), robot_) {
    if (o_.length == 0) o_.length = arm::WorldSpec::kDefaultEpisodeLength;
  }
  void begin_episode(int k) override {
    Rng rng = Rng(o_.seed).fork(static_cast<std::uint64_t>(k));
    arm::BehaviourParams b = o_.behaviour == "mixed" || o_.behaviour == "expert"
                                 ? arm::sample_behaviour(task_, rng, o_.behaviour == "expert")
                                 : arm::make_behaviour(task_, o_.behaviour, rng.next_u64());
    episode_ = arm::simulate_episode(task_, robot_, b, o_.length);
    id_ = episode_name(k, episode_.behaviour.tag);
  }
  std::string episode_id() const override { return id_; }
  int length() const override { return static_cast<int>(episode_.snapshots.size()); }
  double gt_reward(int t) const override { return episode_.rewards.at(t); }
  cv::Mat render(int t) override { return renderer_.render(episode_.snapshots.at(t), o_.image_size); }
  double control_hz() const override { return arm::WorldSpec::kControlHz; }
  std::string describe() const override {
    return "arm " + std::string(arm::task_name(task_)) + " " + std::string(arm::robot_name(robot_)) + ", behaviour " +
           o_.behaviour + ", " + std::to_string(o_.length) + " frames of " + std::to_string(o_.image_size) + "x" +
           std::to_string(o_.image_size);
  }

 private:
  // Validates the options before the (expensive) EGL renderer is built; returns the task.
  static arm::Task checked(const SceneOptions& o, arm::Task task) {
    check_behaviour(o.behaviour, arm::behaviour_tags(task));
    check_image_size(o.image_size, arm::WorldSpec::kRenderSize, "arm");
    if (o.length != 0 && o.length < 2) throw std::invalid_argument("episode length " + std::to_string(o.length) + " < 2");
    return task;
  }
  SceneOptions o_;
  arm::Task task_;
  arm::Robot robot_;
  arm::Renderer renderer_;
  arm::Episode episode_;
  std::string id_;
};

}  // namespace

std::unique_ptr<SimulatedScene> make_scene(const SceneOptions& options) {
  if (options.world == "2d") return std::make_unique<Push2dScene>(options);
  if (options.world == "arm") return std::make_unique<ArmScene>(options);
  throw std::invalid_argument("unknown world '" + options.world + "' (valid: 2d, arm)");
}

}  // namespace rapl::hil_camera
