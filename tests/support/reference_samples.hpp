#pragma once
// The reference captures of an independent implementation of ICD RINS-SER-1, which check hilt's
// reading of the ICD against someone else's: faults-12dps, grade-6-12 and
// ideal-paper-1-6-12-steps1-2, each NAME.rins (the bytes a unit sends) with NAME.json (its
// truth). The project carries them in tests/data/reference-samples.tar.xz; CMake extracts them
// into the build tree at configure time (tests/data/README.md says where they come from).
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

namespace hilt::testing {

// The directory they are extracted to.
std::filesystem::path reference_samples_dir();
// The path of one file ("grade-6-12.rins"); throws std::runtime_error naming the path and the
// archive when it is missing, so a test fails with a reason instead of skipping.
std::filesystem::path reference_sample(const std::string& file);
// NAME.json parsed ("grade-6-12").
nlohmann::json reference_truth(const std::string& name);

}  // namespace hilt::testing
