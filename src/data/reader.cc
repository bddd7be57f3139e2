#include <fmt/format.h>
#include <zlib.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <list>
#include <map>
#include <set>

#include "g2p/core/error.h"
#include "g2p/data/dataset.h"
#include "g2p/data/sampler.h"
#include "h5util.h"

namespace g2p::data {

using h5::Check;
using h5::Id;

namespace {

Id OpenFile(const std::string& file) {
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) Fail("{}: no such dataset file", file);
  h5::Quiet();
  const hid_t id = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (id < 0) h5::Throw(file, "not a readable HDF5 dataset (corrupt or truncated?)");
  return Id(id);
}

enum class Kind { kU8, kI8, kFloat };

// opens `where`/`name` and checks its element kind and shape; `dims` entries < 0 are free
Id OpenChecked(hid_t group, const std::string& file, const std::string& where,
               const std::string& name, Kind kind, const std::vector<int64_t>& dims,
               std::vector<hsize_t>* got_dims) {
  if (!h5::Exists(group, name)) Fail("{}: {}: missing dataset '{}'", file, where, name);
  Id ds = Check(H5Dopen2(group, name.c_str(), H5P_DEFAULT), file,
                where + ": cannot open dataset '" + name + "'");
  Id type = Check(H5Dget_type(ds), file, where + "/" + name + ": H5Dget_type");
  const H5T_class_t cls = H5Tget_class(type);
  const size_t size = H5Tget_size(type);
  bool ok = false;
  const char* want = "";
  switch (kind) {
    case Kind::kU8:
      ok = cls == H5T_INTEGER && size == 1 && H5Tget_sign(type) == H5T_SGN_NONE;
      want = "uint8";
      break;
    case Kind::kI8:
      ok = cls == H5T_INTEGER && size == 1 && H5Tget_sign(type) == H5T_SGN_2;
      want = "int8";
      break;
    case Kind::kFloat:
      ok = cls == H5T_FLOAT;
      want = "floating point";
      break;
  }
  if (!ok) Fail("{}: {}/{}: expected {} elements", file, where, name, want);
  *got_dims = h5::Dims(ds);
  bool shape_ok = got_dims->size() == dims.size();
  for (size_t i = 0; shape_ok && i < dims.size(); ++i)
    shape_ok = dims[i] < 0 || int64_t((*got_dims)[i]) == dims[i];
  if (!shape_ok) {
    std::vector<std::string> g, w;
    for (auto d : *got_dims) g.push_back(std::to_string(d));
    for (auto d : dims) w.push_back(d < 0 ? "*" : std::to_string(d));
    Fail("{}: {}/{}: shape ({}) but expected ({})", file, where, name, fmt::join(g, ", "),
         fmt::join(w, ", "));
  }
  return ds;
}

// whether obs/<name> is an observation channel: a float dataset of (T, dim >= 1) with a name
// that is not a fixed field
bool IsChannel(hid_t obs, const std::string& name, int64_t T) {
  if (IsReservedChannelName(name)) return false;
  Id ds(H5Dopen2(obs, name.c_str(), H5P_DEFAULT));  // fails quietly on a group
  if (!ds.valid()) return false;
  Id type(H5Dget_type(ds));
  const auto dims = h5::Dims(ds);
  return H5Tget_class(type) == H5T_FLOAT && dims.size() == 2 && int64_t(dims[0]) == T &&
         dims[1] >= 1;
}

DemoInfo InspectDemo(hid_t data, const std::string& file, const std::string& name) {
  const std::string where = "/data/" + name;
  Id g = Check(H5Gopen2(data, name.c_str(), H5P_DEFAULT), file, "cannot open " + where);
  DemoInfo d;
  d.file = file;
  d.name = name;
  std::vector<hsize_t> dims;
  OpenChecked(g, file, where, "obs/pose", Kind::kFloat, {-1, 3}, &dims);
  const int64_t T = int64_t(dims[0]);
  if (T <= 0) Fail("{}: {}: obs/pose has no samples", file, where);
  d.length = T;
  OpenChecked(g, file, where, "obs/rgb", Kind::kU8, {T, -1, -1, 3}, &dims);
  if (dims[1] != dims[2] || dims[1] == 0)
    Fail("{}: {}/obs/rgb: images must be square, got {}x{}", file, where, dims[1], dims[2]);
  d.image_size = int(dims[1]);
  OpenChecked(g, file, where, "obs/occupancy", Kind::kI8, {T, -1, -1}, &dims);
  if (dims[1] != dims[2] || dims[1] == 0)
    Fail("{}: {}/obs/occupancy: grids must be square, got {}x{}", file, where, dims[1], dims[2]);
  d.grid_size = int(dims[1]);
  OpenChecked(g, file, where, "obs/goal", Kind::kFloat, {T, 2}, &dims);
  OpenChecked(g, file, where, "actions", Kind::kFloat, {T, 2}, &dims);
  // every further obs/<name> of floats (T, dim) is an observation channel; other fields (of
  // datasets written by other tools) are not the project's and are left alone
  Id obs = Check(H5Gopen2(g, "obs", H5P_DEFAULT), file, "cannot open " + where + "/obs");
  for (const std::string& name : h5::Children(obs, file, where + "/obs"))
    if (IsChannel(obs, name, T)) d.channels.push_back(name);
  // attributes
  d.gesture = h5::ReadStringAttr(g, "gesture", file, where);
  d.participant = h5::ReadStringAttr(g, "participant", file, where);
  d.seed = h5::ReadUint64Attr(g, "seed", file, where);
  d.index = h5::ReadInt64Attr(g, "episode_index", file, where);
  d.retries = int(h5::ReadInt64Attr(g, "retries", file, where));
  d.duration_s = h5::ReadDoubleAttr(g, "duration", file, where);
  d.dt = h5::ReadDoubleAttr(g, "dt", file, where);
  if (h5::HasAttr(g, "gesture_onset"))
    d.gesture_onset_s = h5::ReadDoubleAttr(g, "gesture_onset", file, where);
  d.judge_passed = h5::ReadInt64Attr(g, "judge_passed", file, where) != 0;
  if (h5::HasAttr(g, "label_start")) {
    d.label_start = h5::ReadInt64Attr(g, "label_start", file, where);
    Require(d.label_start >= 0 && d.label_start < T, "{}: {}: label_start = {} outside [0, {})",
            file, where, d.label_start, T);
  }
  d.judge_score = h5::ReadDoubleAttr(g, "judge_score", file, where);
  const int64_t n = h5::ReadInt64Attr(g, "num_samples", file, where);
  if (n != T) Fail("{}: {}: num_samples = {} but obs/pose has {} samples", file, where, n, T);
  return d;
}

std::vector<DemoInfo> ListFile(const std::string& file) {
  Id f = OpenFile(file);
  if (!h5::Exists(f, "data")) Fail("{}: missing group '/data'", file);
  Id data = Check(H5Gopen2(f, "data", H5P_DEFAULT), file, "cannot open /data");
  std::vector<DemoInfo> demos;
  for (const std::string& name : h5::Children(data, file, "/data"))
    if (name.rfind("demo_", 0) == 0) demos.push_back(InspectDemo(data, file, name));
  std::sort(demos.begin(), demos.end(),
            [](const DemoInfo& a, const DemoInfo& b) { return a.index < b.index; });
  // every demo in exactly one mask
  std::map<std::string, std::string> split;
  for (const char* mask : {"train", "valid"}) {
    const std::string path = std::string("mask/") + mask;
    for (const std::string& name : h5::ReadStringList(f, path, file)) {
      if (!h5::Exists(data, name))
        Fail("{}: /{} names '{}', which is not in /data", file, path, name);
      if (split.count(name)) Fail("{}: '{}' is in both /mask/train and /mask/valid", file, name);
      split[name] = mask;
    }
  }
  for (DemoInfo& d : demos) {
    auto it = split.find(d.name);
    if (it == split.end())
      Fail("{}: /data/{} is in neither /mask/train nor /mask/valid", file, d.name);
    d.split = it->second;
  }
  return demos;
}

template <class T>
void ReadAll(hid_t g, const std::string& name, hid_t mem, std::vector<T>* out, size_t count,
             const std::string& file, const std::string& where) {
  Id ds = Check(H5Dopen2(g, name.c_str(), H5P_DEFAULT), file, where + ": cannot open " + name);
  // HDF5 writes every element of the dataset: one of another size would overrun the buffer
  Id space = Check(H5Dget_space(ds), file, where + ": cannot read the shape of " + name);
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  if (n != hssize_t(count))
    Fail("{}: {}/{} has {} values, expected {}", file, where, name, n, count);
  out->resize(count);
  Check(H5Dread(ds, mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, out->data()), file,
        where + ": cannot read '" + name + "'");
}

// throws naming the field and the sample unless every value of `v` (`per` values per sample) is
// finite: NaN or inf in a demonstration is caught where it enters, not as a NaN loss
template <class T>
void RequireFinite(const std::vector<T>& v, size_t per, const std::string& file,
                   const std::string& where, const std::string& field) {
  for (size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i]))
      Fail("{}: {}/{} has a non-finite value ({}) at sample {}", file, where, field, double(v[i]),
           i / per);
}

