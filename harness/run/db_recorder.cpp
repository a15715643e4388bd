#include "harness/run/db_recorder.hpp"

namespace hilt::run {

std::int64_t DbRecorder::begin_step(int index, const std::string& name) {
  return store_.begin_step(run_, index, name);
}

void DbRecorder::finish_step(std::int64_t step, StepStatus status, const std::string& message) {
  store_.finish_step(step, status, message);
}

void DbRecorder::add_measurement(std::int64_t step, const procedures::Judged& judged) {
  store_.add_measurement(run_, step, judged.measurement);
}

namespace {
std::string recorded_path(const std::filesystem::path& path) {
  std::error_code ec;
  const std::filesystem::path absolute = std::filesystem::absolute(path, ec);
  return ec ? path.string() : absolute.string();
}
}  // namespace

void DbRecorder::begin_artifact(ArtifactKind kind, const std::filesystem::path& path) {
  const std::string recorded = recorded_path(path);
  begun_[recorded] = store_.begin_artifact(run_, to_string(kind), recorded);
}

void DbRecorder::add_artifact(ArtifactKind kind, const std::filesystem::path& path,
                              const FileDigest& digest) {
  db::Artifact artifact;
  artifact.kind = to_string(kind);
  artifact.path = recorded_path(path);
  artifact.size_bytes = static_cast<std::int64_t>(digest.size_bytes);
  artifact.sha256 = digest.sha256;
  const auto begun = begun_.find(artifact.path);
  if (begun != begun_.end()) {
    store_.finish_artifact(begun->second, artifact.size_bytes, artifact.sha256);
    begun_.erase(begun);
  } else {
    store_.add_artifact(run_, artifact);
  }
}

}  // namespace hilt::run
