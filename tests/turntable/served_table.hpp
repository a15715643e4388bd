#pragma once
// Test helper: a sim::TurntableModel served by a TurntableServer on an ephemeral 127.0.0.1 port,
// its time the wall clock times a time scale (so moves finish quickly), and the client options
// that reach it.
#include <chrono>
#include <memory>

#include "sim/turntable_model.hpp"
#include "tests/support/foreign_master_watch.hpp"
#include "turntable/limits.hpp"
#include "turntable/modbus_config.hpp"
#include "turntable/sim/turntable_server.hpp"

namespace hilt::turntable::testing {
using hilt::testing::kQuickWatchS;    // nobody else writes a served table's heartbeat
using namespace hilt::turntable_sim;  // the simulated controller these tests serve

// Wall seconds since t0.
inline double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Station limits well inside the table's, so the client tests move briskly.
inline StationLimits generous_limits() {
  StationLimits l;
  l.axes = {AxisLimits{100, 200}, AxisLimits{100, 200}, AxisLimits{100, 200}};
  return l;
}

class ServedTable {
 public:
  explicit ServedTable(TurntableServerOptions options = {}, double time_scale = 10.0,
                       double table_zero_azimuth_deg = 0.0)
      : model_(sim::TurntableModel::reference_limits(), table_zero_azimuth_deg),
        time_scale_(time_scale),
        server_(
            model_, [this] { return model_time_s(); }, options) {
    server_.start_tcp();
  }

  double model_time_s() const {
    return time_scale_ *
           std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

  ModbusOptions client_options() const {
    ModbusOptions o;
    o.endpoint.transport = ModbusTransport::kTcp;
    o.endpoint.host = "127.0.0.1";
    o.endpoint.port = server_.port();
    o.foreign_master_watch_s = kQuickWatchS;
    return o;
  }

  // The model's axis state now (under the server's lock).
  sim::AxisState axis(int k) {
    std::lock_guard lock(server_.model_mutex());
    return model_.axis(k, model_time_s());
  }
  Eigen::Matrix3d C_b_n() {
    std::lock_guard lock(server_.model_mutex());
    return model_.C_b_n(model_time_s());
  }
  void move_model(int k, double target_deg) {
    std::lock_guard lock(server_.model_mutex());
    model_.move_to(k, target_deg, 300, 300, model_time_s());
  }

  TurntableServer& server() { return server_; }

 private:
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  sim::TurntableModel model_;
  double time_scale_;
  TurntableServer server_;
};

}  // namespace hilt::turntable::testing