// the observation channel `name` of demo group `g` (T samples; InspectDemo checked its shape)
ChannelTrack ReadChannel(hid_t g, const std::string& name, int64_t T, const std::string& file,
                         const std::string& where) {
  const std::string path = "obs/" + name;
  Id ds = Check(H5Dopen2(g, path.c_str(), H5P_DEFAULT), file, where + ": cannot open " + path);
  ChannelTrack c;
  c.name = name;
  c.dim = int(h5::Dims(ds).at(1));
  c.mirror = h5::HasAttr(ds, "mirror")
                 ? h5::ReadFloatsAttr(ds, "mirror", size_t(c.dim), file, where + "/" + path)
                 : std::vector<float>(size_t(c.dim), 1.f);
  MirrorSigns(c.mirror, size_t(c.dim), file + ": " + where + "/" + path);
  ds.Reset();
  ReadAll(g, path, H5T_NATIVE_FLOAT, &c.values, size_t(T) * size_t(c.dim), file, where);
  RequireFinite(c.values, size_t(c.dim), file, where, path);
  return c;
}

// the channels `names` of demo `d` (group `g`), interleaved per sample (T * the sum of their
// dims), and their mirror signs in that order
std::vector<float> ReadInputs(hid_t g, const DemoInfo& d, const std::vector<std::string>& names,
                              std::vector<float>* mirror) {
  const std::string where = "/data/" + d.name;
  std::vector<ChannelTrack> tracks;
  mirror->clear();
  for (const std::string& name : names) {
    if (std::find(d.channels.begin(), d.channels.end(), name) == d.channels.end())
      Fail("{}: {} has no observation channel '{}' (the network's inputs name it; the demo has {})",
           d.file, where, name,
           d.channels.empty() ? "none" : fmt::format("{}", fmt::join(d.channels, ", ")));
    tracks.push_back(ReadChannel(g, name, d.length, d.file, where));
    mirror->insert(mirror->end(), tracks.back().mirror.begin(), tracks.back().mirror.end());
  }
  const size_t D = mirror->size();
  std::vector<float> out(size_t(d.length) * D);
  for (int64_t t = 0; t < d.length; ++t) {
    float* dst = out.data() + size_t(t) * D;
    for (const ChannelTrack& c : tracks)
      dst = std::copy_n(c.values.data() + size_t(t) * size_t(c.dim), c.dim, dst);
  }
  return out;
}

}  // namespace

