#include "agent/checkpoint.h"

#include <array>
#include <bit>
#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <system_error>

#include <unistd.h>

namespace agent {
namespace {

// The byte layout is the machine's: checkpoints are little-endian files.
static_assert(std::endian::native == std::endian::little, "checkpoints assume little-endian");

constexpr std::uint32_t kCrcPolynomial = 0xEDB88320u;  // IEEE 802.3, bit-reflected
constexpr std::uint32_t kCrcInit = 0xFFFFFFFFu;
constexpr int kBitsPerByte = 8;
constexpr int kByteValues = 256;

constexpr std::array<std::uint32_t, kByteValues> MakeCrcTable() {
  std::array<std::uint32_t, kByteValues> table{};
  for (std::uint32_t n = 0; n < kByteValues; ++n) {
    std::uint32_t c = n;
    for (int k = 0; k < kBitsPerByte; ++k) c = (c & 1u) ? kCrcPolynomial ^ (c >> 1) : c >> 1;
    table[n] = c;
  }
  return table;
}

constexpr std::array<std::uint32_t, kByteValues> kCrcTable = MakeCrcTable();

std::string Quoted(const std::string& path) {
  return "'" + path + "'";
}

}  // namespace

std::uint32_t Crc32(std::span<const std::uint8_t> bytes) {
  std::uint32_t c = kCrcInit;
  for (std::uint8_t b : bytes) c = kCrcTable[(c ^ b) & 0xFFu] ^ (c >> kBitsPerByte);
  return c ^ kCrcInit;
}

void WriteFileAtomically(const std::string& path, std::span<const std::uint8_t> bytes) {
  const std::string tmp = path + ".tmp";
  auto fail = [&](const std::string& step) {
    const std::string reason = std::generic_category().message(errno);
    std::remove(tmp.c_str());
    throw CheckpointError("checkpoint " + Quoted(path) + ": cannot " + step + " (" + reason + ")");
  };
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (f == nullptr) fail("create " + Quoted(tmp));
  const bool written = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  // fsync before the rename: otherwise a crash can leave the new name pointing at unwritten data.
  const bool synced = written && std::fflush(f) == 0 && ::fsync(::fileno(f)) == 0;
  if (std::fclose(f) != 0 || !synced) fail("write " + Quoted(tmp));
  if (std::rename(tmp.c_str(), path.c_str()) != 0) fail("rename " + Quoted(tmp));
}

std::vector<std::uint8_t> ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CheckpointError("checkpoint " + Quoted(path) + ": cannot open the file");
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                  std::istreambuf_iterator<char>());
  if (in.bad()) throw CheckpointError("checkpoint " + Quoted(path) + ": read error");
  return bytes;
}

}  // namespace agent
