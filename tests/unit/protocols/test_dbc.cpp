// The checked-in DBC must be exactly what the generator makes from the message set.
#include <catch2/catch.hpp>

#include <fstream>
#include <sstream>
#include <string>

#include "protocols/dbc/dbc_writer.hpp"
#include "protocols/message_set.hpp"

TEST_CASE("PROTO-12 protocols/uvp.dbc equals the DBC generated from the message set", "[protocols][PROTO-12]") {
  std::ifstream in(UVP_CHECKED_IN_DBC, std::ios::binary);
  REQUIRE(in.good());
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string checked_in = ss.str();
  const std::string generated = uvp::proto::dbc::writeDbc();
  if (checked_in != generated) {
    FAIL("protocols/uvp.dbc is out of date: run `cmake --build <build> --target uvp_dbc_update` "
         "and commit the result");
  }
  // And the DBC really describes every message and signal of the set.
  for (const uvp::proto::MessageDef& m : uvp::proto::kMessages) {
    INFO(m.name);
    CHECK(generated.find("BO_ " + std::to_string(m.id) + " " + m.name + ": " +
                         std::to_string(m.len) + " ") != std::string::npos);
    for (std::size_t i = 0; i < m.signal_count; ++i) {
      CHECK(generated.find(std::string(" SG_ ") + m.signals[i].name + " : " +
                           std::to_string(m.signals[i].start_bit) + "|" +
                           std::to_string(m.signals[i].bits) + "@1") != std::string::npos);
    }
  }
}