std::vector<DemoInfo> ListDemos(const std::vector<std::string>& files) {
  std::lock_guard lock(h5::H5Mutex());
  std::vector<DemoInfo> all;
  for (const std::string& file : files) {
    auto demos = ListFile(file);
    all.insert(all.end(), demos.begin(), demos.end());
  }
  return all;
}

std::string ReadConfigJson(const std::string& file) {
  std::lock_guard lock(h5::H5Mutex());
  Id f = OpenFile(file);
  if (!h5::Exists(f, "data")) Fail("{}: missing group '/data'", file);
  Id data = Check(H5Gopen2(f, "data", H5P_DEFAULT), file, "cannot open /data");
  return h5::ReadStringAttr(data, "config", file, "/data");
}

Episode ReadEpisode(const std::string& file, const std::string& demo, bool with_frames) {
  std::lock_guard lock(h5::H5Mutex());
  Id f = OpenFile(file);
  const std::string where = "/data/" + demo;
  if (!h5::Exists(f, "data/" + demo)) Fail("{}: missing group '{}'", file, where);
  Id data = Check(H5Gopen2(f, "data", H5P_DEFAULT), file, "cannot open /data");
  const DemoInfo info = InspectDemo(data, file, demo);
  Id g = Check(H5Gopen2(data, demo.c_str(), H5P_DEFAULT), file, "cannot open " + where);
  Episode e;
  const size_t T = size_t(info.length);
  e.image_size = info.image_size;
  e.grid_size = info.grid_size;
  if (with_frames) {
    ReadAll(g, "obs/rgb", H5T_NATIVE_UINT8, &e.rgb, T * e.image_size * e.image_size * 3, file,
            where);
    ReadAll(g, "obs/occupancy", H5T_NATIVE_INT8, &e.occupancy, T * e.grid_size * e.grid_size, file,
            where);
  }
  ReadAll(g, "obs/pose", H5T_NATIVE_DOUBLE, &e.pose, 3 * T, file, where);
  ReadAll(g, "obs/goal", H5T_NATIVE_DOUBLE, &e.goal, 2 * T, file, where);
  ReadAll(g, "actions", H5T_NATIVE_DOUBLE, &e.actions, 2 * T, file, where);
  if (h5::Exists(g, "person"))
    ReadAll(g, "person", H5T_NATIVE_DOUBLE, &e.person, 3 * T, file, where);
  RequireFinite(e.pose, 3, file, where, "obs/pose");
  RequireFinite(e.goal, 2, file, where, "obs/goal");
  RequireFinite(e.actions, 2, file, where, "actions");
  RequireFinite(e.person, 3, file, where, "person");
  for (const std::string& name : info.channels)
    e.channels.push_back(ReadChannel(g, name, info.length, file, where));
  e.index = info.index;
  e.gesture = info.gesture;
  e.participant = info.participant;
  e.seed = info.seed;
  e.retries = info.retries;
  e.dt = info.dt;
  e.gesture_onset_s = info.gesture_onset_s;
  e.label_start = info.label_start;
  e.judge_passed = info.judge_passed;
  e.judge_score = info.judge_score;
  e.verdict_json = h5::ReadStringAttr(g, "verdict", file, where);
  e.scenario_json = h5::ReadStringAttr(g, "scenario", file, where);
  e.split = h5::ReadStringAttr(g, "split", file, where);
  return e;
}

