#include "sacrwb/core/checkpoint_file.h"

#include <array>
#include <cstring>
#include <filesystem>

#include "sacrwb/core/error.h"
#include "sacrwb/core/files.h"

namespace sacrwb {
namespace {

constexpr char kMagic[8] = {'S', 'A', 'C', 'R', 'W', 'B', 'C', 'K'};
constexpr std::size_t kHeaderCrcOffset = 28;

std::array<std::uint32_t, 256> crc_table() {
  std::array<std::uint32_t, 256> t{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    t[i] = c;
  }
  return t;
}

void put_u32(std::string& out, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out[at + i] = static_cast<char>((v >> (8 * i)) & 0xFFu);
}
void put_u64(std::string& out, std::size_t at, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) out[at + i] = static_cast<char>((v >> (8 * i)) & 0xFFu);
}
std::uint64_t get_le(std::string_view in, std::size_t at, int bytes) {
  std::uint64_t v = 0;
  for (int i = bytes - 1; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(in[at + i]);
  return v;
}

}  // namespace

std::uint32_t crc32(const void* data, std::size_t n, std::uint32_t crc) {
  static const std::array<std::uint32_t, 256> table = crc_table();
  const auto* p = static_cast<const unsigned char*>(data);
  crc = ~crc;
  for (std::size_t i = 0; i < n; ++i) crc = table[(crc ^ p[i]) & 0xFFu] ^ (crc >> 8);
  return ~crc;
}

std::string pack_checkpoint(std::string_view payload) {
  std::string out(kCheckpointHeaderBytes, '\0');
  std::memcpy(out.data(), kMagic, sizeof kMagic);
  put_u32(out, 8, kCheckpointFormat);
  put_u32(out, 12, 0);
  put_u64(out, 16, payload.size());
  put_u32(out, 24, crc32(payload.data(), payload.size()));
  put_u32(out, kHeaderCrcOffset, crc32(out.data(), kHeaderCrcOffset));
  out.append(payload.data(), payload.size());
  return out;
}

std::string_view unpack_checkpoint(std::string_view file, const std::string& path) {
  auto bad = [&](const std::string& why) -> InputError {
    return InputError(path + ": not a usable sacrwb checkpoint: " + why);
  };
  if (file.size() >= 4 && file.substr(0, 4) == std::string_view("PK\x03\x04", 4))
    throw bad(
        "it is a bare LibTorch archive (checkpoint format 1, before checksums); "
        "train the run again with this build");
  if (file.size() < kCheckpointHeaderBytes)
    throw bad("truncated (" + std::to_string(file.size()) + " bytes, shorter than the " +
              std::to_string(kCheckpointHeaderBytes) + "-byte header)");
  if (file.substr(0, sizeof kMagic) != std::string_view(kMagic, sizeof kMagic))
    throw bad("no SACRWBCK header (another kind of file?)");
  if (get_le(file, kHeaderCrcOffset, 4) != crc32(file.data(), kHeaderCrcOffset))
    throw bad("its header is corrupt (checksum mismatch)");
  const std::uint64_t version = get_le(file, 8, 4);
  if (version != kCheckpointFormat)
    throw bad("checkpoint format " + std::to_string(version) + ", this build reads format " +
              std::to_string(kCheckpointFormat));
  if (get_le(file, 12, 4) != 0) throw bad("unknown header flags");
  const std::uint64_t length = get_le(file, 16, 8);
  const std::uint64_t have = file.size() - kCheckpointHeaderBytes;
  if (length != have)
    throw bad(have < length ? "truncated (" + std::to_string(have) + " of " +
                                  std::to_string(length) + " payload bytes)"
                            : std::to_string(have - length) + " bytes of trailing data");
  const std::string_view payload = file.substr(kCheckpointHeaderBytes);
  if (get_le(file, 24, 4) != crc32(payload.data(), payload.size()))
    throw bad("corrupt (payload checksum mismatch)");
  return payload;
}

void write_checkpoint_file(const std::string& path, std::string_view payload) {
  write_file_atomically(path, pack_checkpoint(payload));
}

std::string read_checkpoint_file(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError(path + ": no checkpoint (train first)");
  std::string file = read_file(path);
  unpack_checkpoint(file, path);  // throws unless the whole file checks out
  file.erase(0, kCheckpointHeaderBytes);
  return file;
}

}  // namespace sacrwb
