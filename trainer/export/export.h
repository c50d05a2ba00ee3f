#pragma once
/// @file
/// `rapl export`: a trained RAPL model (head + the backbone it was trained on) and a set of
/// expert demonstrations -> the robot's `.rapl` artifact (docs/export.md, docs/artifact.md).
///
/// Steps: load the model and its backbone (the backbone's digest must match the model's); turn
/// the backbone into a FloatGraph (BatchNorm folded) and append the head with the feature
/// standardisation folded in (W' = W diag(1/std), b' = b - W' mean); check that the float graph
/// reproduces the trainer's own embedding on calibration frames; calibrate activation ranges on
/// real frames of --calib-data; quantize; embed every demo with the trainer's float embedding
/// and quantize each frame's embedding symmetrically (scale = max|e| / 127); write the artifact
/// with the model's OT parameters through a temporary file.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "shared/artifact/artifact.h"
#include "trainer/export/calibrate.h"

namespace rapl::exporting {

struct ExportOptions {
  std::filesystem::path model;      ///< rapl train output
  std::filesystem::path backbone;   ///< empty: the file the model names
  std::filesystem::path demos;      ///< dataset of expert demonstrations (every episode used)
  std::filesystem::path calib_data; ///< dataset whose frames calibrate activation ranges
  std::filesystem::path out;        ///< artifact to write (replaced atomically)
  int calib_frames = 256;           ///< frames drawn (seeded) from calib_data
  CalibrationMethod method = CalibrationMethod::kMinMax;
  double percentile = 99.99;
  int max_frames = 0;               ///< runtime episode capacity; 0: 2x the longest demo
  std::uint64_t seed = 0;
  /// Re-centre the model on `demos` (learn::recentred_on: a no-op for the demos it was trained
  /// against; for another embodiment's demos it follows them, as `rapl eval --recentre` does).
  bool recentre = false;
  bool progress = true;
};

struct TensorSummary {
  std::string name;
  Range range;
  float scale = 0.0f;
  std::int32_t zero_point = 0;
};

struct ExportReport {
  artifact::Artifact artifact;
  std::vector<TensorSummary> tensors;
  int calib_frames = 0;
  /// The float graph vs the trainer's torch embedding on the calibration frames.
  double graph_min_cosine = 0.0;
  double reference_quantization_min_cosine = 0.0;  ///< int8 reference rows vs float
  std::size_t artifact_bytes = 0;
};

/// Builds and writes the artifact. @throws std::runtime_error naming the file or step that
/// failed; the output file is then untouched.
ExportReport export_artifact(const ExportOptions& options);

}  // namespace rapl::exporting
