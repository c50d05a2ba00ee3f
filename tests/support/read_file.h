#pragma once
// A whole file's bytes ("" when it cannot be opened), for tests that compare outputs.
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace rapl::testing_support {

inline std::string read_file(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace rapl::testing_support
