// Writes the DBC description of the message set (protocols/message_set.hpp): nodes, messages,
// signals (E2E crc and counter included), comments, attributes (cycle time, receive timeout,
// E2E data id, frame format, BRS) and value tables. Host-side (allocates a std::string).
// Deterministic: the same message set always gives the same bytes, so a test can compare the
// result with the checked-in protocols/uvp.dbc.
#pragma once

#include <string>

namespace uvp::proto::dbc {

std::string writeDbc();

}  // namespace uvp::proto::dbc
