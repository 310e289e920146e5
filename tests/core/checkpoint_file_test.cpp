#include "sacrwb/core/checkpoint_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "sacrwb/core/error.h"
#include "sacrwb/core/files.h"

namespace sacrwb {
namespace {

TEST(CheckpointFile, Crc32IsTheStandardOne) {
  const std::string check = "123456789";  // the CRC catalogue's check input
  EXPECT_EQ(crc32(check.data(), check.size()), 0xCBF43926u);
  EXPECT_EQ(crc32(check.data() + 4, 5, crc32(check.data(), 4)), 0xCBF43926u);
}

TEST(CheckpointFile, RoundTripsAndRefusesEveryFlippedBitAndEveryTruncation) {
  std::string payload(300, '\0');
  for (std::size_t i = 0; i < payload.size(); ++i) payload[i] = static_cast<char>(i * 7 + 3);
  const std::string packed = pack_checkpoint(payload);
  ASSERT_EQ(packed.size(), payload.size() + kCheckpointHeaderBytes);
  EXPECT_EQ(unpack_checkpoint(packed, "x.pt"), payload);
  for (std::size_t i = 0; i < packed.size(); ++i)
    for (int bit = 0; bit < 8; ++bit) {
      std::string bad = packed;
      bad[i] = static_cast<char>(bad[i] ^ (1 << bit));
      EXPECT_THROW(unpack_checkpoint(bad, "x.pt"), InputError) << "byte " << i << " bit " << bit;
    }
  for (std::size_t n = 0; n < packed.size(); ++n)
    EXPECT_THROW(unpack_checkpoint(packed.substr(0, n), "x.pt"), InputError) << n;
  EXPECT_THROW(unpack_checkpoint(packed + "x", "x.pt"), InputError);
}

TEST(CheckpointFile, ErrorsNameTheFileAndTheFault) {
  auto what = [](const std::string& bytes) {
    try {
      unpack_checkpoint(bytes, "runs/a/checkpoint.pt");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string packed = pack_checkpoint("payload");
  EXPECT_NE(what(packed.substr(0, 35)).find("runs/a/checkpoint.pt: "), std::string::npos);
  EXPECT_NE(what(packed.substr(0, 35)).find("truncated (3 of 7"), std::string::npos);
  EXPECT_NE(what(std::string("PK\x03\x04", 4) + "rest").find("format 1"), std::string::npos);
  std::string flipped = packed;
  flipped.back() = 'X';
  EXPECT_NE(what(flipped).find("checksum"), std::string::npos);
  EXPECT_NE(what(std::string(40, 'a')).find("no SACRWBCK header"), std::string::npos);
}

TEST(CheckpointFile, WriteReadAndAFailedWriteKeepsThePreviousFile) {
  const std::string dir = ::testing::TempDir() + "checkpoint_file";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/checkpoint.pt";
  write_checkpoint_file(path, "first");
  EXPECT_EQ(read_checkpoint_file(path), "first");
  // A directory where the temporary file goes: the write fails, the checkpoint stays.
  std::filesystem::create_directories(path + ".tmp");
  EXPECT_THROW(write_checkpoint_file(path, "second"), Error);
  EXPECT_EQ(read_checkpoint_file(path), "first");
  EXPECT_THROW(read_checkpoint_file(dir + "/missing.pt"), InputError);
  EXPECT_THROW(read_checkpoint_file(dir), InputError);
}

}  // namespace
}  // namespace sacrwb
