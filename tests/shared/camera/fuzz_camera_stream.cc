// Fuzz target: the camera protocol's reader (shared/camera/camera_stream_reader.h) on arbitrary
// bytes, read in chunks whose size the input's first byte picks; when its top bit is set a valid
// stream header is put in front, so the fuzzer spends its runs on messages. Nothing may crash; every frame
// it accepts is within the limits with exactly width * height * channels pixel bytes; a refusal
// always says why and names the stream.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <vector>

#include "shared/camera/camera_encoder.h"
#include "shared/camera/camera_stream_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rapl::camera;
  if (size == 0) return 0;
  std::vector<std::uint8_t> bytes;
  if (data[0] & 0x80) append_stream_header(&bytes);
  bytes.insert(bytes.end(), data + 1, data + size);
  MemoryByteSource in(bytes, 1 + data[0] % 64);
  const Limits limits{256, 256, 4};  // small limits keep the fuzzer's allocations small
  CameraStreamReader reader(in, "fuzz", limits);
  Message m;
  ReadResult r;
  while ((r = reader.next(&m)) == ReadResult::kMessage) {
    if (m.type != MessageType::kFrame) continue;
    if (m.frame.width < 1 || m.frame.width > limits.max_width || m.frame.height < 1 ||
        m.frame.height > limits.max_height || m.frame.channels < 1 || m.frame.channels > 4)
      std::abort();
    if (m.pixels.size() != std::size_t{m.frame.width} * m.frame.height * m.frame.channels) std::abort();
  }
  if (r == ReadResult::kError && reader.error().rfind("fuzz: ", 0) != 0) std::abort();
  return 0;
}
