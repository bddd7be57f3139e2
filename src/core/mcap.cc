#include "g2p/core/mcap.h"

#include <zlib.h>
#include <zstd.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "g2p/core/error.h"
#include "g2p/core/fileio.h"

namespace g2p::mcap {
namespace {

// record opcodes of the specification
enum Op : uint8_t {
  kHeader = 0x01, kFooter = 0x02, kSchema = 0x03, kChannel = 0x04, kMessage = 0x05,
  kChunk = 0x06, kMessageIndex = 0x07, kChunkIndex = 0x08, kStatistics = 0x0B,
  kSummaryOffset = 0x0E, kDataEnd = 0x0F,
};

// little-endian fields, as the format stores every integer
template <typename T>
void Put(std::string* out, T v) {
  for (size_t i = 0; i < sizeof(T); ++i) out->push_back(char(uint64_t(v) >> (8 * i) & 0xff));
}
void PutString(std::string* out, std::string_view s) {
  Require(s.size() <= std::numeric_limits<uint32_t>::max(), "mcap: a string of {} bytes", s.size());
  Put<uint32_t>(out, uint32_t(s.size()));
  out->append(s);
}
void PutRecord(std::string* out, Op op, std::string_view body) {
  out->push_back(char(op));
  Put<uint64_t>(out, body.size());
  out->append(body);
}

uint32_t Crc(std::string_view bytes, uint32_t crc = 0) {
  // zlib's crc32 takes uInt lengths: feed large buffers in pieces
  while (!bytes.empty()) {
    const size_t n = std::min<size_t>(bytes.size(), 1u << 30);
    crc = uint32_t(crc32(crc, reinterpret_cast<const Bytef*>(bytes.data()), uInt(n)));
    bytes.remove_prefix(n);
  }
  return crc;
}

std::string Zstd(std::string_view in, int level) {
  std::string out(ZSTD_compressBound(in.size()), '\0');
  const size_t n = ZSTD_compress(out.data(), out.size(), in.data(), in.size(), level);
  Require(!ZSTD_isError(n), "mcap: zstd compression failed: {}", ZSTD_getErrorName(n));
  out.resize(n);
  return out;
}

std::string HeaderRecord(const WriterOptions& o) {
  std::string body;
  PutString(&body, o.profile);
  PutString(&body, o.library);
  std::string rec;
  PutRecord(&rec, kHeader, body);
  return rec;
}

}  // namespace

uint64_t Nanoseconds(double seconds) {
  if (!(seconds > 0)) return 0;
  return uint64_t(std::llround(seconds * 1e9));
}

Writer::Writer(WriterOptions options) : options_(std::move(options)) {
  Require(options_.chunk_size > 0, "mcap: chunk_size must be > 0");
  file_.append(kMagic);
  file_ += HeaderRecord(options_);
}

uint16_t Writer::AddSchema(std::string_view name, std::string_view encoding, std::string_view data) {
  Require(!finished_, "mcap: AddSchema after Finish");
  Require(schemas_.size() < 0xfffe, "mcap: too many schemas");
  const auto id = uint16_t(schemas_.size() + 1);
  std::string body;
  Put<uint16_t>(&body, id);
  PutString(&body, name);
  PutString(&body, encoding);
  PutString(&body, data);  // uint32-length-prefixed bytes, the same layout as a string
  std::string rec;
  PutRecord(&rec, kSchema, body);
  file_ += rec;
  schemas_.push_back(std::move(rec));
  return id;
}

uint16_t Writer::AddChannel(uint16_t schema_id, std::string_view topic,
                            std::string_view message_encoding,
                            const std::map<std::string, std::string>& metadata) {
  Require(!finished_, "mcap: AddChannel after Finish");
  Require(schema_id <= schemas_.size(), "mcap: channel '{}' names schema {}, which is not added",
          topic, schema_id);
  Require(channels_.size() < 0xffff, "mcap: too many channels");
  const auto id = uint16_t(channels_.size());
  std::string body;
  Put<uint16_t>(&body, id);
  Put<uint16_t>(&body, schema_id);
  PutString(&body, topic);
  PutString(&body, message_encoding);
  std::string map;
  for (const auto& [k, v] : metadata) {
    PutString(&map, k);
    PutString(&map, v);
  }
  PutString(&body, map);  // a map is its byte length, then the entries
  std::string rec;
  PutRecord(&rec, kChannel, body);
  file_ += rec;
  channels_.push_back(std::move(rec));
  return id;
}

void Writer::Write(uint16_t channel_id, uint64_t time_ns, std::string_view data) {
  Require(!finished_, "mcap: Write after Finish");
  Require(channel_id < channels_.size(), "mcap: message on channel {}, which is not added",
          channel_id);
  if (chunk_.empty()) chunk_start_ = chunk_end_ = time_ns;
  chunk_start_ = std::min(chunk_start_, time_ns);
  chunk_end_ = std::max(chunk_end_, time_ns);
  chunk_index_[channel_id].push_back({time_ns, chunk_.size()});
  chunk_.push_back(char(kMessage));
  Put<uint64_t>(&chunk_, 2 + 4 + 8 + 8 + data.size());
  Put<uint16_t>(&chunk_, channel_id);
  Put<uint32_t>(&chunk_, sequence_[channel_id]++);
  Put<uint64_t>(&chunk_, time_ns);  // log time
  Put<uint64_t>(&chunk_, time_ns);  // publish time
  chunk_.append(data);
  if (stats_.message_count == 0) stats_.message_start_time = stats_.message_end_time = time_ns;
  stats_.message_start_time = std::min(stats_.message_start_time, time_ns);
  stats_.message_end_time = std::max(stats_.message_end_time, time_ns);
  ++stats_.message_count;
  ++stats_.channel_message_counts[channel_id];
  if (chunk_.size() >= options_.chunk_size) CloseChunk();
}

void Writer::CloseChunk() {
  if (chunk_.empty()) return;
  const bool zstd = options_.compression == Compression::kZstd;
  const std::string compressed = zstd ? Zstd(chunk_, options_.zstd_level) : std::string();
  const std::string_view records = zstd ? std::string_view(compressed) : std::string_view(chunk_);
  ChunkIndex index;
  index.start_time = chunk_start_;
  index.end_time = chunk_end_;
  index.offset = file_.size();
  index.compressed_size = records.size();
  index.uncompressed_size = chunk_.size();
  std::string body;
  Put<uint64_t>(&body, chunk_start_);
  Put<uint64_t>(&body, chunk_end_);
  Put<uint64_t>(&body, chunk_.size());
  Put<uint32_t>(&body, Crc(chunk_));
  PutString(&body, zstd ? "zstd" : "");
  Put<uint64_t>(&body, records.size());  // the records are a uint64-length-prefixed byte array
  body.append(records);
  PutRecord(&file_, kChunk, body);
  index.length = file_.size() - index.offset;
  // the message indexes follow their chunk: per channel, (log time, offset in the chunk records)
  const uint64_t indexes_start = file_.size();
  for (const auto& [channel, entries] : chunk_index_) {
    index.message_index_offsets[channel] = file_.size();
    std::string idx;
    Put<uint16_t>(&idx, channel);
    Put<uint32_t>(&idx, uint32_t(entries.size() * 16));
    for (const auto& [t, offset] : entries) {
      Put<uint64_t>(&idx, t);
      Put<uint64_t>(&idx, offset);
    }
    PutRecord(&file_, kMessageIndex, idx);
  }
  index.message_index_length = file_.size() - indexes_start;
  chunk_indexes_.push_back(std::move(index));
  ++stats_.chunk_count;
  chunk_.clear();
  chunk_index_.clear();
}

const std::string& Writer::Finish() {
  if (finished_) return file_;
  CloseChunk();
  std::string data_end;
  Put<uint32_t>(&data_end, Crc(file_));
  PutRecord(&file_, kDataEnd, data_end);

  // summary: schemas, channels, statistics, chunk indexes, each a group with a summary offset
  const uint64_t summary_start = file_.size();
  std::vector<std::tuple<Op, uint64_t, uint64_t>> groups;
  auto group = [&](Op op, auto&& write) {
    const uint64_t start = file_.size();
    write();
    if (file_.size() > start) groups.emplace_back(op, start, file_.size() - start);
  };
  group(kSchema, [&] { for (const auto& r : schemas_) file_ += r; });
  group(kChannel, [&] { for (const auto& r : channels_) file_ += r; });
  group(kStatistics, [&] {
    std::string s;
    Put<uint64_t>(&s, stats_.message_count);
    Put<uint16_t>(&s, uint16_t(schemas_.size()));
    Put<uint32_t>(&s, uint32_t(channels_.size()));
    Put<uint32_t>(&s, 0);  // attachments
    Put<uint32_t>(&s, 0);  // metadata
    Put<uint32_t>(&s, stats_.chunk_count);
    Put<uint64_t>(&s, stats_.message_start_time);
    Put<uint64_t>(&s, stats_.message_end_time);
    std::string counts;
    for (const auto& [channel, n] : stats_.channel_message_counts) {
      Put<uint16_t>(&counts, channel);
      Put<uint64_t>(&counts, n);
    }
    PutString(&s, counts);
    PutRecord(&file_, kStatistics, s);
  });
  group(kChunkIndex, [&] {
    for (const ChunkIndex& c : chunk_indexes_) {
      std::string s;
      Put<uint64_t>(&s, c.start_time);
      Put<uint64_t>(&s, c.end_time);
      Put<uint64_t>(&s, c.offset);
      Put<uint64_t>(&s, c.length);
      std::string offsets;
      for (const auto& [channel, offset] : c.message_index_offsets) {
        Put<uint16_t>(&offsets, channel);
        Put<uint64_t>(&offsets, offset);
      }
      PutString(&s, offsets);
      Put<uint64_t>(&s, c.message_index_length);
      PutString(&s, options_.compression == Compression::kZstd ? "zstd" : "");
      Put<uint64_t>(&s, c.compressed_size);
      Put<uint64_t>(&s, c.uncompressed_size);
      PutRecord(&file_, kChunkIndex, s);
    }
  });
  const uint64_t summary_offset_start = file_.size();
  for (const auto& [op, start, length] : groups) {
    std::string s;
    Put<uint8_t>(&s, op);
    Put<uint64_t>(&s, start);
    Put<uint64_t>(&s, length);
    PutRecord(&file_, kSummaryOffset, s);
  }
  // footer: its CRC covers the summary through the footer's own fields before the CRC
  file_.push_back(char(kFooter));
  Put<uint64_t>(&file_, 8 + 8 + 4);
  Put<uint64_t>(&file_, summary_start);
  Put<uint64_t>(&file_, summary_offset_start);
  const uint32_t crc = Crc(std::string_view(file_).substr(summary_start));
  Put<uint32_t>(&file_, crc);
  file_.append(kMagic);
  finished_ = true;
  return file_;
}

void Writer::Save(const std::string& path) { WriteFileAtomic(path, Finish()); }

}  // namespace g2p::mcap
