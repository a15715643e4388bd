#pragma once
// A batch's page (docs/batch.md): the runs of one table session by socket (unit, run, verdict
// tile, reason) with a link to each run's own report, in one self-contained HTML file.
#include <filesystem>
#include <string>

#include "db/results_store.hpp"

namespace hilt::report {

// "batch-<the UUID's first 13 characters>-report.html".
std::string batch_report_file_name(const std::string& batch_uuid);

// Writes out_dir/batch_report_file_name(batch_uuid) (atomically, as a run's report) and returns
// its absolute path. Throws hilt::InputError for a batch with no run, hilt::Error naming the file
// when it cannot be written.
std::filesystem::path write_batch_report(const db::ResultsStore& store,
                                         const std::string& batch_uuid,
                                         const std::filesystem::path& out_dir);

}  // namespace hilt::report