// ---- windows ---------------------------------------------------------------------------------

struct Hdf5Windows::Impl {
  struct Demo {
    int file = 0;
    std::vector<double> pose, goal;
    std::vector<float> inputs;  // T * input_dim: the channels of WindowOptions::inputs
  };
  // one per-step dataset: its handle and whether its chunks can be inflated outside the lock
  struct Stream {
    Id ds;
    hsize_t chunk_t = 0;     // samples per chunk
    bool raw = false;        // only shuffle/deflate on 1-byte elements, whole frames per chunk
    int deflate_index = -1;  // position of deflate in the filter pipeline (-1: none)
  };
  struct Open {
    int demo = -1;
    Stream rgb, occupancy;
  };
  std::vector<std::string> paths;
  std::vector<Id> files;
  std::vector<Demo> demos;
  std::vector<int64_t> offsets;   // window offset of each demo, plus the total at the end
  mutable std::list<Open> cache;  // most recently used first
  int64_t chunk_cache_bytes = 0;
  size_t cache_demos = 8;
  uint64_t serial = NextSerial();  // names this source in the per-thread chunk caches

  static uint64_t NextSerial() {
    static std::atomic<uint64_t> next{1};
    return next++;
  }

  // the open datasets of demo d (caller holds the HDF5 lock)
  Open& Acquire(int d, const DemoInfo& info) const {
    for (auto it = cache.begin(); it != cache.end(); ++it)
      if (it->demo == d) {
        cache.splice(cache.begin(), cache, it);
        return cache.front();
      }
    Open o;
    o.demo = d;
    const std::string& file = paths[size_t(demos[size_t(d)].file)];
    Id dapl(H5Pcreate(H5P_DATASET_ACCESS));
    H5Pset_chunk_cache(dapl, 521, size_t(chunk_cache_bytes), 0.75);
    const std::string base = "data/" + info.name + "/obs/";
    const hid_t f = files[size_t(demos[size_t(d)].file)];
    for (auto [stream, name] : {std::pair{&o.rgb, "rgb"}, std::pair{&o.occupancy, "occupancy"}}) {
      stream->ds =
          Check(H5Dopen2(f, (base + name).c_str(), dapl), file, "cannot open /" + base + name);
      Inspect(stream);
    }
    cache.push_front(std::move(o));
    while (cache.size() > cache_demos) cache.pop_back();
    return cache.front();
  }

