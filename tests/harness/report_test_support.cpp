#include "report_test_support.hpp"

#include <gtest/gtest.h>
#include <png.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <numbers>
#include <stdexcept>
#include <string>

#include "rins_io/codec.hpp"

namespace hilt::test_support {
namespace {

namespace fs = std::filesystem;
constexpr double kFrameS = 0.005;
constexpr double kDegToRad = std::numbers::pi / 180.0;

std::uint32_t to_counts(double deg) {
  const double wrapped = std::fmod(std::fmod(deg, 360.0) + 360.0, 360.0);
  return static_cast<std::uint32_t>(std::llround(wrapped / 360.0 * rins_io::kEncoderCountsPerRev)) %
         rins_io::kEncoderCountsPerRev;
}

bool near(int a, int b) { return std::abs(a - b) <= 6; }

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char ch : s) out += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return out + "'";
}

}  // namespace

void write_synthetic_capture(const fs::path& path, const SyntheticScheme& scheme) {
  // The true gimbal angles and the velocity, frame by frame.
  struct State {
    double inner = 0, outer = 0, vel = 0;
  };
  std::vector<State> states;
  State now;
  // g as the report computes it (normal gravity at the latitude, height 0).
  const double s2 = std::pow(std::sin(scheme.lat_deg * kDegToRad), 2);
  const double g =
      9.7803253359 * (1 + 0.00193185265241 * s2) / std::sqrt(1 - 0.00669437999013 * s2);
  auto rest = [&](int frames) {
    for (int i = 0; i < frames; ++i) states.push_back(now);
  };
  // A move of `angle` degrees at `rate`, accelerating and braking at `accel` (the ICD's 50 °/s²
  // inner, 100 °/s² outer); `at` gets the angle moved after each frame.
  auto move = [&](double angle, double rate, double accel, const auto& at) {
    const double dir = angle > 0 ? 1 : -1;
    const double total = std::abs(angle);
    double moved = 0, speed = 0;
    while (moved < total - 1e-12) {
      const double braking_distance = speed * speed / (2 * accel);
      if (total - moved <= braking_distance + 1e-12) {
        speed = std::max(speed - accel * kFrameS, accel * kFrameS);
      } else {
        speed = std::min(speed + accel * kFrameS, rate);
      }
      moved = std::min(moved + speed * kFrameS, total);
      at(dir * moved);
      states.push_back(now);
    }
  };
  auto rest_s = [&](double seconds) { rest(static_cast<int>(std::lround(seconds / kFrameS))); };
  rest_s(scheme.start_rest_s);
  for (double rate : scheme.rates_dps) {
    for (double flip : {180.0, -180.0}) {
      for (double angle : {scheme.inner_angle_deg, -scheme.inner_angle_deg}) {
        const double start = now.inner;
        move(angle, rate, 50.0, [&](double moved) { now.inner = start + moved; });
      }
      const double start = now.outer, v0 = now.vel;
      move(flip, 30.0, 100.0, [&](double moved) {
        now.outer = start + moved;
        now.vel = v0 + g * scheme.dt_ga_s * moved * kDegToRad;
      });
      rest_s(scheme.flip_rest_s);
    }
  }
  rest_s(scheme.end_rest_s);

  // The encoder leads by dt_ge: the reading of frame k is the angle at t_k + dt_ge, which lies in
  // the interval after t_k, so the heading is off by (rate over that interval)·dt_ge·cos φ_out.
  std::vector<std::uint8_t> bytes;
  for (std::size_t k = 0; k < states.size(); ++k) {
    const State& s = states[k];
    const double rate_dps = k + 1 < states.size() ? (states[k + 1].inner - s.inner) / kFrameS : 0;
    rins_io::NavFrame f;
    f.counter = static_cast<std::uint32_t>(k);
    f.status = rins_io::kStatusNavValid;
    const double heading = rate_dps * scheme.dt_ge_s * std::cos(s.outer * kDegToRad);
    f.heading_deg = std::fmod(heading + 360.0, 360.0);
    f.vel_east_mps = s.vel;
    f.lat_deg = scheme.lat_deg;
    f.inner_counts = to_counts(s.inner);
    f.outer_counts = to_counts(s.outer);
    rins_io::encode(f, bytes);
  }
  // Written aside, then renamed into place: ctest runs each test of a binary as its own process,
  // and two of them write the same file while a third may be reading it (the bytes are the same,
  // so whichever rename lands last, a reader sees one whole file).
  const fs::path aside = path.string() + "." + std::to_string(::getpid()) + ".tmp";
  {
    std::ofstream out(aside, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
    if (!out.flush()) throw std::runtime_error("cannot write " + aside.string());
  }
  fs::rename(aside, path);
}

SyntheticScheme unestimable_scheme() {
  SyntheticScheme scheme;
  scheme.inner_angle_deg = 4.0;  // 0.7 s at 6 °/s: shorter than the estimator's 1 s plateau
  scheme.start_rest_s = 1.0;     // with the short passes: < 5 s of data before each flip...
  scheme.flip_rest_s = 1.0;      // ...and after it
  scheme.end_rest_s = 1.0;
  return scheme;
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

}  // namespace hilt::test_support
