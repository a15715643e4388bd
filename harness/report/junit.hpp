#pragma once
// Recorded runs as JUnit XML, the format every CI server reads (docs/reports.md, "JUnit XML"):
// one testsuite per run, one testcase per measurement (classname: its step), failure for a failed
// measurement, error for a step that erred or aborted, skipped for a skipped step; the run's
// traceability as properties.
#include <ostream>
#include <vector>

#include "db/records.hpp"

namespace hilt::report {

// The whole document (<?xml ...?><testsuites> with one <testsuite> per run, in the given order).
void write_junit(std::ostream& out, const std::vector<db::RunRecord>& runs);

}  // namespace hilt::report
