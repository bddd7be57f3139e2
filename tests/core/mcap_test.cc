// mcap::Writer: the record layout of the specification, read back record by record (the
// independent check is web/test/check_mcap.mjs with the official @mcap/core reader).
#include "g2p/core/mcap.h"

#include <gtest/gtest.h>
#include <zlib.h>
#include <zstd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "g2p/core/error.h"
#include "g2p/core/fileio.h"

namespace g2p::mcap {
namespace {

struct Record {
  uint8_t op = 0;
  std::string body;
  size_t offset = 0;
};

template <typename T>
T Get(const std::string& s, size_t at) {
  uint64_t v = 0;
  for (size_t i = 0; i < sizeof(T); ++i) v |= uint64_t(uint8_t(s.at(at + i))) << (8 * i);
  return T(v);
}

// the records between the two magics
std::vector<Record> Records(const std::string& file, size_t from, size_t to) {
  std::vector<Record> out;
  for (size_t at = from; at < to;) {
    Record r;
    r.offset = at;
    r.op = uint8_t(file.at(at));
    const auto n = Get<uint64_t>(file, at + 1);
    r.body = file.substr(at + 9, n);
    out.push_back(r);
    at += 9 + n;
  }
  return out;
}

std::string TwoChannelFile(Compression c, size_t chunk_size, int messages) {
  WriterOptions o;
  o.compression = c;
  o.chunk_size = chunk_size;
  Writer w(o);
  const uint16_t s = w.AddSchema("foxglove.Log", "jsonschema", R"({"type":"object"})");
  const uint16_t a = w.AddChannel(s, "/a", "json");
  const uint16_t b = w.AddChannel(s, "/b", "json", {{"k", "v"}});
  for (int i = 0; i < messages; ++i)
    w.Write(i % 3 == 0 ? b : a, uint64_t(i) * 100000000ull, R"({"message":"hello"})");
  return w.Finish();
}

TEST(Mcap, RecordsFollowTheSpecification) {
  const std::string f = TwoChannelFile(Compression::kZstd, 512, 100);
  ASSERT_EQ(f.substr(0, 8), std::string(kMagic));
  ASSERT_EQ(f.substr(f.size() - 8), std::string(kMagic));
  const auto recs = Records(f, 8, f.size() - 8);
  ASSERT_GE(recs.size(), 8u);
  EXPECT_EQ(recs.front().op, 0x01);  // header
  EXPECT_EQ(recs.back().op, 0x02);   // footer
  const auto summary_start = Get<uint64_t>(recs.back().body, 0);
  const auto summary_offsets = Get<uint64_t>(recs.back().body, 8);
  const auto summary_crc = Get<uint32_t>(recs.back().body, 16);
  // the footer's CRC covers the summary through the footer's own fields before it
  const size_t crc_end = f.size() - 8 - 4;
  EXPECT_EQ(summary_crc, uint32_t(crc32(0, reinterpret_cast<const Bytef*>(f.data() + summary_start),
                                        uInt(crc_end - summary_start))));
  int chunks = 0, data_end = 0, stats = 0, chunk_indexes = 0, offsets = 0;
  uint64_t messages_in_chunks = 0;
  for (const Record& r : recs) {
    if (r.op == 0x06) {  // chunk: decompress and count its messages
      ++chunks;
      const auto uncompressed = Get<uint64_t>(r.body, 16);
      const auto crc = Get<uint32_t>(r.body, 24);
      const auto clen = Get<uint32_t>(r.body, 28);
      EXPECT_EQ(r.body.substr(32, clen), "zstd");
      const auto rlen = Get<uint64_t>(r.body, 32 + clen);
      const std::string packed = r.body.substr(40 + clen, rlen);
      std::string plain(uncompressed, '\0');
      ASSERT_EQ(ZSTD_decompress(plain.data(), plain.size(), packed.data(), packed.size()),
                uncompressed);
      EXPECT_EQ(crc, uint32_t(crc32(0, reinterpret_cast<const Bytef*>(plain.data()), uInt(plain.size()))));
      for (const Record& m : Records(plain, 0, plain.size())) {
        EXPECT_EQ(m.op, 0x05);
        ++messages_in_chunks;
      }
    }
    if (r.op == 0x0F) {
      ++data_end;
      EXPECT_LT(r.offset, summary_start);
      EXPECT_EQ(Get<uint32_t>(r.body, 0),
                uint32_t(crc32(0, reinterpret_cast<const Bytef*>(f.data()), uInt(r.offset))));
    }
    if (r.op == 0x0B) {
      ++stats;
      EXPECT_EQ(Get<uint64_t>(r.body, 0), 100u);       // messages
      EXPECT_EQ(Get<uint16_t>(r.body, 8), 1u);         // schemas
      EXPECT_EQ(Get<uint32_t>(r.body, 10), 2u);        // channels
      EXPECT_EQ(Get<uint32_t>(r.body, 22), uint32_t(chunks));
      EXPECT_EQ(Get<uint64_t>(r.body, 34), 99u * 100000000ull);  // last message time
    }
    if (r.op == 0x08) {  // a chunk index points at a chunk record
      ++chunk_indexes;
      EXPECT_EQ(uint8_t(f.at(Get<uint64_t>(r.body, 16))), 0x06);
    }
    if (r.op == 0x0E) {
      ++offsets;
      EXPECT_GE(r.offset, summary_offsets);
      EXPECT_EQ(uint8_t(f.at(Get<uint64_t>(r.body, 1))), uint8_t(r.body[0]));  // group's first record
    }
  }
  EXPECT_GT(chunks, 3);  // 512-byte chunks
  EXPECT_EQ(messages_in_chunks, 100u);
  EXPECT_EQ(data_end, 1);
  EXPECT_EQ(stats, 1);
  EXPECT_EQ(chunk_indexes, chunks);
  EXPECT_EQ(offsets, 4);  // schemas, channels, statistics, chunk indexes
}

TEST(Mcap, UncompressedChunksAndTheStatistics) {
  WriterOptions o;
  o.compression = Compression::kNone;
  Writer w(o);
  const uint16_t c = w.AddChannel(0, "/raw", "json");  // schemaless
  w.Write(c, 5, "{}");
  w.Write(c, 2, "{}");  // out of order: the time range is the min and max
  const std::string& f = w.Finish();
  EXPECT_EQ(w.statistics().message_count, 2u);
  EXPECT_EQ(w.statistics().message_start_time, 2u);
  EXPECT_EQ(w.statistics().message_end_time, 5u);
  EXPECT_EQ(w.statistics().channel_message_counts.at(c), 2u);
  EXPECT_NE(f.find("{}"), std::string::npos);  // stored as is
  EXPECT_EQ(TwoChannelFile(Compression::kZstd, 512, 100),
            TwoChannelFile(Compression::kZstd, 512, 100));  // deterministic
}

TEST(Mcap, MisuseAndUnwritablePathsAreErrors) {
  Writer w;
  EXPECT_THROW(w.AddChannel(3, "/x", "json"), Error);  // no such schema
  EXPECT_THROW(w.Write(0, 0, "{}"), Error);            // no such channel
  const uint16_t c = w.AddChannel(0, "/x", "json");
  w.Write(c, 0, "{}");
  w.Finish();
  EXPECT_THROW(w.Write(c, 1, "{}"), Error);  // after Finish
  Writer v;
  v.AddChannel(0, "/x", "json");
  try {
    v.Save("/proc/g2p_cannot_write/episode.mcap");
    FAIL() << "saved into /proc";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/proc/g2p_cannot_write"), std::string::npos) << e.what();
  }
  EXPECT_EQ(Nanoseconds(1.5), 1500000000ull);
  EXPECT_EQ(Nanoseconds(-1), 0u);
}

}  // namespace
}  // namespace g2p::mcap
