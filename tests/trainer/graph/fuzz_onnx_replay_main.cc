// Runs the ONNX-import fuzz target without libFuzzer (g++ builds): a fixed number of seeded
// mutations (byte edits, truncations, insertions, bit flips) of small valid models.
//   <binary> [runs] [seed]        run
//   <binary> --write-seed DIR     write the valid models as a libFuzzer corpus
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "tests/trainer/graph/mini_model.h"
#include "trainer/graph/onnx_import.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {
const std::string* g_input = nullptr;
long g_run = 0;
void on_abort(int) {
  std::fprintf(stderr, "fuzz replay: run %ld aborted on an input of %zu bytes\n", g_run, g_input ? g_input->size() : 0);
  std::signal(SIGABRT, SIG_DFL);
  std::abort();
}
}  // namespace

int main(int argc, char** argv) {
  using rapl::graph::test_util::MiniOptions;
  std::vector<std::string> seeds;
  for (int variant = 0; variant < 4; ++variant) {
    MiniOptions o;
    o.identities = variant & 1;
    o.reshape = variant & 2;
    o.fc2_trans_b0 = variant == 3;
    seeds.push_back(rapl::graph::test_util::mini_model(o, 1 + variant));
  }
  if (argc > 2 && std::string(argv[1]) == "--write-seed") {
    for (std::size_t i = 0; i < seeds.size(); ++i) {
      std::ofstream f(std::string(argv[2]) + "/seed" + std::to_string(i), std::ios::binary);
      f.write(seeds[i].data(), static_cast<std::streamsize>(seeds[i].size()));
    }
    return 0;
  }
  const long runs = argc > 1 ? std::atol(argv[1]) : 3000;
  std::mt19937_64 rng(argc > 2 ? std::strtoull(argv[2], nullptr, 10) : 1);
  auto below = [&](std::size_t n) { return static_cast<std::size_t>(rng() % n); };
  std::string buf;
  g_input = &buf;
  std::signal(SIGABRT, on_abort);
  long accepted = 0;
  for (long r = 0; r < runs; ++r) {
    g_run = r;
    buf = seeds[below(seeds.size())];
    const int edits = r < 4 ? 0 : 1 + static_cast<int>(below(4));
    for (int e = 0; e < edits && !buf.empty(); ++e) {
      const std::size_t at = below(buf.size());
      switch (below(4)) {
        case 0: buf[at] = static_cast<char>(below(256)); break;
        case 1: buf.resize(at); break;
        case 2: buf.insert(buf.begin() + static_cast<long>(at), static_cast<char>(below(256))); break;
        default: buf[at] = static_cast<char>(buf[at] ^ (1 << below(8))); break;
      }
    }
    try {
      rapl::graph::import_onnx_bytes(buf, "replay.onnx");
      ++accepted;
    } catch (const std::runtime_error&) {
    }
    LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(buf.data()), buf.size());
  }
  if (accepted == 0) {
    std::fprintf(stderr, "fuzz replay: not even the unmodified seeds were accepted\n");
    return 1;
  }
  std::printf("fuzz replay: %ld runs, %ld accepted, no failure\n", runs, accepted);
  return 0;
}
