// libFuzzer target for the ONNX importer (protobuf decoding and lowering). Invariants: no input
// crashes it or reads out of bounds (ASan); a refusal is a std::runtime_error naming the source;
// an accepted graph validates and runs in the float executor.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "trainer/graph/float_executor.h"
#include "trainer/graph/onnx_import.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rapl::graph;
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  FloatGraph g;
  try {
    g = import_onnx_bytes(bytes, "fuzz.onnx");
  } catch (const std::runtime_error& e) {
    if (std::string(e.what()).rfind("fuzz.onnx: ", 0) != 0) std::abort();
    return 0;
  }
  if (!validate(g).empty()) std::abort();
  std::uint64_t elements = 0, macs = 0;
  for (const Tensor& t : g.tensors) elements += t.elements();
  for (const Op& op : g.ops) macs += op.weights.size() * g.tensors[op.output].h * g.tensors[op.output].w;
  if (elements < (1u << 20) && macs < (1u << 26)) {  // keep each run fast
    FloatExecutor ex(g);
    ex.run(std::vector<float>(g.tensors[g.input].elements(), 0.5f));
    if (ex.output().size() != g.tensors[g.output].elements()) std::abort();
  }
  return 0;
}
