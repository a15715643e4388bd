#pragma once
// How to reach and drive an ACUTROL3000 controller in ACL: plain data filled from a station file
// (harness/station). Every reading the manuals leave open (docs/turntable.md "ACL: choices") is
// a field here with the default the lab's interface document gives.
#include <array>
#include <string>

#include "turntable/turntable.hpp"

namespace hilt::turntable {

enum class AclTransport { kTcp, kSerial };
// Replies: an 8-byte header (int32 error code, uint32 text length) then the text, or one text
// line ending in LF (a CR before it is dropped).
enum class AclFraming { kPrefixed, kLine };
enum class AclByteOrder { kLittle, kBig };  // of the prefixed header
// What follows the counted text of a prefixed reply (read and dropped).
enum class AclTrailer { kNone, kLf, kCrLf, kNul };
enum class AclTerminator { kLf, kCrLf };  // after every command hilt sends

struct AclOptions {
  AclTransport transport = AclTransport::kTcp;
  std::string host = "127.0.0.1";
  int port = 9878;
  std::string device;  // serial
  int baud = 9600;     // serial: 8N1, no flow control
  AclFraming framing = AclFraming::kPrefixed;
  AclByteOrder byte_order = AclByteOrder::kLittle;
  AclTrailer trailer = AclTrailer::kNone;
  AclTerminator terminator = AclTerminator::kCrLf;
  double response_timeout_s = 1.0;
  int retries = 2;  // further attempts after a timeout, each on a reopened link
  // The controller's axis number of hilt's outer, middle and inner axes (0: the table has none).
  std::array<int, kAxisCount> axes{1, 2, 3};
  bool reset_with_axis = false;          // send ":Interlock:Reset n" instead of ":Interlock:Reset"
  bool reset_faulted_on_enable = false;  // reset a faulted axis at enable (operator's choice)
  // Before a move: ":Limit:Rate P,n,v" and ":Limit:Acceleration P,n,a" (legacy, mode first),
  // "axis_first" (":Limit n,P,rate,acc,jerk"), or none (the controller's configured limits).
  enum class ProfileLimits { kLegacy, kAxisFirst, kNone } profile_limits = ProfileLimits::kLegacy;
  // hilt's move-done window and dwell (with the profiler's done bit).
  double window_deg = 0.002;
  double dwell_s = 0.1;
  // The keeper process that safes the table when hilt dies (turntable/acl_keeper.hpp).
  bool keeper = true;
  std::string keeper_program;  // the hilt executable ("": this process's own)
  std::string keeper_record;   // a file the keeper appends its record to ("": stderr only)
  StationLimits limits;        // the station's (checked before anything is sent)
};

std::string describe(const AclOptions& options);  // "ACL TCP 127.0.0.1:9878" / "ACL serial DEV"

}  // namespace hilt::turntable
