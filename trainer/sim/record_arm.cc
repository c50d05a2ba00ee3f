#include "trainer/sim/record_arm.h"

#include <stdexcept>

#include "hil/sim/arm/behaviour.h"
#include "hil/sim/arm/render.h"
#include "trainer/data/dataset.h"
#include "trainer/sim/record_common.h"

namespace rapl::sim {
namespace {

constexpr const char* kGeneratorArm = "rapl-arm 1.0";

}  // namespace

int record_arm(const RecordOptions& o) {
  using namespace arm;
  const Task task = parse_task(o.task);
  const Robot robot = parse_robot(o.embodiment);
  check_record_options(o, WorldSpec::kRenderSize, " for the arm world");

  data::Manifest header;
  header.world = "arm";
  header.task = std::string(task_name(task));
  header.embodiment = std::string(robot_name(robot));
  header.kind = o.expert ? "expert" : "mixed";
  header.fps = WorldSpec::kControlHz;
  header.width = header.height = o.image_size;
  header.seed = o.seed;
  header.generator = kGeneratorArm;
  header.state_names = state_names(task);
  // Fails here, before any work, when the output folder holds something.
  data::DatasetWriter writer(o.out, header, o.overwrite);

  const auto simulate = [&](Rng& rng) {
    return simulate_episode(task, robot, sample_behaviour(task, rng, o.expert), o.length);
  };
  const KeptCandidates kept = simulate_and_choose(o, simulate);
  Renderer renderer(task, robot);
  return write_chosen(o, kept, writer, simulate, [&](const Snapshot& s) { return renderer.render(s, o.image_size); });
}

}  // namespace rapl::sim
