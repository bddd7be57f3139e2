#include "h5util.h"

#include <algorithm>
#include <cstring>

#include "g2p/core/error.h"

namespace g2p::data::h5 {

std::recursive_mutex& H5Mutex() {
  static std::recursive_mutex mutex;
  return mutex;
}

void Quiet() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

namespace {
// No library shutdown at exit: after a write failed for lack of space, libhdf5 1.10 keeps the
// dataset whose close failed and segfaulted closing it again at exit (every file of this project
// is closed explicitly; H5dont_atexit must run before the library initializes: at load time)
[[maybe_unused]] const herr_t kNoShutdownAtExit = H5dont_atexit();
}  // namespace

std::string LastError() {
  // the innermost message, and the operating system's reason when an entry carries one (the
  // sec2 driver's "file write failed: ..., errno = 28, error message = 'No space left on
  // device', ...")
  struct Found {
    std::string innermost, system;
  } found;
  auto walk = [](unsigned n, const H5E_error2_t* err, void* data) -> herr_t {
    auto* out = static_cast<Found*>(data);
    if (!err->desc) return 0;
    const std::string desc = err->desc;
    // walking upward, entry 0 is where HDF5 detected the error
    if (n == 0) out->innermost = desc;
    const std::string key = "error message = '";
    const size_t at = desc.find(key);
    if (out->system.empty() && at != std::string::npos) {
      const size_t end = desc.find('\'', at + key.size());
      const size_t from = at + key.size();
      out->system = desc.substr(from, end == std::string::npos ? end : end - from);
    }
    return 0;
  };
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, walk, &found);
  H5Eclear2(H5E_DEFAULT);
  return found.system.empty() ? found.innermost : found.system;
}

void Throw(const std::string& file, const std::string& what) {
  const std::string detail = LastError();
  if (detail.empty()) Fail("{}: {}", file, what);
  Fail("{}: {} ({})", file, what, detail);
}

Id Check(hid_t id, const std::string& file, const std::string& what) {
  if (id < 0) Throw(file, what);
  return Id(id);
}

void Check(herr_t status, const std::string& file, const std::string& what) {
  if (status < 0) Throw(file, what);
}

bool Exists(hid_t loc, const std::string& path) {
  // check each component, since H5Lexists fails when a parent is missing
  size_t pos = 0;
  while (true) {
    const size_t next = path.find('/', pos);
    const std::string prefix = path.substr(0, next);
    if (!prefix.empty() && H5Lexists(loc, prefix.c_str(), H5P_DEFAULT) <= 0) {
      H5Eclear2(H5E_DEFAULT);
      return false;
    }
    if (next == std::string::npos) return true;
    pos = next + 1;
  }
}

Id NoTimesPlist(hid_t cls) {
  Id plist(H5Pcreate(cls));
  H5Pset_obj_track_times(plist, false);
  return plist;
}

namespace {

void WriteScalarAttr(hid_t obj, const std::string& name, hid_t type, const void* value,
                     const std::string& file) {
  Id space = Check(H5Screate(H5S_SCALAR), file, "H5Screate");
  Id attr = Check(H5Acreate2(obj, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT), file,
                  "cannot create attribute '" + name + "'");
  Check(H5Awrite(attr, type, value), file, "cannot write attribute '" + name + "'");
}

Id VarString() {
  Id type(H5Tcopy(H5T_C_S1));
  H5Tset_size(type, H5T_VARIABLE);
  H5Tset_cset(type, H5T_CSET_UTF8);
  return type;
}

}  // namespace

void WriteStringAttr(hid_t obj, const std::string& name, const std::string& value,
                     const std::string& file) {
  Id type = VarString();
  const char* p = value.c_str();
  WriteScalarAttr(obj, name, type, &p, file);
}

void WriteInt64Attr(hid_t obj, const std::string& name, int64_t value, const std::string& file) {
  WriteScalarAttr(obj, name, H5T_NATIVE_INT64, &value, file);
}

void WriteUint64Attr(hid_t obj, const std::string& name, uint64_t value, const std::string& file) {
  WriteScalarAttr(obj, name, H5T_NATIVE_UINT64, &value, file);
}

void WriteDoubleAttr(hid_t obj, const std::string& name, double value, const std::string& file) {
  WriteScalarAttr(obj, name, H5T_NATIVE_DOUBLE, &value, file);
}

