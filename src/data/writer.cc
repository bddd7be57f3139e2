#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <utility>
#include <nlohmann/json.hpp>

#include "g2p/core/error.h"
#include "g2p/core/fileio.h"
#include "g2p/core/output_guard.h"
#include "g2p/data/dataset.h"
#include "h5util.h"

namespace g2p::data {

using h5::Check;
using h5::Id;

namespace {
constexpr int kFormatVersion = 1;
}  // namespace

DatasetWriter::DatasetWriter(std::string path, WriterOptions options)
    : path_(std::move(path)), tmp_path_(TempPathFor(path_)), options_(options) {
  Require(options_.deflate_level >= 0 && options_.deflate_level <= 9,
          "{}: deflate_level must be in [0, 9], got {}", path_, options_.deflate_level);
  Require(options_.chunk_frames > 0, "{}: chunk_frames must be > 0", path_);
  const auto parent = std::filesystem::path(path_).parent_path();
  if (!parent.empty()) MakeDirs(parent.string());
  std::lock_guard lock(h5::H5Mutex());
  h5::Quiet();
  // the file creation list is a group creation list: no times on the root group either
  Id fcpl = h5::NoTimesPlist(H5P_FILE_CREATE);
  file_ = Check(H5Fcreate(tmp_path_.c_str(), H5F_ACC_TRUNC, fcpl, H5P_DEFAULT), path_,
                "cannot create the dataset file")
              .release();
  Id gcpl = h5::NoTimesPlist(H5P_GROUP_CREATE);
  const hid_t data = H5Gcreate2(file_, "data", H5P_DEFAULT, gcpl, H5P_DEFAULT);
  if (data < 0) {  // the destructor does not run for a constructor that throws
    H5Fclose(std::exchange(file_, H5I_INVALID_HID));
    std::error_code ec;
    std::filesystem::remove(tmp_path_, ec);
  }
  Check(data, path_, "cannot create /data");
}

DatasetWriter::~DatasetWriter() {
  if (finished_) return;
  std::lock_guard lock(h5::H5Mutex());
  if (file_ >= 0) H5Fclose(file_);  // after an error: its status does not matter any more
  H5Eclear2(H5E_DEFAULT);
  std::error_code ec;
  std::filesystem::remove(tmp_path_, ec);
}

void DatasetWriter::Register(const std::string& name, const std::string& split, int64_t length,
                             int image, int grid) {
  Require(std::find(names_.begin(), names_.end(), name) == names_.end(), "{}: duplicate demo '{}'",
          path_, name);
  if (names_.empty()) {
    image_size_ = image;
    grid_size_ = grid;
  }
  Require(image == image_size_ && grid == grid_size_,
          "{}: {} has {}x{} images and {}x{} grids, but the first demo has {}x{} and {}x{}", path_,
          name, image, image, grid, grid, image_size_, image_size_, grid_size_, grid_size_);
  names_.push_back(name);
  (split == "valid" ? valid_ : train_).push_back(name);
  total_ += length;
}

void DatasetWriter::Add(const Episode& e) {
  Require(!finished_, "{}: Add after Finish", path_);
  e.Validate();
  const std::string name = e.name();
  Register(name, e.split, e.length(), e.image_size, e.grid_size);
  std::lock_guard lock(h5::H5Mutex());
  const std::string& f = path_;
  Id gcpl = h5::NoTimesPlist(H5P_GROUP_CREATE);
  const std::string group = "data/" + name;
  Id g = Check(H5Gcreate2(file_, group.c_str(), H5P_DEFAULT, gcpl, H5P_DEFAULT), f,
               "cannot create /" + group);
  const hsize_t T = hsize_t(e.length());
  const hsize_t c = std::min<hsize_t>(T, hsize_t(options_.chunk_frames));
  const hsize_t H = hsize_t(e.image_size), G = hsize_t(e.grid_size);
  const int z = options_.deflate_level;
  const bool sh = options_.shuffle;
  // per-step datasets, chunked along time
  h5::WriteDataset(g, "obs/rgb", H5T_NATIVE_UINT8, {T, H, H, 3}, {c, H, H, 3}, z, sh, e.rgb.data(),
                   f);
  h5::WriteDataset(g, "obs/occupancy", H5T_NATIVE_INT8, {T, G, G}, {c, G, G}, z, sh,
                   e.occupancy.data(), f);
  const hsize_t cs = std::min<hsize_t>(T, 1024);
  h5::WriteDataset(g, "obs/pose", H5T_NATIVE_DOUBLE, {T, 3}, {cs, 3}, z, sh, e.pose.data(), f);
  h5::WriteDataset(g, "obs/goal", H5T_NATIVE_DOUBLE, {T, 2}, {cs, 2}, z, sh, e.goal.data(), f);
  h5::WriteDataset(g, "actions", H5T_NATIVE_DOUBLE, {T, 2}, {cs, 2}, z, sh, e.actions.data(), f);
  if (!e.person.empty())
    h5::WriteDataset(g, "person", H5T_NATIVE_DOUBLE, {T, 3}, {cs, 3}, z, sh, e.person.data(), f);
  // one float32 (T, dim) dataset per observation channel, its mirror signs as an attribute
  for (const ChannelTrack& ch : e.channels) {
    const std::string name = "obs/" + ch.name;
    const hsize_t D = hsize_t(ch.dim);
    h5::WriteDataset(g, name, H5T_NATIVE_FLOAT, {T, D}, {cs, D}, z, sh, ch.values.data(), f);
    Id ds = Check(H5Dopen2(g, name.c_str(), H5P_DEFAULT), f, "cannot open /" + group + "/" + name);
    h5::WriteFloatsAttr(ds, "mirror", MirrorSigns(ch.mirror, D, name), f);
  }
  // attributes
  h5::WriteInt64Attr(g, "num_samples", e.length(), f);
  h5::WriteStringAttr(g, "gesture", e.gesture, f);
  h5::WriteStringAttr(g, "participant", e.participant, f);
  h5::WriteUint64Attr(g, "seed", e.seed, f);
  h5::WriteDoubleAttr(g, "duration", e.duration_s(), f);
  h5::WriteDoubleAttr(g, "dt", e.dt, f);
  h5::WriteDoubleAttr(g, "gesture_onset", e.gesture_onset_s, f);
  // only a DAgger rollout has it: an expert's demo is written as before
  if (e.label_start > 0) h5::WriteInt64Attr(g, "label_start", e.label_start, f);
  h5::WriteStringAttr(g, "split", e.split, f);
  h5::WriteInt64Attr(g, "episode_index", e.index, f);
  h5::WriteInt64Attr(g, "retries", e.retries, f);
  h5::WriteInt64Attr(g, "judge_passed", e.judge_passed ? 1 : 0, f);
  h5::WriteDoubleAttr(g, "judge_score", e.judge_score, f);
  h5::WriteStringAttr(g, "verdict", e.verdict_json, f);
  h5::WriteStringAttr(g, "scenario", e.scenario_json, f);
}

void DatasetWriter::CopyDemosFrom(const std::string& file) {
  Require(!finished_, "{}: CopyDemosFrom after Finish", path_);
  // validate the source first, so a bad part names its file
  std::vector<DemoInfo> demos = ListDemos({file});
  std::sort(demos.begin(), demos.end(),
            [](const DemoInfo& a, const DemoInfo& b) { return a.index < b.index; });
  std::lock_guard lock(h5::H5Mutex());
  Id src = Check(H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), file, "cannot open");
  Id src_data = Check(H5Gopen2(src, "data", H5P_DEFAULT), file, "cannot open /data");
  Id dst_data = Check(H5Gopen2(file_, "data", H5P_DEFAULT), path_, "cannot open /data");
  for (const DemoInfo& d : demos) {
    Register(d.name, d.split, d.length, d.image_size, d.grid_size);
    Check(H5Ocopy(src_data, d.name.c_str(), dst_data, d.name.c_str(), H5P_DEFAULT, H5P_DEFAULT),
          path_, "cannot copy " + d.name + " from " + file);
  }
}

