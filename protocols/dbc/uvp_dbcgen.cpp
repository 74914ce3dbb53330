// uvp-dbcgen [OUT.dbc]: writes the DBC of the message set to OUT.dbc (or stdout).
// `cmake --build <dir> --target uvp_dbc_update` regenerates the checked-in protocols/uvp.dbc.
#include <cstdio>
#include <fstream>
#include <iostream>

#include "protocols/dbc/dbc_writer.hpp"

int main(int argc, char** argv) {
  const std::string text = uvp::proto::dbc::writeDbc();
  if (argc < 2) {
    std::cout << text;
    return 0;
  }
  if (argc > 2) {
    std::cerr << "usage: uvp-dbcgen [OUT.dbc]\n";
    return 2;
  }
  std::ofstream out(argv[1], std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) {
    std::cerr << "uvp-dbcgen: cannot write " << argv[1] << "\n";
    return 1;
  }
  return 0;
}