  // chunks of whole frames, 1-byte elements and only shuffle (a no-op on 1-byte elements) and
  // deflate: then a window's raw chunks are read under the lock and inflated outside it
  static void Inspect(Stream* s) {
    Id dcpl(H5Dget_create_plist(s->ds));
    Id type(H5Dget_type(s->ds));
    const auto dims = h5::Dims(s->ds);
    std::vector<hsize_t> chunk(dims.size());
    if (H5Pget_layout(dcpl) != H5D_CHUNKED || H5Tget_size(type) != 1 ||
        H5Pget_chunk(dcpl, int(chunk.size()), chunk.data()) != int(dims.size()))
      return;
    for (size_t i = 1; i < dims.size(); ++i)
      if (chunk[i] != dims[i]) return;
    const int n = H5Pget_nfilters(dcpl);
    for (int i = 0; i < n; ++i) {
      unsigned flags = 0;
      size_t nelem = 0;
      unsigned values[8];
      const H5Z_filter_t id =
          H5Pget_filter2(dcpl, unsigned(i), &flags, &nelem, values, 0, nullptr, nullptr);
      if (id == H5Z_FILTER_DEFLATE)
        s->deflate_index = i;
      else if (id != H5Z_FILTER_SHUFFLE)
        return;
    }
    s->chunk_t = chunk[0];
    s->raw = true;
  }
};

namespace {

// the raw (still compressed) chunks of one window, per thread
struct RawChunk {
  int64_t t0 = 0;  // first sample of the chunk
  uint32_t mask = 0;
  std::vector<unsigned char> bytes;
};

// one inflated chunk in a thread's cache
struct CachedChunk {
  uint64_t owner = 0;  // Impl::serial of the source
  int demo = -1, which = -1;
  int64_t t0 = -1;
  uint64_t used = 0;
  std::vector<unsigned char> data;
};

// a per-thread cache of inflated chunks (consecutive windows share most of their chunks) and
// the raw chunks of the window being read
struct ChunkCache {
  std::vector<CachedChunk> chunks;
  uint64_t tick = 0;
  std::vector<RawChunk> misses;

