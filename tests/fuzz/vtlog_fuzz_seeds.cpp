// Writes the seed corpus for vtlog_reader_fuzz into a directory: a valid file, one cut
// mid-record, one with a flipped payload byte, one with an absurd length.

#include <fstream>
#include <iostream>
#include <iterator>
#include <string>

#include "record/log_writer.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: vtlog_fuzz_seeds DIR\n";
    return 2;
  }
  const std::string dir = argv[1];
  const std::string valid = dir + "/valid.vtlog";
  {
    vtp::record::LogWriter w(valid, "descriptor-set-bytes",
                             {{0, "left_array.frames", "vtp.v1.TactileFrame"},
                              {3, "left_slip.contacts", "vtp.v1.ContactSet"}},
                             {.buffer_bytes = 4096, .fsync = vtp::record::FsyncPolicy::kNever});
    for (int i = 0; i < 12; ++i) {
      w.Write(i % 2 ? 3 : 0, 1000 * i, std::string(static_cast<std::size_t>(5 + 7 * i), 'a' + i));
    }
  }
  std::ifstream in(valid, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), {});
  auto put = [&](const std::string& name, const std::string& b) {
    std::ofstream(dir + "/" + name, std::ios::binary) << b;
  };
  put("cut.vtlog", bytes.substr(0, bytes.size() - 20));
  std::string flipped = bytes;
  flipped[flipped.size() / 2] ^= 0x40;
  put("flipped.vtlog", flipped);
  std::string absurd = bytes;
  const std::size_t first = absurd.find("\xA5VTR");
  if (first != std::string::npos) absurd.replace(first + 16, 4, "\xff\xff\xff\x7f");
  put("absurd.vtlog", absurd);
  return 0;
}