void DatasetWriter::Finish(const std::string& config_json) {
  Require(!finished_, "{}: Finish called twice", path_);
  {
    std::lock_guard lock(h5::H5Mutex());
    const std::string& f = path_;
    // the 90/10 split as robomimic masks
    h5::WriteStringList(file_, "mask/train", train_, f);
    h5::WriteStringList(file_, "mask/valid", valid_, f);
    Id data = Check(H5Gopen2(file_, "data", H5P_DEFAULT), f, "cannot open /data");
    h5::WriteInt64Attr(data, "total", total_, f);
    h5::WriteInt64Attr(data, "num_demos", int64_t(names_.size()), f);
    h5::WriteStringAttr(data, "config", config_json, f);
    nlohmann::ordered_json env;
    env["env_name"] = "gesture2path";
    env["type"] = 0;
    env["env_kwargs"] = nlohmann::ordered_json::object();
    h5::WriteStringAttr(data, "env_args", env.dump(), f);
    h5::WriteInt64Attr(data, "format_version", kFormatVersion, f);
    h5::WriteInt64Attr(data, "image_size", image_size_, f);
    h5::WriteInt64Attr(data, "grid_size", grid_size_, f);
    data.Reset();
    // a failed close (the last writes of a full disk) is not retried: the id is gone either way
    const herr_t closed = H5Fclose(std::exchange(file_, H5I_INVALID_HID));
    Check(closed, f, "cannot write the dataset file");
  }
  std::error_code ec;
  std::filesystem::rename(tmp_path_, path_, ec);
  Require(!ec, "cannot rename {} to {}: {}", tmp_path_, path_, ec.message());
  finished_ = true;
}

void WriteDataset(const std::string& path, const std::vector<Episode>& episodes,
                  const std::string& config_json, WriterOptions options) {
  DatasetWriter w(path, options);
  for (const Episode& e : episodes) w.Add(e);
  w.Finish(config_json);
}

MergeSummary MergeDatasets(const std::vector<std::string>& inputs, const std::string& out) {
  Require(!inputs.empty(), "data merge: no input files");
  for (const auto& in : inputs)
    Require(std::filesystem::absolute(in) != std::filesystem::absolute(out),
            "data merge: --out '{}' is also an input", out);
  // the shards of one collection share its resolved config; anything else is not one dataset
  const std::string config = ReadConfigJson(inputs.front());
  for (size_t i = 1; i < inputs.size(); ++i)
    Require(ReadConfigJson(inputs[i]) == config,
            "data merge: '{}' was collected with another config than '{}' (the /data attribute "
            "'config' differs); only shards of one collection merge",
            inputs[i], inputs.front());
  // in a child process: libhdf5's H5Ocopy segfaults when the disk fills up during the copy
  WriteInChildProcess(out, [&] {
    DatasetWriter w(out);
    for (const auto& in : inputs) w.CopyDemosFrom(in);  // throws on a demo name seen twice
    w.Finish(config);
  });
  MergeSummary summary;
  for (const DemoInfo& d : ListDemos({out})) ++summary.demos, summary.samples += d.length;
  return summary;
}

}  // namespace g2p::data
