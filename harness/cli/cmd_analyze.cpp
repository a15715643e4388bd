// hilt analyze FILE [--json]: estimates both asynchronies from a capture file, nothing else needed.
#include <iostream>
#include <string>

#include "core/error.hpp"
#include "estimation/analysis.hpp"
#include "estimation/result_format.hpp"
#include "harness/cli/command.hpp"

namespace hilt::cli {
namespace {

struct AnalyzeArgs {
  std::string file;
  bool json = false;
};

Action setup(CLI::App& sub) {
  auto args = std::make_shared<AnalyzeArgs>();
  sub.add_option("FILE", args->file, "capture file (raw RINS-SER-1 bytes)")->required();
  sub.add_flag("--json", args->json, "print the result as JSON on stdout");
  return [args]() {
    const estimation::AnalysisResult result = estimation::analyze_capture(args->file);
    if (args->json) {
      std::cout << estimation::to_json(result).dump(1) << '\n';
    } else {
      std::cout << args->file << '\n' << estimation::format_summary(result);
    }
    return terminal::kExitOk;
  };
}

const RegisterCommand kRegister{{"analyze", "estimate dt_ge and dt_ga from a capture file", setup}};

}  // namespace
}  // namespace hilt::cli
