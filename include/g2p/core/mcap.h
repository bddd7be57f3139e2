#pragma once
/// An MCAP writer (https://mcap.dev/spec, format version 0): schemas, channels and messages in
/// zstd-compressed chunks, each followed by its message indexes, then a summary section (schemas,
/// channels, statistics, chunk indexes) with summary offsets, so viewers can seek without reading
/// the whole file. Every CRC the format defines is computed (data section, chunks, summary).
///
///   mcap::Writer w;                                   // the file is built in memory
///   uint16_t s = w.AddSchema("foxglove.Log", "jsonschema", schema_json);
///   uint16_t c = w.AddChannel(s, "/log", "json");
///   w.Write(c, t_ns, R"({"message":"hi"})");
///   w.Save("episode.mcap");                           // temporary name, then rename
///
/// No MCAP package is in Debian; the format is small. Attachments and metadata are not written.

#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace g2p::mcap {

/// The file's first and last 8 bytes.
inline constexpr std::string_view kMagic{"\x89MCAP0\r\n", 8};

enum class Compression { kNone, kZstd };

struct WriterOptions {
  Compression compression = Compression::kZstd;
  size_t chunk_size = 1 << 20;  // uncompressed bytes of messages per chunk before it is closed
  int zstd_level = 3;
  std::string profile;          // "" (no ROS profile: Foxglove's own schemas)
  std::string library = "gesture2path";
};

/// Per-file counts (the Statistics record).
struct Statistics {
  uint64_t message_count = 0;
  uint64_t message_start_time = 0, message_end_time = 0;
  uint32_t chunk_count = 0;
  std::map<uint16_t, uint64_t> channel_message_counts;
};

class Writer {
 public:
  explicit Writer(WriterOptions options = {});
  /// Registers a schema (ids start at 1; 0 means "no schema"). `encoding` e.g. "jsonschema".
  uint16_t AddSchema(std::string_view name, std::string_view encoding, std::string_view data);
  /// Registers a channel on `schema_id` (0 or one returned by AddSchema); `message_encoding`
  /// e.g. "json". Throws g2p::Error on an unknown schema.
  uint16_t AddChannel(uint16_t schema_id, std::string_view topic, std::string_view message_encoding,
                      const std::map<std::string, std::string>& metadata = {});
  /// Appends one message; log and publish time are `time_ns` (nanoseconds). Messages may come in
  /// any time order (chunk and file time ranges are their min and max). Throws on an unknown
  /// channel or after Finish().
  void Write(uint16_t channel_id, uint64_t time_ns, std::string_view data);
  /// Closes the data section and writes the summary and footer; returns the whole file. Once.
  const std::string& Finish();
  /// Finish() and write the file atomically (temporary name, then rename; parent folders are
  /// created). Throws g2p::Error naming the path (missing permission, a full disk, ...); no
  /// partial file is left under `path`.
  void Save(const std::string& path);
  const Statistics& statistics() const { return stats_; }

 private:
  struct ChunkIndex {
    uint64_t start_time = 0, end_time = 0, offset = 0, length = 0;
    std::map<uint16_t, uint64_t> message_index_offsets;
    uint64_t message_index_length = 0, compressed_size = 0, uncompressed_size = 0;
  };
  void CloseChunk();

  WriterOptions options_;
  std::string file_;        // magic, header, schemas, channels, chunks, ...
  std::string chunk_;       // the open chunk's uncompressed records
  uint64_t chunk_start_ = 0, chunk_end_ = 0;
  std::map<uint16_t, std::vector<std::pair<uint64_t, uint64_t>>> chunk_index_;  // (time, offset)
  std::vector<std::string> schemas_, channels_;  // their records, repeated in the summary
  std::map<uint16_t, uint32_t> sequence_;
  std::vector<ChunkIndex> chunk_indexes_;
  Statistics stats_;
  bool finished_ = false;
};

/// Nanoseconds of a time in seconds (>= 0; negative times clamp to 0).
uint64_t Nanoseconds(double seconds);

}  // namespace g2p::mcap
