// libFuzzer target: the HDF5 dataset reader (ListDemos, ReadEpisode, the training windows) on
// mutated datasets. Mutation is structure-aware: a valid two-demo file (the project's own writer,
// with observation channels) is copied and the input is read as a list of edits made through the
// HDF5 API: delete, or replace with another type, rank, shape or value (NaN, inf, huge, empty,
// strings), any dataset or attribute the reader looks at. Byte-level corruption of the container
// itself is libhdf5's parser, not ours; the tests cover truncated and garbage files.

#include <fuzzer/FuzzedDataProvider.h>
#include <hdf5.h>

#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "data_test_support.h"
#include "fuzz_util.h"
#include "g2p/data/dataset.h"
#include "h5util.h"

namespace {

using namespace g2p;

const char* const kObjects[] = {"data/demo_0/obs/pose", "data/demo_0/obs/rgb",
                                "data/demo_0/obs/occupancy", "data/demo_0/obs/goal",
                                "data/demo_0/actions", "data/demo_0/person", "data/demo_0/obs/speed",
                                "data/demo_0/obs/bump", "data/demo_1/obs/rgb", "data/demo_1/actions",
                                "mask/train", "mask/valid", "data/demo_0/obs", "data/demo_1"};
const char* const kAttrOwners[] = {"data/demo_0", "data/demo_1", "data", "data/demo_0/obs/speed"};
const char* const kAttrs[] = {"num_samples", "gesture", "participant", "seed", "duration", "dt",
                              "gesture_onset", "split", "episode_index", "retries",
                              "judge_passed", "judge_score", "verdict", "scenario", "mirror",
                              "total", "num_demos", "config", "env_args", "format_version",
                              "image_size", "grid_size"};

const std::string& BaseFile() {
  static const std::string path = [] {
    const std::string p = fuzz::ScratchDir() + "/base.h5";
    data::WriteDataset(p, {data::WithChannels(data::MakeEpisode(0, 12, "left", "train")),
                           data::WithChannels(data::MakeEpisode(1, 9, "circle", "valid"))});
    return p;
  }();
  return path;
}

double Number(FuzzedDataProvider& in) {
  switch (in.ConsumeIntegralInRange(0, 5)) {
    case 0: return std::numeric_limits<double>::quiet_NaN();
    case 1: return std::numeric_limits<double>::infinity();
    case 2: return -1e300;
    case 3: return double(in.ConsumeIntegral<int64_t>());
    default: return in.ConsumeFloatingPointInRange(-1e3, 1e3);
  }
}

hid_t NumericType(int which) {
  const hid_t types[] = {H5T_NATIVE_FLOAT, H5T_NATIVE_DOUBLE, H5T_NATIVE_UINT8, H5T_NATIVE_INT8,
                         H5T_NATIVE_INT32, H5T_NATIVE_INT64};
  return types[which];
}

// replaces dataset `path` with one of a fuzzed type and shape, or a string list
void ReplaceDataset(hid_t file, const std::string& path, FuzzedDataProvider& in) {
  H5Ldelete(file, path.c_str(), H5P_DEFAULT);
  if (in.ConsumeBool()) {
    data::h5::WriteStringList(file, path, {in.ConsumeRandomLengthString(32)}, "fuzz");
    return;
  }
  std::vector<hsize_t> dims(size_t(in.ConsumeIntegralInRange(0, 4)));
  size_t n = 1;
  for (auto& d : dims) n *= (d = in.ConsumeIntegralInRange<hsize_t>(0, 14));
  std::vector<double> values(n);
  for (auto& v : values) v = Number(in);
  const hid_t type = NumericType(in.ConsumeIntegralInRange(0, 5));
  data::h5::Id space(H5Screate_simple(int(dims.size()), dims.data(), nullptr));
  data::h5::Id ds(H5Dcreate2(file, path.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT,
                             H5P_DEFAULT));
  if (ds.valid() && n > 0) H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data());
}

// replaces attribute `name` of `owner` with a fuzzed string, number or float list
void ReplaceAttr(hid_t file, const std::string& owner, const std::string& name,
                 FuzzedDataProvider& in) {
  data::h5::Id obj(H5Oopen(file, owner.c_str(), H5P_DEFAULT));
  if (!obj.valid()) return;
  if (H5Aexists(obj, name.c_str()) > 0) H5Adelete(obj, name.c_str());
  switch (in.ConsumeIntegralInRange(0, 4)) {
    case 0: return;  // deleted
    case 1: data::h5::WriteStringAttr(obj, name, in.ConsumeRandomLengthString(64), "fuzz"); return;
    case 2: data::h5::WriteInt64Attr(obj, name, in.ConsumeIntegral<int64_t>(), "fuzz"); return;
    case 3: data::h5::WriteDoubleAttr(obj, name, Number(in), "fuzz"); return;
    default: {
      std::vector<float> v(size_t(in.ConsumeIntegralInRange(0, 5)));
      for (auto& x : v) x = float(Number(in));
      data::h5::WriteFloatsAttr(obj, name, v, "fuzz");
    }
  }
}

void Mutate(const std::string& path, FuzzedDataProvider& in) {
  data::h5::Quiet();
  data::h5::Id file(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT));
  for (int edits = in.ConsumeIntegralInRange(1, 4); edits > 0 && in.remaining_bytes(); --edits) {
    if (in.ConsumeBool()) {
      const std::string object = in.PickValueInArray(kObjects);
      if (in.ConsumeBool())
        H5Ldelete(file, object.c_str(), H5P_DEFAULT);
      else
        ReplaceDataset(file, object, in);
    } else {
      const std::string owner = in.PickValueInArray(kAttrOwners);
      ReplaceAttr(file, owner, in.PickValueInArray(kAttrs), in);
    }
  }
}

// what `train` and `data inspect` do with a dataset
void ReadLikeTheTool(const std::string& path, FuzzedDataProvider& in) {
  for (const auto& demo : data::ListDemos({path})) data::ReadEpisode(path, demo.name, true);
  data::WindowOptions options;
  options.split = in.PickValueInArray({"train", "valid", "all"});
  options.k = in.ConsumeIntegralInRange(1, 20);
  options.l = in.ConsumeIntegralInRange(1, 20);
  if (in.ConsumeBool()) options.inputs = {in.PickValueInArray({"speed", "bump", "pose"})};
  const auto windows = data::OpenWindows({path}, options);
  data::Window w;
  for (int64_t i = 0; i < windows->size(); i += 1 + windows->size() / 4) windows->Get(i, &w);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  FuzzedDataProvider in(data, size);
  const std::string path = fuzz::ScratchDir() + "/mutated.h5";
  std::filesystem::copy_file(BaseFile(), path, std::filesystem::copy_options::overwrite_existing);
  fuzz::ExpectOnlyProjectErrors([&] { Mutate(path, in); });  // an edit HDF5 refuses is skipped
  fuzz::ExpectOnlyProjectErrors([&] { ReadLikeTheTool(path, in); });
  return 0;
}