void WriteFloatsAttr(hid_t obj, const std::string& name, const std::vector<float>& values,
                     const std::string& file) {
  const hsize_t n = values.size();
  Id space = Check(H5Screate_simple(1, &n, nullptr), file, "H5Screate_simple");
  Id attr = Check(H5Acreate2(obj, name.c_str(), H5T_IEEE_F32LE, space, H5P_DEFAULT, H5P_DEFAULT),
                  file, "cannot create attribute '" + name + "'");
  Check(H5Awrite(attr, H5T_NATIVE_FLOAT, values.data()), file,
        "cannot write attribute '" + name + "'");
}

void WriteDataset(hid_t loc, const std::string& name, hid_t type, const std::vector<hsize_t>& dims,
                  const std::vector<hsize_t>& chunk, int deflate_level, bool shuffle,
                  const void* data, const std::string& file) {
  Id space = Check(H5Screate_simple(int(dims.size()), dims.data(), nullptr), file,
                   "cannot make the dataspace of '" + name + "'");
  Id dcpl = NoTimesPlist(H5P_DATASET_CREATE);
  Check(H5Pset_chunk(dcpl, int(chunk.size()), chunk.data()), file, "H5Pset_chunk " + name);
  if (shuffle) Check(H5Pset_shuffle(dcpl), file, "H5Pset_shuffle " + name);
  if (deflate_level > 0)
    Check(H5Pset_deflate(dcpl, unsigned(deflate_level)), file, "H5Pset_deflate " + name);
  Id lcpl(H5Pcreate(H5P_LINK_CREATE));
  H5Pset_create_intermediate_group(lcpl, 1);
  Id ds = Check(H5Dcreate2(loc, name.c_str(), type, space, lcpl, dcpl, H5P_DEFAULT), file,
                "cannot create dataset '" + name + "'");
  Check(H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), file,
        "cannot write dataset '" + name + "'");
}

void WriteStringList(hid_t loc, const std::string& name, const std::vector<std::string>& items,
                     const std::string& file) {
  size_t width = 1;
  for (const auto& s : items) width = std::max(width, s.size());
  std::vector<char> buf(items.size() * width, '\0');
  for (size_t i = 0; i < items.size(); ++i)
    std::memcpy(&buf[i * width], items[i].data(), items[i].size());
  Id type(H5Tcopy(H5T_C_S1));
  H5Tset_size(type, width);
  H5Tset_strpad(type, H5T_STR_NULLPAD);
  const hsize_t n = items.size();
  Id space = Check(H5Screate_simple(1, &n, nullptr), file, "H5Screate_simple " + name);
  Id dcpl = NoTimesPlist(H5P_DATASET_CREATE);
  Id lcpl(H5Pcreate(H5P_LINK_CREATE));
  H5Pset_create_intermediate_group(lcpl, 1);
  Id ds = Check(H5Dcreate2(loc, name.c_str(), type, space, lcpl, dcpl, H5P_DEFAULT), file,
                "cannot create dataset '" + name + "'");
  if (n > 0)
    Check(H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()), file,
          "cannot write dataset '" + name + "'");
}

bool HasAttr(hid_t obj, const std::string& name) {
  const htri_t r = H5Aexists(obj, name.c_str());
  if (r < 0) H5Eclear2(H5E_DEFAULT);
  return r > 0;
}

namespace {

Id OpenAttr(hid_t obj, const std::string& name, const std::string& file, const std::string& where) {
  if (!HasAttr(obj, name)) Fail("{}: {}: missing attribute '{}'", file, where, name);
  return Check(H5Aopen(obj, name.c_str(), H5P_DEFAULT), file,
               where + ": cannot open attribute '" + name + "'");
}

// an attribute holding exactly one value (HDF5 would write an array attribute's every element
// into the one-value buffer)
Id OpenScalarAttr(hid_t obj, const std::string& name, const std::string& file,
                  const std::string& where) {
  Id attr = OpenAttr(obj, name, file, where);
  Id space = Check(H5Aget_space(attr), file, where + ": attribute '" + name + "'");
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  if (n != 1) Fail("{}: {}: attribute '{}' has {} values, expected one", file, where, name, n);
  return attr;
}

// reads a string from a fixed- or variable-length string attribute or dataset
template <class ReadFn>
std::vector<std::string> ReadStrings(hid_t type, size_t n, ReadFn&& read, const std::string& file,
                                     const std::string& what) {
  std::vector<std::string> out(n);
  if (H5Tget_class(type) != H5T_STRING) Fail("{}: {}: expected strings", file, what);
  if (H5Tis_variable_str(type) > 0) {
    Id mem = VarString();
    std::vector<char*> ptrs(n, nullptr);
    if (n > 0) Check(read(mem.get(), ptrs.data()), file, "cannot read " + what);
    for (size_t i = 0; i < n; ++i) out[i] = ptrs[i] ? ptrs[i] : "";
    for (char* p : ptrs) H5free_memory(p);
  } else {
    const size_t width = H5Tget_size(type);
    Id mem(H5Tcopy(H5T_C_S1));
    H5Tset_size(mem, width);
    H5Tset_strpad(mem, H5T_STR_NULLPAD);
    std::vector<char> buf(n * width + 1, '\0');
    if (n > 0) Check(read(mem.get(), buf.data()), file, "cannot read " + what);
    for (size_t i = 0; i < n; ++i) {
      std::string s(&buf[i * width], width);
      s.erase(std::find(s.begin(), s.end(), '\0'), s.end());
      out[i] = s;
    }
  }
  return out;
}

}  // namespace

