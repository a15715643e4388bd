#pragma once
// Reading what an ACL controller sends, tolerantly (docs/turntable.md "ACL: choices"): results of
// one message separated by ';', numbers with any count of decimals, modes as a letter or a word,
// interlock states as words. Each throws hilt::Error naming what was expected and what came.
#include <string>
#include <string_view>
#include <vector>

namespace hilt::turntable {

enum class AclMode { kOff, kPosition, kRate, kOther };
enum class AclInterlock { kOpen, kClosed, kFault };

std::vector<std::string> split_results(std::string_view reply, char separator = ';');
double parse_acl_number(std::string_view text, std::string_view what);
// "P", "Position", "pos", "R", "Rate", "O", "Off" (any case); other modes are kOther.
AclMode parse_acl_mode(std::string_view text, std::string_view what);
// "Close"/"Closed", "Open", "Fault" (any case, any leading part of the word).
AclInterlock parse_acl_interlock(std::string_view text, std::string_view what);
const char* to_string(AclMode mode) noexcept;

}  // namespace hilt::turntable
