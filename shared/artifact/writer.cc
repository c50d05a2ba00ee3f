// Serializes an Artifact into the layout of format.h.
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstring>

#include "shared/artifact/artifact.h"
#include "shared/artifact/crc32c.h"

namespace rapl::artifact {
namespace {

template <class T>
void append_pod(std::vector<std::uint8_t>* b, const T& v) {
  const auto* p = reinterpret_cast<const std::uint8_t*>(&v);
  b->insert(b->end(), p, p + sizeof(T));
}
template <class T>
void append_array(std::vector<std::uint8_t>* b, const std::vector<T>& v) {
  if (v.empty()) return;
  const auto* p = reinterpret_cast<const std::uint8_t*>(v.data());
  b->insert(b->end(), p, p + sizeof(T) * v.size());
}

}  // namespace

bool write_artifact(const Artifact& a, std::vector<std::uint8_t>* out, std::string* error) {
  std::string e = validate_input_spec(a.input);
  if (e.empty()) e = validate_graph(a.graph);
  if (e.empty()) e = validate_references(a.references);
  if (e.empty()) e = validate_ot_params(a.ot);
  if (e.empty() && !(std::isfinite(a.reward.scale) && std::isfinite(a.reward.offset))) e = "reward scale not finite";
  if (!e.empty()) {
    if (error) *error = "artifact not written: " + e;
    return false;
  }
  std::vector<std::pair<SectionType, std::vector<std::uint8_t>>> sections;
  {
    std::vector<std::uint8_t> b;
    append_pod(&b, a.input);
    sections.emplace_back(SectionType::kInputSpec, std::move(b));
  }
  {
    std::vector<std::uint8_t> b;
    GraphHeaderRecord h{};
    h.tensor_count = static_cast<std::uint32_t>(a.graph.tensors.size());
    h.op_count = static_cast<std::uint32_t>(a.graph.ops.size());
    h.input_tensor = a.graph.input_tensor;
    h.output_tensor = a.graph.output_tensor;
    append_pod(&b, h);
    append_array(&b, a.graph.tensors);
    append_array(&b, a.graph.ops);
    sections.emplace_back(SectionType::kEncoderGraph, std::move(b));
  }
  sections.emplace_back(SectionType::kEncoderWeights, a.graph.weights);
  {
    std::vector<std::uint8_t> b;
    ReferenceSetHeaderRecord h{};
    h.demo_count = static_cast<std::uint32_t>(a.references.lengths.size());
    h.dim = a.references.dim;
    h.total_frames = static_cast<std::uint32_t>(a.references.scales.size());
    append_pod(&b, h);
    append_array(&b, a.references.lengths);
    append_array(&b, a.references.scales);
    append_array(&b, a.references.values);
    sections.emplace_back(SectionType::kReferenceSet, std::move(b));
  }
  {
    std::vector<std::uint8_t> b;
    append_pod(&b, a.ot);
    sections.emplace_back(SectionType::kOtParams, std::move(b));
  }
  {
    std::vector<std::uint8_t> b;
    append_pod(&b, a.reward);
    sections.emplace_back(SectionType::kRewardScale, std::move(b));
  }

  auto align_up = [](std::uint64_t v) { return (v + kSectionAlignment - 1) / kSectionAlignment * kSectionAlignment; };
  std::vector<SectionEntry> table(sections.size());
  std::uint64_t pos = align_up(sizeof(FileHeader) + sizeof(SectionEntry) * sections.size());
  for (std::size_t i = 0; i < sections.size(); ++i) {
    const auto& payload = sections[i].second;
    if (payload.size() > kMaxSectionSize) {
      if (error) *error = "artifact not written: section " + std::to_string(i) + " larger than the format allows";
      return false;
    }
    table[i] = SectionEntry{static_cast<std::uint32_t>(sections[i].first), 0, pos, payload.size(),
                            crc32c(payload), 0};
    pos = align_up(pos + payload.size());
  }
  if (pos > kMaxFileSize) {
    if (error) *error = "artifact not written: larger than the format allows";
    return false;
  }
  FileHeader h{};
  std::memcpy(h.magic, kMagic, sizeof(kMagic));
  h.version_major = kFormatVersionMajor;
  h.version_minor = kFormatVersionMinor;
  h.section_count = static_cast<std::uint32_t>(sections.size());
  h.file_size = pos;
  for (int i = 0; i < 3; ++i) h.producer_version[i] = a.producer.version[i];
  std::memcpy(h.producer_name, a.producer.name.data(), std::min(a.producer.name.size(), sizeof(h.producer_name) - 1));
  h.table_crc32c = crc32c({reinterpret_cast<const std::uint8_t*>(table.data()), sizeof(SectionEntry) * table.size()});
  h.header_crc32c = crc32c({reinterpret_cast<const std::uint8_t*>(&h), offsetof(FileHeader, header_crc32c)});

  out->assign(pos, 0);
  std::memcpy(out->data(), &h, sizeof(h));
  std::memcpy(out->data() + sizeof(h), table.data(), sizeof(SectionEntry) * table.size());
  for (std::size_t i = 0; i < sections.size(); ++i) {
    if (!sections[i].second.empty())
      std::memcpy(out->data() + table[i].offset, sections[i].second.data(), sections[i].second.size());
  }
  return true;
}

bool write_artifact_file(const Artifact& a, const std::string& path, std::string* error) {
  std::vector<std::uint8_t> bytes;
  if (!write_artifact(a, &bytes, error)) return false;
  // A unique temporary sibling (mkstemp), so neither a user's file nor a concurrent export is
  // touched; renamed over `path` only once every byte is on disk.
  std::string tmp = path + ".tmp-XXXXXX";
  const int fd = ::mkstemp(tmp.data());
  if (fd < 0) {
    if (error) *error = "cannot create a temporary file next to " + path + ": " + std::strerror(errno);
    return false;
  }
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    done += static_cast<std::size_t>(n);
  }
  const bool written = done == bytes.size() && ::fsync(fd) == 0;
  ::close(fd);
  if (!written) {
    if (error) *error = "cannot write " + tmp + ": " + std::strerror(errno);
    std::remove(tmp.c_str());
    return false;
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    if (error) *error = "cannot rename " + tmp + " to " + path + ": " + std::strerror(errno);
    std::remove(tmp.c_str());
    return false;
  }
  return true;
}

}  // namespace rapl::artifact
