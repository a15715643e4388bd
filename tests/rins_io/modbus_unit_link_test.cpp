// The RINS-MB-1 unit link (rins_io/modbus_unit_link.hpp) against the simulated unit's Modbus
// server (sim/unit_modbus_server.hpp) over real loopback TCP and a real pty (RTU), the world
// paced at a multiple of real time; and against small libmodbus servers that answer what a wrong
// unit would (exceptions, another ICD revision, another record size).
#include "rins_io/modbus_unit_link.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <modbus/modbus.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <map>
#include <numeric>
#include <thread>

#include "rins_io/codec.hpp"
#include "rins_io/command_client.hpp"
#include "rins_io/link_pump.hpp"
#include "rins_io/link_spec.hpp"
#include "rins_io/rins_mb1.hpp"
#include "sim/paced_world.hpp"
#include "sim/unit_modbus_server.hpp"
#include "tests/support/eventually.hpp"

namespace hilt::rins_io {
namespace {

using hilt::testing::eventually;
using ::testing::HasSubstr;
using namespace std::chrono_literals;

// The unit's bytes to the Modbus server and to a recorder (the serial stream of the same run).
class Tee final : public ByteSink {
 public:
  explicit Tee(ByteSink& server) : server_(server) {}
  void on_bytes(std::span<const std::uint8_t> bytes) override {
    server_.on_bytes(bytes);
    std::lock_guard lock(mutex_);
    serial_.insert(serial_.end(), bytes.begin(), bytes.end());
  }
  std::vector<std::uint8_t> serial() const {
    std::lock_guard lock(mutex_);
    return serial_;
  }

 private:
  ByteSink& server_;
  mutable std::mutex mutex_;
  std::vector<std::uint8_t> serial_;
};

// The simulated world paced at `scale` in a thread, its unit served over RINS-MB-1.
class SimUnit {
 public:
  explicit SimUnit(sim::UnitModbusOptions options, double scale = 10.0, bool imu = false)
      : shared_(config(imu)), input_(shared_), server_(options, input_), tee_(server_) {
    sim::UnitStreamOptions so;
    so.transport = sim::UnitStreamOptions::Transport::kTcp;  // nobody connects: bytes dropped
    stream_ = std::make_unique<sim::UnitStreamServer>(so);
    sim::PacingOptions pacing;
    pacing.time_scale = scale;
    thread_ =
        std::thread([this, pacing] { sim::run_paced(shared_, *stream_, pacing, stop_, &tee_); });
  }
  ~SimUnit() {
    stop_ = 1;
    thread_.join();
  }
  static sim::WorldConfig config(bool imu) {
    sim::WorldConfig c;
    c.imu_frames = imu;
    return c;
  }
  sim::UnitModbusServer& server() { return server_; }
  std::vector<std::uint8_t> serial() const { return tee_.serial(); }

