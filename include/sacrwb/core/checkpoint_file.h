// The checkpoint container: a fixed 32-byte header in front of the LibTorch archive, so that a
// truncated, corrupt or foreign file is refused before any parser sees it (docs/checkpoints.md).
//
//   offset  bytes  field (little-endian)
//        0      8  magic "SACRWBCK"
//        8      4  format version (kCheckpointFormat)
//       12      4  flags, 0
//       16      8  payload length in bytes
//       24      4  CRC-32 (IEEE 802.3) of the payload
//       28      4  CRC-32 of bytes 0..27
//       32      -  payload: the LibTorch archive
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace sacrwb {

inline constexpr std::uint32_t kCheckpointFormat = 2;  // 1: a bare archive (no header)
inline constexpr std::size_t kCheckpointHeaderBytes = 32;

// CRC-32 as zlib and PNG compute it (reflected polynomial 0xEDB88320), continued from `crc`.
std::uint32_t crc32(const void* data, std::size_t n, std::uint32_t crc = 0);

// The header followed by the payload.
std::string pack_checkpoint(std::string_view payload);
// The payload of a packed file, checked: header, version, length and checksum. `path` names the
// file in the InputError thrown for anything wrong.
std::string_view unpack_checkpoint(std::string_view file, const std::string& path);

// Packs and writes atomically (core/files.h); the previous file survives a failed write.
void write_checkpoint_file(const std::string& path, std::string_view payload);
// Reads and unpacks; throws InputError naming the file when it is missing or fails a check.
std::string read_checkpoint_file(const std::string& path);

}  // namespace sacrwb
