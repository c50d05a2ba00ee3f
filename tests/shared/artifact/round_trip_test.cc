// Writer -> reader round trip, layout facts, and the text dump.
#include <gtest/gtest.h>

#include <cstdio>

#include <cstring>
#include <filesystem>

#include <unistd.h>

#include "shared/artifact/artifact.h"
#include "tests/shared/artifact/artifact_test_data.h"

namespace rapl::artifact {
namespace {

bool same_bytes(const void* a, const void* b, std::size_t n) { return std::memcmp(a, b, n) == 0; }

TEST(ArtifactRoundTrip, EverythingComesBack) {
  const Artifact a = testing::make_test_artifact(7);
  std::vector<std::uint8_t> bytes;
  std::string err;
  ASSERT_TRUE(write_artifact(a, &bytes, &err)) << err;
  Artifact b;
  const ReadError e = read_artifact(bytes, &b);
  ASSERT_TRUE(e.ok()) << e.message;
  EXPECT_EQ(b.producer.name, "rapl test");
  EXPECT_EQ(b.producer.version, a.producer.version);
  EXPECT_TRUE(same_bytes(&a.input, &b.input, sizeof(InputSpecRecord)));
  ASSERT_EQ(a.graph.tensors.size(), b.graph.tensors.size());
  ASSERT_EQ(a.graph.ops.size(), b.graph.ops.size());
  EXPECT_TRUE(same_bytes(a.graph.tensors.data(), b.graph.tensors.data(), sizeof(TensorRecord) * a.graph.tensors.size()));
  EXPECT_TRUE(same_bytes(a.graph.ops.data(), b.graph.ops.data(), sizeof(OpRecord) * a.graph.ops.size()));
  EXPECT_EQ(a.graph.weights, b.graph.weights);
  EXPECT_EQ(a.graph.input_tensor, b.graph.input_tensor);
  EXPECT_EQ(a.graph.output_tensor, b.graph.output_tensor);
  EXPECT_EQ(a.references.lengths, b.references.lengths);
  EXPECT_EQ(a.references.scales, b.references.scales);
  EXPECT_EQ(a.references.values, b.references.values);
  EXPECT_EQ(a.references.dim, b.references.dim);
  EXPECT_TRUE(same_bytes(&a.ot, &b.ot, sizeof(OtParamsRecord)));
  EXPECT_EQ(a.reward.scale, b.reward.scale);
  EXPECT_EQ(a.reward.offset, b.reward.offset);
  // Writing what was read gives the same bytes.
  std::vector<std::uint8_t> again;
  ASSERT_TRUE(write_artifact(b, &again, &err)) << err;
  EXPECT_EQ(bytes, again);
}

TEST(ArtifactRoundTrip, LayoutIsAlignedLittleEndianWithMagicAndVersion) {
  std::vector<std::uint8_t> bytes;
  std::string err;
  ASSERT_TRUE(write_artifact(testing::make_test_artifact(), &bytes, &err)) << err;
  EXPECT_EQ(bytes.size() % kSectionAlignment, 0u);
  EXPECT_TRUE(same_bytes(bytes.data(), "RAPLART\x1a", 8));
  EXPECT_EQ(bytes[8], kFormatVersionMajor & 0xFF);  // little-endian u16
  EXPECT_EQ(bytes[9], 0);
  Artifact b;
  ASSERT_TRUE(read_artifact(bytes, &b).ok());
  ASSERT_EQ(b.sections.size(), 6u);
  std::uint64_t last_end = sizeof(FileHeader) + 6 * sizeof(SectionEntry);
  for (const SectionEntry& s : b.sections) {
    EXPECT_EQ(s.offset % 64, 0u);
    EXPECT_GE(s.offset, last_end);
    last_end = s.offset + s.size;
  }
}

TEST(ArtifactRoundTrip, FileRoundTripAndDescribe) {
  const auto dir = std::filesystem::temp_directory_path() / ("rapl_artifact_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "robot.rapl").string();
  std::string err;
  // A user's file that happens to be named like a temporary is never touched.
  { std::FILE* f = std::fopen((path + ".tmp").c_str(), "w"); ASSERT_NE(f, nullptr); std::fputs("mine", f); std::fclose(f); }
  ASSERT_TRUE(write_artifact_file(testing::make_test_artifact(), path, &err)) << err;
  ASSERT_TRUE(write_artifact_file(testing::make_test_artifact(), path, &err)) << err;  // replaces
  EXPECT_EQ(std::filesystem::file_size(path + ".tmp"), 4u);
  std::size_t entries = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++entries;
  EXPECT_EQ(entries, 2u);  // robot.rapl and the user's file: no temporary left behind
  // A folder that does not exist: an error naming the path, nothing written.
  EXPECT_FALSE(write_artifact_file(testing::make_test_artifact(), (dir / "no" / "x.rapl").string(), &err));
  EXPECT_NE(err.find("x.rapl"), std::string::npos) << err;
  Artifact b;
  const ReadError e = read_artifact_file(path, &b);
  ASSERT_TRUE(e.ok()) << e.message;
  const std::string text = describe_artifact(b);
  EXPECT_NE(text.find("producer \"rapl test\" 0.4.1"), std::string::npos) << text;
  EXPECT_NE(text.find("conv2d"), std::string::npos);
  EXPECT_NE(text.find("fully_connected"), std::string::npos);
  EXPECT_NE(text.find("2 demos, dim 6, 8 frames, lengths 3 5"), std::string::npos) << text;
  EXPECT_NE(text.find("epsilon 0.05"), std::string::npos);
  std::filesystem::remove_all(dir);
  EXPECT_EQ(read_artifact_file(path, &b).status, ReadStatus::kIoError);
}

TEST(ArtifactWriter, RefusesInvalidContent) {
  Artifact a = testing::make_test_artifact();
  a.references.scales.pop_back();
  std::vector<std::uint8_t> bytes;
  std::string err;
  EXPECT_FALSE(write_artifact(a, &bytes, &err));
  EXPECT_NE(err.find("reference scales"), std::string::npos) << err;
  a = testing::make_test_artifact();
  a.graph.ops[0].output = 99;
  EXPECT_FALSE(write_artifact(a, &bytes, &err));
  EXPECT_NE(err.find("op 0"), std::string::npos) << err;
}

}  // namespace
}  // namespace rapl::artifact