 private:
  sim::SharedWorld shared_;
  sim::WorldInput input_;
  sim::UnitModbusServer server_;
  Tee tee_;
  std::unique_ptr<sim::UnitStreamServer> stream_;
  std::atomic<int> stop_{0};
  std::thread thread_;
};

// The link's events as the pump hands them on.
struct EventLog final : ByteSink {
  void on_bytes(std::span<const std::uint8_t>) override {}
  void on_link_event(const LinkEvent& e) override { events.push_back(e); }
  std::vector<LinkEvent> events;
};

// Every NAV payload by counter, and the order they came in.
struct NavLog final : FrameHandler {
  void on_frame(const RawFrame& f) override {
    if (f.id == static_cast<std::uint8_t>(MessageId::kNav)) {
      const NavFrame nav = decode_nav(f.payload.first<kNavPayloadBytes>());
      counters.push_back(nav.counter);
      payloads[nav.counter].assign(f.payload.begin(), f.payload.end());
    } else if (f.id == static_cast<std::uint8_t>(MessageId::kImu)) {
      ++imu;
    } else {
      ++other;
    }
  }
  std::vector<std::uint32_t> counters;
  std::map<std::uint32_t, std::vector<std::uint8_t>> payloads;
  int imu = 0;
  int other = 0;  // neither NAV nor IMU (an ACK frame the line never carried would count here)
};

ModbusSettings settings_for(const std::string& spec) {
  return std::get<ModbusSettings>(parse_link_spec(spec));
}

// Reads until `records` NAV frames arrived (or 20 s).
void receive(LinkPump& receiver, const NavLog& log, std::size_t records) {
  (void)eventually(
      [&] {
        if (log.counters.size() >= records) return true;
        receiver.poll(20ms);
        return log.counters.size() >= records;
      },
      20s, 0ms);
}

// Counters that follow each other (+1) except at the given indices.
std::size_t breaks(const std::vector<std::uint32_t>& c) {
  std::size_t n = 0;
  for (std::size_t i = 1; i < c.size(); ++i) n += c[i] != c[i - 1] + 1;
  return n;
}

TEST(ModbusUnitLink, TcpDeliversEveryRecordOnceWithTheSerialPayloadBytes) {
  SimUnit unit({});
  ModbusUnitLink link(settings_for(unit.server().link_spec()));
  EXPECT_EQ(link.identity().icd_revision, 0x0101);
  EXPECT_EQ(link.identity().record_registers, 42);
  EXPECT_EQ(link.identity().serial_number, "SIM-RINS-MB-1");
  NavLog log;
  LinkPump receiver(link, log);
  receive(receiver, log, 1000);
  ASSERT_GE(log.counters.size(), 1000u)
      << "failed polls " << link.stats().failed_polls << ", polls " << link.stats().polls
      << ", stale " << link.stats().stale_replies << ", dropped "
      << unit.server().counters().dropped << ", requests " << unit.server().counters().requests;
  EXPECT_EQ(breaks(log.counters), 0u);
  EXPECT_EQ(receiver.stats().counter_gaps, 0u);
  EXPECT_EQ(receiver.stats().crc_errors, 0u);
  EXPECT_EQ(link.stats().records, log.counters.size());
  EXPECT_EQ(link.stats().overflow_lost, 0u);

  // The same records on the serial stream: byte for byte.
  NavLog serial;
  StreamParser parser(serial);
  parser.feed(unit.serial());
  std::size_t compared = 0;
  for (const auto& [counter, payload] : log.payloads) {
    const auto it = serial.payloads.find(counter);
    ASSERT_NE(it, serial.payloads.end()) << counter;
    EXPECT_EQ(payload, it->second) << "counter " << counter;
    ++compared;
  }
  EXPECT_EQ(compared, log.counters.size());
}

TEST(ModbusUnitLink, DroppedAndLateRepliesLoseAndDuplicateNothing) {
  sim::UnitModbusOptions o;
  // 5 % dropped and 2 % late: dozens of failed polls in 1000 records. Each costs the 50 ms
  // timeout and a reconnect, so at 10 % and 5 % the poller fell behind the unit's 400 records/s
  // and the case took 6.5 s.
  o.drop_replies = 0.05;
  o.reply_delay_s = 0.08;   // past the link's 0.05 s timeout ...
  o.delay_fraction = 0.02;  // ... for 2 % of the replies
  SimUnit unit(o, 2.0);
  ModbusUnitLink link(settings_for(unit.server().link_spec()));
  NavLog log;
  LinkPump receiver(link, log);
  receive(receiver, log, 1000);
  ASSERT_GE(log.counters.size(), 1000u)
      << "failed polls " << link.stats().failed_polls << ", polls " << link.stats().polls
      << ", stale " << link.stats().stale_replies << ", dropped "
      << unit.server().counters().dropped << ", requests " << unit.server().counters().requests;
  EXPECT_EQ(breaks(log.counters), 0u) << "a record lost or delivered twice";
  EXPECT_EQ(receiver.stats().counter_gaps, 0u);
  EXPECT_EQ(link.stats().overflow_lost, 0u)
      << "server overflowed " << unit.server().counters().overflowed << " of "
      << unit.server().counters().records;
  EXPECT_GT(link.stats().failed_polls, 10u);
  const sim::UnitModbusCounters c = unit.server().counters();
  EXPECT_GT(c.dropped, 10u);
  EXPECT_GT(c.delayed, 0u);
}

TEST(ModbusUnitLink, OverflowIsReportedWithTheExactNumberOfRecordsLost) {
  sim::UnitModbusOptions o;
  o.fifo_depth = 40;
  SimUnit unit(o);
  ModbusUnitLink link(settings_for(unit.server().link_spec()));
  NavLog log;
  EventLog events;
  LinkPump receiver(link, log, &events);
  receive(receiver, log, 100);
  // The host pauses: the FIFO (40 records, 0.2 s of rig time) overflows.
  ASSERT_TRUE(eventually([&] { return unit.server().counters().overflowed >= 50; }, 10s));
  receive(receiver, log, log.counters.size() + 200);
  const std::uint64_t overflowed = unit.server().counters().overflowed;
  EXPECT_GE(overflowed, 50u);
  // The pause makes one gap; a loaded machine may make the host fall behind the 2000 records/s
  // once more after it (a FIFO of 40 is 20 ms of wall time here): each gap is counted the same.
  std::vector<std::uint64_t> gaps;
  for (std::size_t i = 1; i < log.counters.size(); ++i)
    if (log.counters[i] != log.counters[i - 1] + 1)
      gaps.push_back(log.counters[i] - log.counters[i - 1] - 1);
  ASSERT_GE(gaps.size(), 1u);
  EXPECT_GE(gaps[0], 40u);  // the pause
  EXPECT_EQ(receiver.stats().counter_gaps, gaps.size());
  // Exactly the records missing from the stream; the FIFO also discarded the last window the
  // host had read but not yet acknowledged (at most 2 records a gap), which were not lost.
  const std::uint64_t lost = std::accumulate(gaps.begin(), gaps.end(), std::uint64_t{0});
  EXPECT_EQ(link.stats().overflow_lost, lost);
  EXPECT_LE(lost, overflowed);
  ASSERT_EQ(events.events.size(), gaps.size());
  for (std::size_t i = 0; i < gaps.size(); ++i) {
    EXPECT_EQ(events.events[i].kind, LinkEventKind::kFifoOverflow);
    EXPECT_THAT(events.events[i].detail, HasSubstr(std::to_string(gaps[i]) + " records lost"));
  }
}

TEST(ModbusUnitLink, UnitRestartIsReportedAndBothStreamsStayReadable) {
  sim::UnitModbusOptions o;
  o.restart_at_s = 2.0;
  o.boot_s = 0.5;
  SimUnit unit(o);
  ModbusUnitLink link(settings_for(unit.server().link_spec()));
  const std::uint16_t boot_before = link.identity().boot_id;
  NavLog log;
  LinkPump receiver(link, log);
  VectorSink bytes;
  EventLog events;
  LinkPump with_bytes(link, log, &bytes);
  with_bytes.add_sink(events);
  (void)eventually(
      [&] {
        if (link.stats().restarts != 0) return true;
        with_bytes.poll(20ms);
        return link.stats().restarts != 0;
      },
      20s, 0ms);
  receive(with_bytes, log, log.counters.size() + 200);
  ASSERT_EQ(link.stats().restarts, 1u);
  EXPECT_NE(link.identity().boot_id, boot_before);
  EXPECT_GT(link.stats().busy_replies, 0u);
  EXPECT_EQ(breaks(log.counters), 1u);  // one new stream, each contiguous
  // One restart: the link's, and the new stream's counters are not a second one.
  ASSERT_EQ(events.events.size(), 1u);
  EXPECT_EQ(events.events[0].kind, LinkEventKind::kUnitRestart);
  // The bytes before and after the restart's offset each parse into whole NAV frames.
  const auto at = static_cast<std::ptrdiff_t>(events.events[0].byte_offset);
  ASSERT_GT(at, 0);
  ASSERT_LT(static_cast<std::size_t>(at), bytes.bytes().size());
  NavLog before, after;
  StreamParser p1(before), p2(after);
  p1.feed(std::span(bytes.bytes()).first(static_cast<std::size_t>(at)));
  p1.finish();
  p2.feed(std::span(bytes.bytes()).subspan(static_cast<std::size_t>(at)));
  p2.finish();
  EXPECT_EQ(p1.stats().bytes_skipped + p2.stats().bytes_skipped, 0u);
  EXPECT_EQ(breaks(before.counters), 0u);
  EXPECT_EQ(breaks(after.counters), 0u);
  EXPECT_GT(before.counters.size(), 100u);
  EXPECT_GT(after.counters.size(), 100u);
}

TEST(ModbusUnitLink, RtuOverAPtyAt460800CarriesTheStream) {
  sim::UnitModbusOptions o;
  o.transport = sim::UnitModbusOptions::Transport::kPty;
  SimUnit unit(o, 2.0);
  ASSERT_THAT(unit.server().link_spec(), HasSubstr("baud=460800"));
  ModbusUnitLink link(settings_for(unit.server().link_spec()));
  NavLog log;
  LinkPump receiver(link, log);
  receive(receiver, log, 400);
  ASSERT_GE(log.counters.size(), 400u);
  EXPECT_EQ(breaks(log.counters), 0u);
}

TEST(ModbusUnitLink, ImuRecordsCarryBothFrames) {
  sim::UnitModbusOptions o;
  o.imu_available = true;
  SimUnit unit(o, 10.0, true);
  ModbusSettings s = settings_for(unit.server().link_spec());
  s.imu = true;  // register 310 bit 1: records of 68 registers, one per window
  ModbusUnitLink link(s);
  EXPECT_EQ(link.identity().record_registers, 68);
  NavLog log;
  LinkPump receiver(link, log);
  receive(receiver, log, 300);
  ASSERT_GE(log.counters.size(), 300u);
  EXPECT_EQ(breaks(log.counters), 0u);
  EXPECT_GE(log.imu, 299);
  EXPECT_EQ(receiver.stats().crc_errors, 0u);
}

TEST(ModbusUnitLink, TypedCommandsGoThroughTheCommandBlockAndTheirRepliesAreEventsNotFrames) {
  SimUnit unit({});
  ModbusUnitLink link(settings_for(unit.server().link_spec()));
  ASSERT_NE(link.command_channel(), nullptr);
  NavLog log;
  EventLog events;
  CommandClient client(link, log, &events);
  client.send(SetScheme{6.0f, 1, 30.0f, 180.0f});
  client.send(Stop{});
  try {
    client.send(SetScheme{500.0f, 1, 30.0f, 180.0f});  // inner rate out of range
    FAIL() << "accepted";
  } catch (const CommandError& e) {
    ASSERT_TRUE(e.result());
    EXPECT_EQ(*e.result(), AckResult::kOutOfRange);
  }
  EXPECT_EQ(link.stats().commands, 3u);
  EXPECT_EQ(unit.server().counters().commands, 3u);
  client.poll(std::chrono::milliseconds(50));  // the events noted since the last read
  // The capture records what the line carried: records only, the commands and replies as events.
  EXPECT_EQ(log.other, 0);
  EXPECT_GT(log.counters.size(), 0u);
  std::vector<std::string> seen;
  for (const LinkEvent& e : events.events)
    seen.push_back(std::string(to_string(e.kind)) + " " + e.detail);
  EXPECT_THAT(seen, ::testing::ElementsAre(
                        "command SET_SCHEME sequence 1", "command_reply SET_SCHEME sequence 1: ok",
                        "command STOP sequence 2", "command_reply STOP sequence 2: ok",
                        "command SET_SCHEME sequence 3",
                        "command_reply SET_SCHEME sequence 3: value out of range"));
  EXPECT_THROW(link.write(std::vector<std::uint8_t>{0xAA, 0x55}), LinkError);  // no bytes go in
}

// ---- wrong units: a libmodbus server with fixed registers, or one exception for everything ----

class FakeUnit {
 public:
  explicit FakeUnit(std::map<int, std::uint16_t> registers, int exception = 0)
      : exception_(exception) {
    mapping_ = modbus_mapping_new(0, 0, 500, 0);
    const std::map<int, std::uint16_t> base = {{0, 0x0101}, {1, 200}, {2, 42}, {3, 4000}, {13, 7}};
    for (const auto& [a, v] : base) mapping_->tab_registers[a] = v;
    for (const auto& [a, v] : registers) mapping_->tab_registers[a] = v;
    ctx_ = modbus_new_tcp("127.0.0.1", 0);
    listen_ = modbus_tcp_listen(ctx_, 1);
    sockaddr_in a{};
    socklen_t len = sizeof a;
    getsockname(listen_, reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
    thread_ = std::thread([this] { serve(); });
  }
  ~FakeUnit() {
    stop_ = true;
    ::shutdown(listen_, SHUT_RDWR);
    if (client_ >= 0) ::shutdown(client_, SHUT_RDWR);
    thread_.join();
    ::close(listen_);
    modbus_free(ctx_);
    modbus_mapping_free(mapping_);
  }
  std::string spec() const {
    return "modbus-tcp:127.0.0.1:" + std::to_string(port_) + "?timeout=0.2";
  }
  std::atomic<int> exception_at_window{0};  // answer this exception to polls only
  // A register as the unit's clients left it (read once they are done).
  std::uint16_t reg(int address) const { return mapping_->tab_registers[address]; }

 private:
  void serve() {
    while (!stop_) {
      client_ = ::accept(listen_, nullptr, nullptr);
      if (client_ < 0) return;
      modbus_set_socket(ctx_, client_);
      std::uint8_t q[MODBUS_TCP_MAX_ADU_LENGTH];
      for (;;) {
        const int n = modbus_receive(ctx_, q);
        if (n < 0) break;
        const int hl = modbus_get_header_length(ctx_);
        if (exception_ != 0) {
          modbus_reply_exception(ctx_, q, static_cast<unsigned>(exception_));
        } else if (q[hl] == MODBUS_FC_WRITE_AND_READ_REGISTERS && exception_at_window != 0) {
          modbus_reply_exception(ctx_, q, static_cast<unsigned>(exception_at_window.load()));
        } else {
          modbus_reply(ctx_, q, n, mapping_);
        }
      }
      ::close(client_);
      client_ = -1;
    }
  }
  modbus_mapping_t* mapping_;
  modbus_t* ctx_;
  int listen_ = -1, port_ = 0;
  std::atomic<int> client_{-1};
  int exception_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

std::string open_error(const std::string& spec) {
  try {
    ModbusUnitLink link(settings_for(spec));
  } catch (const Error& e) {
    return e.what();
  }
  return "opened";
}

// A unit that takes the command block but never executes it (450 stays where it was): each attempt
// is one write with the next sequence number, and the client gives up after its attempts.
TEST(ModbusUnitLink, ACommandNeverExecutedTimesOutAfterItsRetriesEachWithTheNextSequence) {
  FakeUnit unit(std::map<int, std::uint16_t>{{450, 7}});
  ModbusUnitLink link(settings_for(unit.spec()));
  NavLog log;
  CommandClient client(link, log, nullptr, CommandOptions{.ack_timeout = 100ms, .attempts = 3});
  try {
    client.send(Stop{});
    FAIL() << "a reply from a unit that never executes";
  } catch (const CommandError& e) {
    EXPECT_FALSE(e.result());
    EXPECT_THAT(e.what(), HasSubstr("STOP: no ACK from unit on modbus-tcp:127.0.0.1:"));
    EXPECT_THAT(e.what(), HasSubstr("after 3 attempts of 100 ms"));
  }
  link.close();
  EXPECT_EQ(unit.reg(400), static_cast<std::uint16_t>(MessageId::kStop));
  EXPECT_EQ(unit.reg(401), 10u);  // 8, 9, 10 after the unit's last sequence 7
  EXPECT_EQ(link.stats().commands, 0u);
}

TEST(ModbusUnitLink, AWrongIcdRevisionNamesRegisterZero) {
  FakeUnit unit(std::map<int, std::uint16_t>{{0, 0x0102}});
  const std::string e = open_error(unit.spec());
  EXPECT_THAT(e, HasSubstr("register 0 (ICD revision) reads 0x0102, expected 0x0101"));
}

TEST(ModbusUnitLink, ARecordSizeThatIsNot42Or68NamesRegisterTwo) {
  FakeUnit unit(std::map<int, std::uint16_t>{{2, 50}});
  const std::string e = open_error(unit.spec());
  EXPECT_THAT(e, HasSubstr("register 2 (record size) reads 50 registers"));
  EXPECT_THAT(e, HasSubstr("42 (NAV) or 68"));
}

TEST(ModbusUnitLink, ExceptionTwoNamesTheRegister) {
  FakeUnit unit(std::map<int, std::uint16_t>{}, MODBUS_EXCEPTION_ILLEGAL_DATA_ADDRESS);
  const std::string e = open_error(unit.spec());
  EXPECT_THAT(e, HasSubstr("(register 0): illegal data address (Modbus exception 2)"));
}

TEST(ModbusUnitLink, ExceptionTwoOnThePollNamesTheWindowRegisters) {
  FakeUnit unit(std::map<int, std::uint16_t>{});
  ModbusUnitLink link(settings_for(unit.spec()));
  unit.exception_at_window = MODBUS_EXCEPTION_ILLEGAL_DATA_ADDRESS;
  std::array<std::uint8_t, 512> buffer{};
  try {
    for (int i = 0; i < 10; ++i) link.read_some(buffer, 20ms);
    FAIL() << "no error";
  } catch (const LinkError& e) {
    EXPECT_THAT(e.what(), HasSubstr("write registers 300-301, read 200-287"));
    EXPECT_THAT(e.what(), HasSubstr("Modbus exception 2"));
  }
}

TEST(ModbusUnitLink, ABusyUnitIsWaitedForThenNamed) {
  FakeUnit unit(std::map<int, std::uint16_t>{}, MODBUS_EXCEPTION_SLAVE_OR_SERVER_BUSY);
  const auto t0 = std::chrono::steady_clock::now();
  const std::string e = open_error(unit.spec());
  const double waited =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_THAT(e, HasSubstr("(register 0): server device busy (Modbus exception 6)"));
  EXPECT_GE(waited, ModbusUnitLink::kBusyForS);  // longer than the ICD's 2 s boot
}

TEST(ModbusUnitLink, AUnitThatFailsForGoodIsALinkErrorAfterEveryRecordBeforeIt) {
  sim::UnitModbusOptions o;
  o.fail_at_s = 1.0;  // rig seconds: 200 records, then exception 4 to everything
  SimUnit unit(o);
  ModbusUnitLink link(settings_for(unit.server().link_spec()));
  NavLog log;
  LinkPump receiver(link, log);
  try {
    receive(receiver, log, 1000);
    FAIL() << "no error; " << log.counters.size() << " records";
  } catch (const LinkError& e) {
    EXPECT_THAT(e.what(), HasSubstr("write registers 300-301, read 200-287"));
    EXPECT_THAT(e.what(), HasSubstr("server device failure (Modbus exception 4)"));
  }
  // Records 0..199 were made before the failure (the one at 1 s found the unit failed); those
  // still in its FIFO then are never served. What came is contiguous from the first.
  ASSERT_FALSE(log.counters.empty());
  EXPECT_EQ(log.counters.front(), 0u);
  EXPECT_LE(log.counters.back(), 199u);
  EXPECT_GE(log.counters.size(), 180u);
  EXPECT_EQ(breaks(log.counters), 0u);
}

TEST(ModbusUnitLink, TheFailDrillsRefuseTimesThatAreNotPositive) {
  sim::UnitModbusOptions o;
  o.fail_at_s = 0.0;
  EXPECT_THROW(o.validate(), InputError);
  o.fail_at_s.reset();
  o.silent_at_s = -1.0;
  EXPECT_THROW(o.validate(), InputError);
  o.silent_at_s = 2.0;
  EXPECT_NO_THROW(o.validate());
}

}  // namespace
}  // namespace hilt::rins_io
