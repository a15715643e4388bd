#pragma once
// Test support for the report tests: a synthetic capture file with known stairs, and a headless
// Chromium screenshot with the pixel counts that tell a rendered report from a blank page.
#include <filesystem>
#include <vector>

namespace hilt::test_support {

struct SyntheticScheme {
  std::vector<double> rates_dps = {6.0, 12.0};
  double dt_ge_s = 3.5e-4;
  double dt_ga_s = 5.2e-4;
  double lat_deg = 40.0;
  double inner_angle_deg = 360.0;  // each inner pass
  double start_rest_s = 10.0;      // before the scheme, as the reference implementation settles
  double flip_rest_s = 5.0;        // after each flip
  double end_rest_s = 5.0;
};

// Writes the raw bytes of NAV frames (through the codec) for, at each rate: inner +A/-A,
// outer +180, inner +A/-A, outer -180 (A = inner_angle_deg), with the heading offset
// ±ω·dt_ge·cos φ_out during the passes and the velocity step g·dt_ga·Δθ over each flip.
void write_synthetic_capture(const std::filesystem::path& path, const SyntheticScheme& scheme);

// A scheme the estimators cannot use (inner passes of 4° with no constant-rate plateau, flips
// with less than 5 s of data on each side): the report's no-estimate path.
SyntheticScheme unestimable_scheme();

struct PixelCounts {
  int width = 0;
  int height = 0;
  long non_white = 0;
  long pass_green = 0;    // table cells of passed limits (#c8f0c8)
  long fail_red = 0;      // table cells of failed limits (#f8c8c8)
  long banner_red = 0;    // the FAILED banner (#c62828)
  long banner_green = 0;  // the PASSED banner (#2e9d3a)
};

// Decodes a PNG with libpng; adds a gtest failure when it cannot.
PixelCounts count_pixels(const std::filesystem::path& png_path);

inline bool chromium_available() { return std::filesystem::exists("/usr/bin/chromium"); }

// Screenshots file://html_path at 1200x3000 into png_path with a fresh profile in profile_dir;
// false when chromium failed (its output is in profile_dir/chromium.log).
bool screenshot(const std::filesystem::path& html_path, const std::filesystem::path& png_path,
                const std::filesystem::path& profile_dir);

}  // namespace hilt::test_support
