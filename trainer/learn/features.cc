#include "trainer/learn/features.h"

#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include "trainer/cli/progress.h"
#include "trainer/io/atomic_file.h"

namespace rapl::learn {
namespace fs = std::filesystem;

namespace {

constexpr char kMagic[8] = {'R', 'A', 'P', 'L', 'F', 'E', 'A', 'T'};
constexpr std::uint32_t kVersion = 1;

struct CachedEpisode {
  std::vector<std::uint64_t> hashes;
  std::vector<float> values;  // length x dim
};

template <typename T>
void put(std::string& out, const T& v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof v);
}

template <typename T>
bool get(std::istream& in, T& v) {
  return static_cast<bool>(in.read(reinterpret_cast<char*>(&v), sizeof v));
}

// Reads a cache file; an unusable file yields an empty map (it is then rewritten).
std::map<std::string, CachedEpisode> read_cache(const fs::path& file, std::uint64_t digest, int dim) {
  std::map<std::string, CachedEpisode> out;
  std::ifstream in(file, std::ios::binary);
  if (!in) return out;
  char magic[8];
  std::uint32_t version = 0, file_dim = 0, count = 0;
  std::uint64_t file_digest = 0;
  if (!in.read(magic, 8) || std::memcmp(magic, kMagic, 8) != 0 || !get(in, version) ||
      version != kVersion || !get(in, file_digest) || file_digest != digest || !get(in, file_dim) ||
      static_cast<int>(file_dim) != dim || !get(in, count) || count > 1000000)
    return {};
  for (std::uint32_t i = 0; i < count; ++i) {
    std::uint32_t id_len = 0, length = 0;
    if (!get(in, id_len) || id_len > 4096) return {};
    std::string id(id_len, '\0');
    if (!in.read(id.data(), id_len) || !get(in, length) || length > 1000000) return {};
    CachedEpisode e;
    e.hashes.resize(length);
    e.values.resize(static_cast<std::size_t>(length) * dim);
    if (!in.read(reinterpret_cast<char*>(e.hashes.data()), length * sizeof(std::uint64_t)) ||
        !in.read(reinterpret_cast<char*>(e.values.data()), e.values.size() * sizeof(float)))
      return {};
    out.emplace(std::move(id), std::move(e));
  }
  return out;
}

std::string hex(std::uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

}  // namespace

const EpisodeFeatures& DatasetFeatures::at(const std::string& id) const {
  for (const auto& e : episodes)
    if (e.id == id) return e;
  throw std::out_of_range("no features for episode '" + id + "'");
}

std::vector<torch::Tensor> DatasetFeatures::tensors() const {
  std::vector<torch::Tensor> out;
  out.reserve(episodes.size());
  for (const auto& e : episodes) out.push_back(e.features);
  return out;
}

std::uint64_t frame_hash(const cv::Mat& frame) {
  std::uint64_t h = 0xCBF29CE484222325ULL;
  auto mix = [&h](const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) {
      h ^= b[i];
      h *= 0x100000001B3ULL;
    }
  };
  const int dims[3] = {frame.rows, frame.cols, frame.type()};
  mix(dims, sizeof dims);
  for (int r = 0; r < frame.rows; ++r) mix(frame.ptr(r), frame.cols * frame.elemSize());
  return h;
}

DatasetFeatures dataset_features(const fs::path& dataset, Backbone& backbone, bool progress, bool last_stage_input) {
  DatasetFeatures out;
  out.manifest = data::read_manifest(dataset);
  out.topology = backbone.topology();
  out.digest = weights_digest(backbone);
  out.dim = backbone.feature_dim();
  out.last_stage_input = last_stage_input;
  if (last_stage_input) {  // the maps' shape at this dataset's resolution
    torch::NoGradGuard no_grad;
    const bool was_training = backbone.is_training();
    backbone.eval();
    const torch::Tensor maps = backbone.forward_to_last_stage(torch::zeros({1, 3, out.manifest.height, out.manifest.width}));
    backbone.train(was_training);
    out.map_shape = {maps.size(1), maps.size(2), maps.size(3)};
    out.dim = static_cast<int>(maps[0].numel());
  }
  const fs::path cache_file = dataset / "features" /
                              (out.topology + "-" + hex(out.digest) + (last_stage_input ? "-last-stage-input" : "") + ".feat");
  const auto cache = read_cache(cache_file, out.digest, out.dim);

  std::string bytes(kMagic, 8);
  put(bytes, kVersion);
  put(bytes, out.digest);
  put(bytes, static_cast<std::uint32_t>(out.dim));
  put(bytes, static_cast<std::uint32_t>(out.manifest.episodes.size()));

  cli::Progress bar("features", out.manifest.episodes.size(), "episodes");
  std::size_t done = 0;
  for (const auto& entry : out.manifest.episodes) {
    const auto frames = data::read_video(dataset / entry.video, out.manifest.width, out.manifest.height);
    std::vector<std::uint64_t> hashes;
    for (const auto& f : frames) hashes.push_back(frame_hash(f));
    torch::Tensor feats;
    const auto hit = cache.find(entry.id);
    if (hit != cache.end() && hit->second.hashes == hashes) {
      feats = torch::from_blob(const_cast<float*>(hit->second.values.data()),
                               {static_cast<long>(frames.size()), out.dim}, torch::kFloat32)
                  .clone();
    } else {
      feats = extract_features(backbone, frames, 64, last_stage_input).contiguous();
      out.computed_frames += frames.size();
    }
    const torch::Tensor finite = torch::isfinite(feats).all(1);
    for (long t = 0; t < finite.size(0); ++t)
      if (!finite[t].item<bool>())
        throw std::runtime_error((dataset / entry.video).string() + " frame " + std::to_string(t) +
                                 ": the backbone produced a non-finite feature");
    const auto id_len = static_cast<std::uint32_t>(entry.id.size());
    put(bytes, id_len);
    bytes.append(entry.id);
    put(bytes, static_cast<std::uint32_t>(frames.size()));
    bytes.append(reinterpret_cast<const char*>(hashes.data()), hashes.size() * sizeof(std::uint64_t));
    bytes.append(static_cast<const char*>(feats.data_ptr()),
                 static_cast<std::size_t>(feats.numel()) * sizeof(float));
    out.episodes.push_back({entry.id, feats});
    if (progress) bar.update(++done);
  }
  if (progress) bar.finish();
  if (out.computed_frames > 0 || cache.size() != out.manifest.episodes.size()) {
    fs::create_directories(cache_file.parent_path());
    io::write_file_atomic(cache_file, bytes);
  }
  return out;
}

}  // namespace rapl::learn
