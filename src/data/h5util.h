#pragma once
// Small RAII and error helpers over the HDF5 C API (private to the data module).
//
// Every HDF5 call here runs with the library's automatic error printing off; a failed call throws
// g2p::Error naming the file and the object, with HDF5's innermost message appended.
// The serial HDF5 library is not thread-safe: callers hold H5Mutex() around HDF5 calls.

#include <hdf5.h>

#include <cstdint>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

namespace g2p::data::h5 {

/// The one lock for every HDF5 call in the process.
std::recursive_mutex& H5Mutex();

/// Turns off HDF5's automatic error printing (idempotent).
void Quiet();

/// HDF5's innermost error message of the current error stack ("" when empty); clears the stack.
std::string LastError();

/// Throws g2p::Error "<file>: <what>: <hdf5 message>".
[[noreturn]] void Throw(const std::string& file, const std::string& what);

/// An owned hid_t, released with H5Idec_ref.
class Id {
 public:
  Id() = default;
  explicit Id(hid_t id) : id_(id) {}
  Id(const Id&) = delete;
  Id& operator=(const Id&) = delete;
  Id(Id&& o) noexcept : id_(std::exchange(o.id_, H5I_INVALID_HID)) {}
  Id& operator=(Id&& o) noexcept {
    if (this != &o) {
      Reset();
      id_ = std::exchange(o.id_, H5I_INVALID_HID);
    }
    return *this;
  }
  ~Id() { Reset(); }
  void Reset() {
    if (id_ >= 0) H5Idec_ref(id_);
    id_ = H5I_INVALID_HID;
  }
  hid_t get() const { return id_; }
  /// Gives up ownership.
  hid_t release() { return std::exchange(id_, H5I_INVALID_HID); }
  bool valid() const { return id_ >= 0; }
  operator hid_t() const { return id_; }

 private:
  hid_t id_ = H5I_INVALID_HID;
};

/// Checks an id returned by HDF5; throws naming file and what on failure.
Id Check(hid_t id, const std::string& file, const std::string& what);
/// Checks a status (herr_t) returned by HDF5.
void Check(herr_t status, const std::string& file, const std::string& what);

bool Exists(hid_t loc, const std::string& path);

// writing
/// Object creation properties without modification times, so files are byte-identical.
Id NoTimesPlist(hid_t cls);
void WriteStringAttr(hid_t obj, const std::string& name, const std::string& value,
                     const std::string& file);
void WriteInt64Attr(hid_t obj, const std::string& name, int64_t value, const std::string& file);
void WriteUint64Attr(hid_t obj, const std::string& name, uint64_t value, const std::string& file);
void WriteDoubleAttr(hid_t obj, const std::string& name, double value, const std::string& file);
/// A 1-D float32 attribute of `values.size()` elements.
void WriteFloatsAttr(hid_t obj, const std::string& name, const std::vector<float>& values,
                     const std::string& file);
/// A chunked, shuffled, deflated dataset of `dims` with element type `type` from `data`.
void WriteDataset(hid_t loc, const std::string& name, hid_t type, const std::vector<hsize_t>& dims,
                  const std::vector<hsize_t>& chunk, int deflate_level, bool shuffle,
                  const void* data, const std::string& file);
/// A 1-D dataset of fixed-length, null-padded ASCII strings (numpy 'S'), as robomimic masks.
void WriteStringList(hid_t loc, const std::string& name, const std::vector<std::string>& items,
                     const std::string& file);

// reading
bool HasAttr(hid_t obj, const std::string& name);
std::string ReadStringAttr(hid_t obj, const std::string& name, const std::string& file,
                           const std::string& where);
int64_t ReadInt64Attr(hid_t obj, const std::string& name, const std::string& file,
                      const std::string& where);
uint64_t ReadUint64Attr(hid_t obj, const std::string& name, const std::string& file,
                        const std::string& where);
double ReadDoubleAttr(hid_t obj, const std::string& name, const std::string& file,
                      const std::string& where);
/// A 1-D numeric attribute as floats; throws naming where and name unless it has `count` values.
std::vector<float> ReadFloatsAttr(hid_t obj, const std::string& name, size_t count,
                                  const std::string& file, const std::string& where);
std::vector<std::string> ReadStringList(hid_t loc, const std::string& name,
                                        const std::string& file);
/// The dims of dataset `ds`.
std::vector<hsize_t> Dims(hid_t ds);
/// Names of the links in group `g`, in name order.
std::vector<std::string> Children(hid_t g, const std::string& file, const std::string& where);

}  // namespace g2p::data::h5
