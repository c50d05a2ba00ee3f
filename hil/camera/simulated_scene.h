#pragma once
/// @file
/// What the simulated camera films: episodes of one world (the 2D pushing world, hil/sim/push2d,
/// or the tabletop arm, hil/sim/arm), one task, one embodiment and one behaviour choice, each
/// simulated headless at its start (as `rapl sim record` does) and rendered frame by frame while
/// it is served. Everything random derives from the seed and the episode number.
///
/// Usage:
///   auto scene = rapl::hil_camera::make_scene({.world = "2d", .task = "avoid", .seed = 1});
///   scene->begin_episode(0);
///   for (int t = 0; t < scene->length(); ++t) serve(scene->render(t), scene->gt_reward(t));
#include <opencv2/core.hpp>

#include <cstdint>
#include <memory>
#include <string>

namespace rapl::hil_camera {

struct SceneOptions {
  std::string world = "2d";                ///< "2d" or "arm"
  std::string task = "avoid";              ///< 2d: avoid, group; arm: group, clutter
  std::string embodiment;                  ///< empty: short-stick (2d) / panda (arm)
  std::string behaviour = "mixed";         ///< "mixed", "expert" or one behaviour tag of the task
  std::uint64_t seed = 0;
  int length = 0;                          ///< frames per episode; 0: the world's default
  int image_size = 112;                    ///< pixels, square
};

class SimulatedScene {
 public:
  virtual ~SimulatedScene() = default;
  /// Simulates episode k (deterministic in the options and k).
  virtual void begin_episode(int k) = 0;
  /// "ep-0003 skirt": the episode number and its behaviour tag.
  virtual std::string episode_id() const = 0;
  virtual int length() const = 0;
  /// Ground-truth reward of state t of the current episode.
  virtual double gt_reward(int t) const = 0;
  /// State t rendered as an 8-bit BGR image of image_size x image_size.
  virtual cv::Mat render(int t) = 0;
  /// Simulated control steps per second (the frame period of the simulated time stamps).
  virtual double control_hz() const = 0;
  /// "2d avoid short-stick, behaviour mixed, 50 frames of 112x112".
  virtual std::string describe() const = 0;
};

/// @throws std::invalid_argument naming the bad option and its valid values;
/// std::runtime_error when the arm's renderer cannot get an EGL context.
std::unique_ptr<SimulatedScene> make_scene(const SceneOptions& options);

}  // namespace rapl::hil_camera