  // the chunk of stream `which` (0 rgb, 1 occupancy) at sample t0 of demo `demo` of the
  // source `owner`, or nullptr
  CachedChunk* Find(uint64_t owner, int demo, int which, int64_t t0) {
    for (CachedChunk& c : chunks)
      if (c.owner == owner && c.demo == demo && c.which == which && c.t0 == t0) return &c;
    return nullptr;
  }
};

// this thread's chunk cache
ChunkCache& ThreadChunkCache() {
  thread_local ChunkCache cache;
  return cache;
}

// the samples lo..n of one window of demo `demo`, after `pad` repeats of the first
struct WindowSpan {
  int demo = 0;
  int64_t n = 0, lo = 0;
  size_t pad = 0;
};

// the raw chunks one window still needs inflated (read under the lock), per stream
struct PendingChunks {
  int deflate_index[2] = {-1, -1};
  int64_t chunk_t[2] = {0, 0};
  size_t miss_count = 0;
  std::array<int, 64> miss_which{};
};

// reads the compressed chunks of stream `which` (dataset ds) holding the span's samples that
// this thread has not inflated yet into cache->misses (caller holds the HDF5 lock)
void ReadMissingChunks(hid_t ds, int which, const WindowSpan& span, uint64_t owner,
                       const DemoInfo& info, ChunkCache* cache, PendingChunks* pending) {
  const int64_t ct = pending->chunk_t[which];
  for (int64_t t0 = (span.lo / ct) * ct; t0 <= span.n; t0 += ct) {
    // a hit is touched now, so the inflating below cannot evict it
    if (CachedChunk* hit = cache->Find(owner, span.demo, which, t0)) {
      hit->used = ++cache->tick;
      continue;
    }
    Require(pending->miss_count < pending->miss_which.size(),
            "windows: more than 64 chunks in one window");
    if (cache->misses.size() <= pending->miss_count) cache->misses.resize(pending->miss_count + 1);
    RawChunk& rc = cache->misses[pending->miss_count];
    pending->miss_which[pending->miss_count++] = which;
    rc.t0 = t0;
    hsize_t offset[4] = {hsize_t(t0), 0, 0, 0};
    hsize_t bytes = 0;
    Check(H5Dget_chunk_storage_size(ds, offset, &bytes), info.file,
          fmt::format("/data/{}: chunk at sample {}", info.name, t0));
    rc.bytes.resize(size_t(bytes));
    Check(H5Dread_chunk(ds, H5P_DEFAULT, offset, &rc.mask, rc.bytes.data()), info.file,
          fmt::format("/data/{}: cannot read the chunk at sample {}", info.name, t0));
  }
}

// the hyperslab read of the span's samples of dataset ds (frames of frame_dims) into dst
// (caller holds the HDF5 lock)
void ReadFrames(hid_t ds, hid_t mem_type, void* dst, std::vector<hsize_t> frame_dims,
                const char* what, const WindowSpan& span, const DemoInfo& info) {
  std::vector<hsize_t> start(frame_dims.size() + 1, 0), dims(frame_dims.size() + 1);
  start[0] = hsize_t(span.lo);
  dims[0] = hsize_t(span.n - span.lo + 1);
  std::copy(frame_dims.begin(), frame_dims.end(), dims.begin() + 1);
  Id file_space(H5Dget_space(ds));
  Check(H5Sselect_hyperslab(file_space, H5S_SELECT_SET, start.data(), nullptr, dims.data(),
                            nullptr),
        info.file, "hyperslab");
  Id mem_space(H5Screate_simple(int(dims.size()), dims.data(), nullptr));
  Check(H5Dread(ds, mem_type, mem_space, file_space, H5P_DEFAULT, dst), info.file,
        fmt::format("/data/{}/obs/{}: cannot read samples {}..{}", info.name, what, span.lo,
                    span.n));
}

// inflates the pending raw chunks into the least recently used cache slots (outside the lock,
// so threads run in parallel here); frames[which] is a frame's size in bytes
void InflateChunks(const PendingChunks& pending, const size_t frames[2], uint64_t owner,
                   int demo, const DemoInfo& info, ChunkCache* cache) {
  for (size_t m = 0; m < pending.miss_count; ++m) {
    const RawChunk& rc = cache->misses[m];
    const int which = pending.miss_which[m];
    CachedChunk* slot = &cache->chunks[0];
    for (CachedChunk& c : cache->chunks)
      if (c.used < slot->used) slot = &c;
    // every chunk, the edge one too, holds chunk_t whole frames
    const size_t want = size_t(pending.chunk_t[which]) * frames[which];
    slot->owner = 0;
    if (pending.deflate_index[which] >= 0 && !(rc.mask & (1u << pending.deflate_index[which]))) {
      slot->data.resize(want);
      uLongf size = uLongf(want);
      const int z = uncompress(slot->data.data(), &size, rc.bytes.data(), uLong(rc.bytes.size()));
      Require(z == Z_OK && size == uLongf(want),
              "{}: /data/{}: corrupt compressed chunk at sample {} (zlib {})", info.file,
              info.name, rc.t0, z);
    } else {
      Require(rc.bytes.size() == want, "{}: /data/{}: chunk at sample {} has {} bytes, not {}",
              info.file, info.name, rc.t0, rc.bytes.size(), want);
      slot->data.assign(rc.bytes.begin(), rc.bytes.end());
    }
    slot->owner = owner;
    slot->demo = demo;
    slot->which = which;
    slot->t0 = rc.t0;
    slot->used = ++cache->tick;
  }
}

// copies the span's samples from the cached chunks into the window's rgb and occupancy
void CopyFromChunks(const PendingChunks& pending, const size_t frames[2], uint64_t owner,
                    const WindowSpan& span, ChunkCache* cache, Window* out) {
  for (int which = 0; which < 2; ++which) {
    unsigned char* dst = which == 0 ? reinterpret_cast<unsigned char*>(out->rgb.data())
                                    : reinterpret_cast<unsigned char*>(out->occupancy.data());
    const int64_t ct = pending.chunk_t[which];
    const size_t frame = frames[which];
    for (int64_t t0 = (span.lo / ct) * ct; t0 <= span.n; t0 += ct) {
      CachedChunk* c = cache->Find(owner, span.demo, which, t0);
      Require(c != nullptr, "windows: chunk cache miss (more than 64 chunks per window?)");
      c->used = ++cache->tick;
      for (int64_t t = std::max(t0, span.lo); t < std::min(t0 + ct, span.n + 1); ++t)
        std::memcpy(dst + (span.pad + size_t(t - span.lo)) * frame,
                    c->data.data() + size_t(t - t0) * frame, frame);
    }
  }
}

// Hdf5Windows::Open's arguments, before any file is read
void CheckWindowOptions(const std::vector<std::string>& files, const WindowOptions& options) {
  Require(!files.empty(), "windows: no dataset files given");
  Require(options.split == "train" || options.split == "valid" || options.split == "all",
          "windows: split must be train, valid or all, got '{}'", options.split);
  Require(options.k > 0 && options.l > 0, "windows: k and l must be > 0 (got {}, {})", options.k,
          options.l);
  for (size_t i = 0; i < options.inputs.size(); ++i) {
    CheckChannelName(options.inputs[i], "windows: inputs");
    for (size_t j = 0; j < i; ++j)
      Require(options.inputs[j] != options.inputs[i], "windows: input '{}' is named twice",
              options.inputs[i]);
  }
  for (const std::string& h : options.head_only)
    Require(std::find(files.begin(), files.end(), h) != files.end(),
            "windows: head-only file {} is not one of the dataset files", h);
}

}  // namespace

