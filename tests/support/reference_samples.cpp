#include "tests/support/reference_samples.hpp"

#include <fstream>
#include <stdexcept>

namespace hilt::testing {

std::filesystem::path reference_samples_dir() { return HILT_SAMPLES_DIR; }

std::filesystem::path reference_sample(const std::string& file) {
  const std::filesystem::path path = reference_samples_dir() / file;
  if (!std::filesystem::exists(path)) {
    throw std::runtime_error("reference sample " + path.string() +
                             " is missing: CMake extracts it from "
                             "tests/data/reference-samples.tar.xz at configure time");
  }
  return path;
}

nlohmann::json reference_truth(const std::string& name) {
  std::ifstream in(reference_sample(name + ".json"));
  return nlohmann::json::parse(in);
}

}  // namespace hilt::testing
