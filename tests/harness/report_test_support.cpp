#include "report_test_support.hpp"

#include <gtest/gtest.h>
#include <png.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <numbers>
#include <string>

#include "rins_io/codec.hpp"

namespace hilt::harness::test_support {
namespace {

namespace fs = std::filesystem;
constexpr double kFrameS = 0.005;
constexpr double kDegToRad = std::numbers::pi / 180.0;

std::uint32_t to_counts(double deg) {
  const double wrapped = std::fmod(std::fmod(deg, 360.0) + 360.0, 360.0);
  return static_cast<std::uint32_t>(std::llround(wrapped / 360.0 * rins::kEncoderCountsPerRev)) %
         rins::kEncoderCountsPerRev;
}

bool near(int a, int b) { return std::abs(a - b) <= 6; }

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char ch : s) out += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return out + "'";
}

}  // namespace

void write_synthetic_capture(const fs::path& path, const SyntheticScheme& scheme) {
  std::vector<std::uint8_t> bytes;
  std::uint32_t counter = 0;
  double inner = 0, outer = 0, vel = 0;
  // g as the report computes it (normal gravity at the latitude, height 0).
  const double s2 = std::pow(std::sin(scheme.lat_deg * kDegToRad), 2);
  const double g =
      9.7803253359 * (1 + 0.00193185265241 * s2) / std::sqrt(1 - 0.00669437999013 * s2);
  auto push = [&](double heading_deg) {
    rins::NavFrame f;
    f.counter = counter++;
    f.status = rins::kStatusNavValid;
    f.heading_deg = std::fmod(heading_deg + 360.0, 360.0);
    f.vel_east_mps = vel;
    f.lat_deg = scheme.lat_deg;
    f.inner_counts = to_counts(inner);
    f.outer_counts = to_counts(outer);
    rins::encode(f, bytes);
  };
  for (int i = 0; i < 1000; ++i) push(0);
  auto inner_cycle = [&](double rate) {
    const double offset = rate * scheme.dt_ge_s * std::cos(outer * kDegToRad);
    for (int dir : {1, -1}) {
      for (double moved = 0; moved < 360.0 - 1e-9; moved += rate * kFrameS) {
        inner += dir * rate * kFrameS;
        push(dir * offset);
      }
    }
  };
  auto flip = [&](double angle) {
    const double start = outer, v0 = vel;
    const double step = (angle > 0 ? 30.0 : -30.0) * kFrameS;
    for (double moved = 0; moved < std::abs(angle) - 1e-9; moved += std::abs(step)) {
      outer += step;
      vel = v0 + g * scheme.dt_ga_s * (outer - start) * kDegToRad;
      push(0);
    }
  };
  for (double rate : scheme.rates_dps) {
    inner_cycle(rate);
    flip(180.0);
    inner_cycle(rate);
    flip(-180.0);
  }
  for (int i = 0; i < 1000; ++i) push(0);
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
}

PixelCounts count_pixels(const fs::path& png_path) {
  PixelCounts c;
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&image, png_path.c_str())) {
    ADD_FAILURE() << "cannot read " << png_path << ": " << image.message;
    return c;
  }
  image.format = PNG_FORMAT_RGB;
  std::vector<png_byte> rgb(PNG_IMAGE_SIZE(image));
  if (!png_image_finish_read(&image, nullptr, rgb.data(), 0, nullptr)) {
    ADD_FAILURE() << "cannot decode " << png_path << ": " << image.message;
    return c;
  }
  c.width = static_cast<int>(image.width);
  c.height = static_cast<int>(image.height);
  for (std::size_t i = 0; i + 2 < rgb.size(); i += 3) {
    const int r = rgb[i], g = rgb[i + 1], b = rgb[i + 2];
    if (r < 245 || g < 245 || b < 245) ++c.non_white;
    if (near(r, 0xc8) && near(g, 0xf0) && near(b, 0xc8)) ++c.pass_green;
    if (near(r, 0xf8) && near(g, 0xc8) && near(b, 0xc8)) ++c.fail_red;
    if (near(r, 0xc6) && near(g, 0x28) && near(b, 0x28)) ++c.banner_red;
    if (near(r, 0x2e) && near(g, 0x9d) && near(b, 0x3a)) ++c.banner_green;
  }
  return c;
}

bool screenshot(const fs::path& html_path, const fs::path& png_path, const fs::path& profile_dir) {
  std::error_code ec;
  fs::remove(png_path, ec);
  fs::create_directories(profile_dir, ec);
  const std::string command =
      "timeout 120 /usr/bin/chromium --headless --no-sandbox --disable-gpu --disable-quic "
      "--no-first-run --disable-background-networking --disable-component-update --disable-sync "
      "--hide-scrollbars --user-data-dir=" +
      shell_quote(profile_dir.string()) + " --screenshot=" + shell_quote(png_path.string()) +
      " --window-size=1200,3000 " + shell_quote("file://" + fs::absolute(html_path).string()) +
      " >" + shell_quote((profile_dir / "chromium.log").string()) + " 2>&1";
  return std::system(command.c_str()) == 0 && fs::exists(png_path);
}

}  // namespace hilt::harness::test_support
