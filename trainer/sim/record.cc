#include "trainer/sim/record.h"

#include <stdexcept>

#include "hil/sim/push2d/behaviour.h"
#include "hil/sim/push2d/render.h"
#include "trainer/data/dataset.h"
#include "trainer/sim/record_arm.h"
#include "trainer/sim/record_common.h"

namespace rapl::sim {
namespace {

constexpr const char* kGenerator2d = "rapl-push2d 1.0";

int record_2d(const RecordOptions& o) {
  using namespace push2d;
  const Task task = parse_task(o.task);
  const Embodiment embodiment = parse_embodiment(o.embodiment);
  check_record_options(o, WorldSpec::kRenderSize, "");

  data::Manifest header;
  header.world = "2d";
  header.task = std::string(task_name(task));
  header.embodiment = std::string(embodiment_name(embodiment));
  header.kind = o.expert ? "expert" : "mixed";
  header.fps = WorldSpec::kControlHz;
  header.width = header.height = o.image_size;
  header.seed = o.seed;
  header.generator = kGenerator2d;
  header.state_names = state_names(task);
  // Fails here, before any work, when the output folder holds something.
  data::DatasetWriter writer(o.out, header, o.overwrite);

  const auto simulate = [&](Rng& rng) {
    return simulate_episode(task, embodiment, sample_behaviour(task, rng, o.expert), o.length);
  };
  const KeptCandidates kept = simulate_and_choose(o, simulate);
  return write_chosen(o, kept, writer, simulate, [&](const Snapshot& s) { return render(s, o.image_size); });
}

}  // namespace

int record(const RecordOptions& options) {
  if (options.world == "2d") return record_2d(options);
  if (options.world == "arm") return record_arm(options);
  throw std::invalid_argument("unknown world '" + options.world + "' (valid: 2d, arm)");
}

}  // namespace rapl::sim