std::string ReadStringAttr(hid_t obj, const std::string& name, const std::string& file,
                           const std::string& where) {
  Id attr = OpenScalarAttr(obj, name, file, where);
  Id type = Check(H5Aget_type(attr), file, "H5Aget_type " + name);
  auto read = [&](hid_t mem, void* buf) { return H5Aread(attr, mem, buf); };
  return ReadStrings(type, 1, read, file, where + ": attribute '" + name + "'")[0];
}

int64_t ReadInt64Attr(hid_t obj, const std::string& name, const std::string& file,
                      const std::string& where) {
  Id attr = OpenScalarAttr(obj, name, file, where);
  int64_t v = 0;
  Check(H5Aread(attr, H5T_NATIVE_INT64, &v), file,
        where + ": attribute '" + name + "' is not an integer");
  return v;
}

uint64_t ReadUint64Attr(hid_t obj, const std::string& name, const std::string& file,
                        const std::string& where) {
  Id attr = OpenScalarAttr(obj, name, file, where);
  uint64_t v = 0;
  Check(H5Aread(attr, H5T_NATIVE_UINT64, &v), file,
        where + ": attribute '" + name + "' is not an unsigned integer");
  return v;
}

double ReadDoubleAttr(hid_t obj, const std::string& name, const std::string& file,
                      const std::string& where) {
  Id attr = OpenScalarAttr(obj, name, file, where);
  double v = 0;
  Check(H5Aread(attr, H5T_NATIVE_DOUBLE, &v), file,
        where + ": attribute '" + name + "' is not a number");
  return v;
}

std::vector<float> ReadFloatsAttr(hid_t obj, const std::string& name, size_t count,
                                  const std::string& file, const std::string& where) {
  Id attr = OpenAttr(obj, name, file, where);
  Id space = Check(H5Aget_space(attr), file, where + ": attribute '" + name + "'");
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  if (n != hssize_t(count))
    Fail("{}: {}: attribute '{}' has {} values, expected {}", file, where, name, n, count);
  std::vector<float> v(count);
  Check(H5Aread(attr, H5T_NATIVE_FLOAT, v.data()), file,
        where + ": attribute '" + name + "' is not numeric");
  return v;
}

std::vector<std::string> ReadStringList(hid_t loc, const std::string& name,
                                        const std::string& file) {
  if (!Exists(loc, name)) Fail("{}: missing dataset '{}'", file, name);
  Id ds = Check(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), file, "cannot open '" + name + "'");
  Id type = Check(H5Dget_type(ds), file, "H5Dget_type " + name);
  const auto dims = Dims(ds);
  if (dims.size() != 1) Fail("{}: '{}' must be a 1-D list of strings", file, name);
  auto read = [&](hid_t mem, void* buf) {
    return H5Dread(ds, mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf);
  };
  return ReadStrings(type, dims[0], read, file, "'" + name + "'");
}

std::vector<hsize_t> Dims(hid_t ds) {
  Id space(H5Dget_space(ds));
  const int rank = H5Sget_simple_extent_ndims(space);
  std::vector<hsize_t> dims(std::max(rank, 0));
  if (rank > 0) H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  return dims;
}

std::vector<std::string> Children(hid_t g, const std::string& file, const std::string& where) {
  std::vector<std::string> names;
  auto cb = [](hid_t, const char* name, const H5L_info_t*, void* data) -> herr_t {
    static_cast<std::vector<std::string>*>(data)->push_back(name);
    return 0;
  };
  Check(H5Literate(g, H5_INDEX_NAME, H5_ITER_INC, nullptr, cb, &names), file,
        "cannot list '" + where + "'");
  return names;
}

}  // namespace g2p::data::h5