std::unique_ptr<Hdf5Windows> Hdf5Windows::Open(const std::vector<std::string>& files,
                                               const WindowOptions& options) {
  CheckWindowOptions(files, options);
  std::unique_ptr<Hdf5Windows> w(new Hdf5Windows());
  w->options_ = options;
  w->impl_ = std::make_unique<Impl>();
  Impl& impl = *w->impl_;
  impl.paths = files;
  impl.chunk_cache_bytes = options.chunk_cache_bytes;
  impl.cache_demos = size_t(std::max(1, options.cache_demos));
  const std::set<std::string> gestures(options.gestures.begin(), options.gestures.end());

  std::lock_guard lock(h5::H5Mutex());
  impl.offsets.push_back(0);
  for (size_t fi = 0; fi < files.size(); ++fi) {
    const std::string& file = files[fi];
    std::vector<DemoInfo> demos = ListFile(file);
    impl.files.push_back(OpenFile(file));
    const bool head_only =
        std::find(options.head_only.begin(), options.head_only.end(), file) != options.head_only.end();
    for (DemoInfo& d : demos) {
      if (options.split != "all" && d.split != options.split) continue;
      if (!gestures.empty() && !gestures.count(d.gesture)) continue;
      if (head_only) {
        d.head_only = true;
        d.label_start = 0;
      }
      // a DAgger rollout's windows start where the expert took over (its labels are the expert's)
      const int64_t count =
          std::max<int64_t>(0, WindowCount(d.length, options.l, options.pad_end) - d.label_start);
      if (count == 0) continue;
      if (w->demos_.empty()) {
        w->shape_ = WindowShape{options.k, options.l, d.image_size, d.grid_size};
      } else {
        Require(d.image_size == w->shape_.image_size && d.grid_size == w->shape_.grid_size,
                "{}: /data/{} has {}x{} images and {}x{} grids, but {} has {}x{} and {}x{}", file,
                d.name, d.image_size, d.image_size, d.grid_size, d.grid_size,
                w->demos_.front().file, w->shape_.image_size, w->shape_.image_size,
                w->shape_.grid_size, w->shape_.grid_size);
      }
      // poses and goals of every selected demo stay in memory
      Impl::Demo demo;
      demo.file = int(fi);
      Id g = Check(H5Gopen2(impl.files.back(), ("data/" + d.name).c_str(), H5P_DEFAULT), file,
                   "cannot open /data/" + d.name);
      ReadAll(g, "obs/pose", H5T_NATIVE_DOUBLE, &demo.pose, size_t(3 * d.length), file,
              "/data/" + d.name);
      ReadAll(g, "obs/goal", H5T_NATIVE_DOUBLE, &demo.goal, size_t(2 * d.length), file,
              "/data/" + d.name);
      RequireFinite(demo.pose, 3, file, "/data/" + d.name, "obs/pose");
      RequireFinite(demo.goal, 2, file, "/data/" + d.name, "obs/goal");
      std::vector<float> mirror;
      demo.inputs = ReadInputs(g, d, options.inputs, &mirror);
      if (w->demos_.empty()) {
        w->shape_.inputs = options.inputs;
        w->shape_.input_mirror = mirror;
      }
      Require(mirror == w->shape_.input_mirror,
              "{}: /data/{}: the input channels {} have other sizes or mirror signs than in {}",
              file, d.name, fmt::join(options.inputs, ", "),
              w->demos_.empty() ? file : w->demos_.front().file);
      impl.demos.push_back(std::move(demo));
      impl.offsets.push_back(impl.offsets.back() + count);
      w->demos_.push_back(std::move(d));
    }
  }
  Require(!w->demos_.empty(), "windows: no demos of split '{}'{} in {} file(s)", options.split,
          gestures.empty() ? "" : fmt::format(" and gestures {}", fmt::join(gestures, ", ")),
          files.size());
  return w;
}

Hdf5Windows::~Hdf5Windows() {
  // HDF5 handles are released under the lock
  std::lock_guard lock(h5::H5Mutex());
  impl_.reset();
}

int64_t Hdf5Windows::size() const { return impl_->offsets.back(); }

std::pair<int, int64_t> Hdf5Windows::Locate(int64_t index) const {
  Require(index >= 0 && index < size(), "windows: index {} is outside [0, {})", index, size());
  const auto& off = impl_->offsets;
  const int d = int(std::upper_bound(off.begin(), off.end(), index) - off.begin()) - 1;
  return {d, index - off[size_t(d)] + demos_[size_t(d)].label_start};
}

