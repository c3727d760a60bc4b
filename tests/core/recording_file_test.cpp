// The recording container (sph/recording_file.h): records come back as written; a file cut at
// any byte, or damaged anywhere, still yields every record before the first bad one; a foreign
// or newer file is refused naming it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "sph/crc32.h"
#include "sph/recording_file.h"

namespace sph {
namespace {

std::vector<uint8_t> file_bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

struct Written {
  std::vector<std::vector<uint8_t>> payloads;
  std::vector<uint64_t> ends;  // file size after each record
  std::vector<uint8_t> bytes;
};

// Records of lengths 0..40 (every padding) with distinct contents and times.
Written write_sample(const std::filesystem::path& path) {
  Written w;
  auto writer = RecordingWriter::create(path);
  EXPECT_TRUE(writer) << writer.error().message;
  std::mt19937 rng(7);
  for (uint32_t n = 0; n <= 40; ++n) {
    std::vector<uint8_t> p(n);
    for (auto& b : p) b = static_cast<uint8_t>(rng());
    const auto type = n % 3 == 0 ? RecordType::kFrame : RecordType::kEvent;
    EXPECT_TRUE(writer.value().append(type, 1000 + n, p));
    w.payloads.push_back(p);
    w.ends.push_back(std::filesystem::file_size(path));
  }
  EXPECT_TRUE(writer.value().sync());
  w.bytes = file_bytes(path);
  return w;
}

// The bit-by-bit definition (reflected 0xEDB88320), against which the table-driven one is checked.
uint32_t crc32_bitwise(const uint8_t* p, size_t n) {
  uint32_t c = 0xFFFFFFFFu;
  for (size_t i = 0; i < n; ++i) {
    c ^= p[i];
    for (int k = 0; k < 8; ++k) c = c & 1 ? 0xEDB88320u ^ (c >> 1) : c >> 1;
  }
  return c ^ 0xFFFFFFFFu;
}

TEST(Crc32, MatchesTheDefinitionAtEveryLengthAndSplit) {
  const char* check = "123456789";  // the standard check value of CRC-32/IEEE
  EXPECT_EQ(crc32(reinterpret_cast<const uint8_t*>(check), 9), 0xCBF43926u);
  std::mt19937 rng(3);
  std::vector<uint8_t> bytes(100);
  for (auto& b : bytes) b = static_cast<uint8_t>(rng());
  for (size_t n = 0; n <= bytes.size(); ++n) {
    const uint32_t whole = crc32(bytes.data(), n);
    EXPECT_EQ(whole, crc32_bitwise(bytes.data(), n)) << n;
    for (size_t split = 0; split <= n; split += 3) {
      EXPECT_EQ(crc32_update(crc32(bytes.data(), split), bytes.data() + split, n - split), whole)
          << n << " split at " << split;
    }
  }
}

class RecordingFile : public ::testing::Test {
 protected:
  // One file per test and process: ctest runs each test in its own process, side by side,
  // and with one shared name a test's TearDown removed or rewrote the file another had mapped
  // (a SIGSEGV in DamageEndsTheIndexAtTheDamagedRecord under ctest -j2).
  std::filesystem::path path =
      std::filesystem::temp_directory_path() /
      ("sph_recording_test_" +
       std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" +
       std::to_string(::getpid()) + ".sphrec");
  void TearDown() override { std::filesystem::remove(path); }
};

TEST_F(RecordingFile, RecordsComeBackAsWrittenAndAligned) {
  const Written w = write_sample(path);
  auto mapped = MappedFile::open(path);
  ASSERT_TRUE(mapped) << mapped.error().message;
  auto index = index_recording(mapped.value().bytes(), path.string());
  ASSERT_TRUE(index) << index.error().message;
  EXPECT_EQ(index.value().stopped, "");
  EXPECT_EQ(index.value().good_bytes, w.bytes.size());
  ASSERT_EQ(index.value().records.size(), w.payloads.size());
  for (size_t i = 0; i < w.payloads.size(); ++i) {
    const RecordEntry& e = index.value().records[i];
    EXPECT_EQ(e.time_ns, static_cast<int64_t>(1000 + i));
    EXPECT_EQ(e.type, static_cast<uint32_t>(i % 3 == 0 ? RecordType::kFrame : RecordType::kEvent));
    EXPECT_EQ(e.offset % 8, 0u) << "payloads start 8-byte aligned";
    const auto got = mapped.value().bytes().subspan(e.offset, e.length);
    EXPECT_TRUE(std::equal(got.begin(), got.end(), w.payloads[i].begin(), w.payloads[i].end()));
  }
}

TEST_F(RecordingFile, ACutAtAnyByteKeepsTheWholeRecordsBeforeIt) {
  const Written w = write_sample(path);
  for (size_t cut = 16; cut <= w.bytes.size(); ++cut) {
    auto index = index_recording(std::span(w.bytes).first(cut), "cut");
    ASSERT_TRUE(index) << cut;
    const size_t whole =
        static_cast<size_t>(std::upper_bound(w.ends.begin(), w.ends.end(), cut) - w.ends.begin());
    EXPECT_EQ(index.value().records.size(), whole) << "cut at " << cut;
    EXPECT_EQ(index.value().good_bytes, whole == 0 ? 16 : w.ends[whole - 1]) << cut;
    EXPECT_EQ(index.value().stopped.empty(), index.value().good_bytes == cut) << cut;
  }
}

TEST_F(RecordingFile, DamageEndsTheIndexAtTheDamagedRecord) {
  const Written w = write_sample(path);
  std::mt19937 rng(11);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<uint8_t> bytes = w.bytes;
    const size_t at = 16 + rng() % (bytes.size() - 16);
    bytes[at] ^= static_cast<uint8_t>(1 + rng() % 255);
    auto index = index_recording(bytes, "damaged");
    ASSERT_TRUE(index);
    // The record holding the flipped byte and all after it are gone (padding and the zero
    // word after the CRC are not checked, so a flip there may survive).
    const size_t holder =
        static_cast<size_t>(std::upper_bound(w.ends.begin(), w.ends.end(), at) - w.ends.begin());
    EXPECT_GE(index.value().records.size(), holder) << at;
    if (index.value().records.size() == holder) {
      EXPECT_NE(index.value().stopped.find("record " + std::to_string(holder + 1)),
                std::string::npos)
          << index.value().stopped;
    }
    for (size_t i = 0; i < index.value().records.size(); ++i) {
      const RecordEntry& e = index.value().records[i];
      EXPECT_EQ(e.length, w.payloads[i].size());
    }
  }
}

TEST_F(RecordingFile, ForeignAndNewerFilesAreRefusedNamingThem) {
  const std::vector<uint8_t> foreign = {'S', 'P', 'H', 'C', 'K', 'P', 'T', 0,
                                        1,   0,   0,   0,   0,   0,   0,   0};
  auto r = index_recording(foreign, "x.ckpt");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kFileError);
  EXPECT_NE(r.error().message.find("x.ckpt"), std::string::npos);
  EXPECT_FALSE(index_recording(std::span<const uint8_t>(), "empty"));
  Written w = write_sample(path);
  w.bytes[8] = kRecordingVersion + 1;
  r = index_recording(w.bytes, "newer");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("newer"), std::string::npos);
  EXPECT_FALSE(MappedFile::open(path.string() + ".missing"));
}

}  // namespace
}  // namespace sph