double Hdf5Windows::SinceOnset(int64_t index) const {
  const auto [d, n] = Locate(index);
  const DemoInfo& info = demos_[size_t(d)];
  return info.gesture_onset_s < 0 ? kNoOnset : double(n) * info.dt - info.gesture_onset_s;
}

std::string Hdf5Windows::GestureOf(int64_t index) const {
  return demos_[size_t(Locate(index).first)].gesture;
}

void Hdf5Windows::Get(int64_t index, Window* out) const {
  const auto [d, n] = Locate(index);
  const DemoInfo& info = demos_[size_t(d)];
  const int k = shape_.k;
  const hsize_t H = hsize_t(shape_.image_size), G = hsize_t(shape_.grid_size);
  const size_t frame_rgb = H * H * 3, frame_occ = G * G;
  out->rgb.resize(size_t(k) * frame_rgb);
  out->occupancy.resize(size_t(k) * frame_occ);
  // the real frames are one contiguous range; missing ones before 0 repeat frame 0
  const int64_t lo = std::max<int64_t>(0, n - (k - 1));
  const hsize_t count = hsize_t(n - lo + 1);
  const size_t pad = size_t(k) - count;
  const WindowSpan span{d, n, lo, pad};
  ChunkCache& cache = ThreadChunkCache();
  PendingChunks pending;
  bool fast = false;
  {
    std::lock_guard lock(h5::H5Mutex());
    Impl::Open& o = impl_->Acquire(d, info);
    fast = o.rgb.raw && o.occupancy.raw;
    if (fast) {
      // room for two windows' chunks of both streams
      const size_t need =
          size_t(2 * (k / std::max<hsize_t>(1, std::min(o.rgb.chunk_t, o.occupancy.chunk_t)) + 2));
      // or as many chunks as frame_cache_mb holds (a demo-major order inflates each about once)
      const size_t chunk_bytes = size_t(o.rgb.chunk_t) * frame_rgb;
      const size_t room = std::max(
          2 * need, size_t(options_.frame_cache_mb) * (size_t(1) << 20) / std::max<size_t>(1, chunk_bytes));
      if (cache.chunks.size() < room) cache.chunks.resize(room);
      // the compressed chunks holding samples lo..n that this thread has not inflated yet
      int which = 0;
      for (const Impl::Stream* st : {&o.rgb, &o.occupancy}) {
        pending.deflate_index[which] = st->deflate_index;
        pending.chunk_t[which] = int64_t(st->chunk_t);
        ReadMissingChunks(st->ds, which, span, impl_->serial, info, &cache, &pending);
        ++which;
      }
    } else {
      ReadFrames(o.rgb.ds, H5T_NATIVE_UINT8, out->rgb.data() + pad * frame_rgb, {H, H, 3}, "rgb",
                 span, info);
      ReadFrames(o.occupancy.ds, H5T_NATIVE_INT8, out->occupancy.data() + pad * frame_occ, {G, G},
                 "occupancy", span, info);
    }
  }
  if (fast) {
    const size_t frames[2] = {frame_rgb, frame_occ};
    InflateChunks(pending, frames, impl_->serial, d, info, &cache);
    CopyFromChunks(pending, frames, impl_->serial, span, &cache, out);
  }
  for (size_t j = 0; j < pad; ++j) {
    std::copy_n(out->rgb.data() + pad * frame_rgb, frame_rgb, out->rgb.data() + j * frame_rgb);
    std::copy_n(out->occupancy.data() + pad * frame_occ, frame_occ,
                out->occupancy.data() + j * frame_occ);
  }
  const Impl::Demo& demo = impl_->demos[size_t(d)];
  WindowTargets(demo.pose, demo.goal, n, shape_.l, &out->tau, &out->deltas);
  // the input channels of the k history steps, oldest first (before 0 the first repeats)
  const size_t D = size_t(shape_.input_dim());
  out->inputs.resize(size_t(k) * D);
  for (int j = 0; j < k; ++j)
    std::copy_n(demo.inputs.data() + size_t(std::max<int64_t>(0, n - (k - 1) + j)) * D, D,
                out->inputs.data() + size_t(j) * D);
  out->gesture = info.gesture;
  out->since_onset_s = SinceOnset(index);
  out->head_only = info.head_only;
}

std::unique_ptr<WindowSource> OpenWindows(const std::vector<std::string>& files,
                                          const WindowOptions& options) {
  return Hdf5Windows::Open(files, options);
}

}  // namespace g2p::data
