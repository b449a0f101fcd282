#include "io/h5md.h"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <hdf5.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <limits>
#include <new>
#include <numeric>
#include <tuple>
#include <utility>

#include "io/journaled_file.h"
#include "io/scene.h"
#include "flocsim_version.h"

namespace flocsim {

namespace {

constexpr const char* kCreatorVersion = FLOCSIM_VERSION;  // flocsim_version.h

// Group paths of the time series with fixed names (DESIGN §6).
constexpr const char* kPosition = "/particles/segments/position";
constexpr const char* kOrientation = "/particles/segments/orientation";
constexpr const char* kFlocId = "/particles/fibers/floc_id";
constexpr const char* kFiberPosition = "/particles/fibers/position";
constexpr const char* kBoxEdges = "/particles/segments/box/edges";
constexpr const char* kLeesEdwardsOffset = "/observables/lees_edwards_offset";
constexpr const char* kContactsPerFiber = "/observables/contacts_per_fiber";
constexpr const char* kStress = "/observables/stress";
constexpr const char* kObservables = "/observables";
constexpr const char* kCheckpoint = "/checkpoint";

// ---------------------------------------------------------------------------------------------
// HDF5 plumbing: errors become TrajectoryError, ids are owned by Handle.

herr_t collect_error(unsigned depth, const H5E_error2_t* e, void* data) {
  auto* text = static_cast<std::string*>(data);
  if (depth < 3 && e->desc && *e->desc) {
    if (!text->empty()) *text += "; ";
    *text += e->desc;
  }
  return 0;
}

// The innermost messages of HDF5's error stack (its own printing is switched off).
std::string hdf5_errors() {
  std::string text;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, collect_error, &text);
  H5Eclear2(H5E_DEFAULT);
  return text.empty() ? "HDF5 error" : text;
}

void quiet_hdf5() {
  static const bool silenced = [] { return H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr) >= 0; }();
  (void)silenced;
}

[[noreturn]] void fail(const std::string& what) {
  throw TrajectoryError(what + " (" + hdf5_errors() + ")");
}

template <class T>
T check(T status, const std::string& what) {
  if (status < 0) fail(what);
  return status;
}

class Handle {
 public:
  Handle() = default;
  explicit Handle(hid_t id) : id_(id) {}
  Handle(Handle&& other) noexcept : id_(std::exchange(other.id_, -1)) {}
  Handle& operator=(Handle&& other) noexcept {
    if (this != &other) {
      reset();
      id_ = std::exchange(other.id_, -1);
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() { reset(); }

  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  hid_t release() { return std::exchange(id_, -1); }
  void reset() {
    if (id_ >= 0) H5Idec_ref(id_);
    id_ = -1;
  }

 private:
  hid_t id_ = -1;
};

Handle own(hid_t id, const std::string& what) {
  return Handle(check(id, what));
}

// Runs `body`, prefixing any error with the file's path.
template <class F>
auto guarded(const std::string& path, F&& body) -> decltype(body()) {
  quiet_hdf5();
  try {
    return body();
  } catch (const TrajectoryFormatError& e) {
    throw TrajectoryFormatError(path + ": " + e.what());
  } catch (const std::exception& e) {
    throw TrajectoryError(path + ": " + e.what());
  }
}

// The same for reading a file: whatever fails there (HDF5 cannot open it, a checksum or a
// shape check fails, an allocation is refused) is a bad input file.
template <class F>
auto guarded_read(const std::string& path, F&& body) -> decltype(body()) {
  quiet_hdf5();
  try {
    return body();
  } catch (const std::bad_alloc&) {
    throw TrajectoryFormatError(path + ": a dataset is larger than memory allows");
  } catch (const std::exception& e) {
    throw TrajectoryFormatError(path + ": " + e.what());
  }
}

[[noreturn]] void bad_file(const std::string& what) {
  throw TrajectoryFormatError(what);
}

bool exists(hid_t loc, const std::string& path) {
  // H5Lexists needs every parent to exist; walk the path.
  std::size_t pos = 0;
  while (pos != std::string::npos) {
    pos = path.find('/', pos + 1);
    const std::string prefix = path.substr(0, pos);
    if (prefix.empty() || prefix == "/") continue;
    if (H5Lexists(loc, prefix.c_str(), H5P_DEFAULT) <= 0) return false;
  }
  return true;
}

Handle create_group(hid_t parent, const std::string& name) {
  return own(H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
             "creating group " + name);
}

Handle open_group(hid_t parent, const std::string& name) {
  return own(H5Gopen2(parent, name.c_str(), H5P_DEFAULT), "opening group " + name);
}

Handle open_or_create_group(hid_t parent, const std::string& name) {
  return exists(parent, name) ? open_group(parent, name) : create_group(parent, name);
}

Handle string_type() {
  Handle t = own(H5Tcopy(H5T_C_S1), "string type");
  check(H5Tset_size(t.get(), H5T_VARIABLE), "string type");
  check(H5Tset_cset(t.get(), H5T_CSET_UTF8), "string type");
  return t;
}

Handle dataspace(const std::vector<hsize_t>& dims) {
  if (dims.empty()) return own(H5Screate(H5S_SCALAR), "scalar dataspace");
  return own(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), "dataspace");
}

std::vector<hsize_t> dims_of(hid_t dataset) {
  Handle space = own(H5Dget_space(dataset), "dataspace");
  const int rank = check(H5Sget_simple_extent_ndims(space.get()), "rank");
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  if (rank > 0) check(H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr), "dims");
  return dims;
}

hsize_t product(const std::vector<hsize_t>& dims, std::size_t from = 0) {
  hsize_t n = 1;
  for (std::size_t i = from; i < dims.size(); ++i) n *= dims[i];
  return n;
}

std::string dims_text(const std::vector<hsize_t>& dims) {
  std::string s = "[";
  for (std::size_t i = 0; i < dims.size(); ++i) s += fmt::format("{}{}", i ? ", " : "", dims[i]);
  return s + "]";
}

// Deflate cannot shrink data by more than about 1032:1 (RFC 1951: 258 bytes per 2-bit code at
// best); a compressed dataset that claims more than this over its stored bytes is damaged.
constexpr double kMaxDeflateRatio = 1100.0;

// The extent of a dataset about to be read, checked against the bytes the file stores for it:
// a flipped byte in a dataspace would otherwise have the reader allocate (and spin over)
// whatever the damaged extent claims.
std::vector<hsize_t> stored_dims(hid_t dataset, const std::string& name) {
  const std::vector<hsize_t> dims = dims_of(dataset);
  Handle type = own(H5Dget_type(dataset), name);
  double bytes = static_cast<double>(H5Tget_size(type.get()));
  for (const hsize_t n : dims) bytes *= static_cast<double>(n);
  if (bytes == 0.0) return dims;
  Handle dcpl = own(H5Dget_create_plist(dataset), name);
  unsigned flags = 0;
  std::size_t n_values = 0;
  unsigned config = 0;
  const bool deflated = H5Pget_filter_by_id2(dcpl.get(), H5Z_FILTER_DEFLATE, &flags, &n_values,
                                             nullptr, 0, nullptr, &config) >= 0;
  H5Eclear2(H5E_DEFAULT);
  const auto stored = static_cast<double>(H5Dget_storage_size(dataset));
  if (bytes > stored * (deflated ? kMaxDeflateRatio : 1.0) ||
      bytes > static_cast<double>(std::numeric_limits<std::ptrdiff_t>::max() / 2)) {
    bad_file(fmt::format("{}: extent {} needs {:.4g} bytes, the file stores {:.4g} for it "
                         "(damaged dataspace)",
                         name, dims_text(dims), bytes, stored));
  }
  return dims;
}

// Throws unless `dataset` has exactly `expected` as its extent.
void expect_dims(hid_t dataset, const std::vector<hsize_t>& expected, const std::string& name,
                 const std::string& why) {
  const std::vector<hsize_t> dims = stored_dims(dataset, name);
  if (dims != expected) {
    bad_file(fmt::format("{} has shape {}; {} needs {}", name, dims_text(dims), why,
                         dims_text(expected)));
  }
}

// ---------------------------------------------------------------------------------------------
// Attributes.

void remove_attribute(hid_t obj, const std::string& name) {
  if (check(H5Aexists(obj, name.c_str()), "attribute " + name) > 0) {
    check(H5Adelete(obj, name.c_str()), "deleting attribute " + name);
  }
}

void write_attribute(hid_t obj, const std::string& name, const AttributeValue& value) {
  remove_attribute(obj, name);
  Handle space = dataspace({});
  const std::string what = "writing attribute " + name;
  if (const auto* i = std::get_if<std::int64_t>(&value)) {
    Handle a = own(
        H5Acreate2(obj, name.c_str(), H5T_STD_I64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT), what);
    check(H5Awrite(a.get(), H5T_NATIVE_INT64, i), what);
  } else if (const auto* d = std::get_if<double>(&value)) {
    Handle a = own(
        H5Acreate2(obj, name.c_str(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT), what);
    check(H5Awrite(a.get(), H5T_NATIVE_DOUBLE, d), what);
  } else {
    Handle type = string_type();
    Handle a =
        own(H5Acreate2(obj, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), what);
    const char* text = std::get<std::string>(value).c_str();
    check(H5Awrite(a.get(), type.get(), &text), what);
  }
}

void write_int32_array_attribute(hid_t obj, const std::string& name,
                                 const std::vector<std::int32_t>& values) {
  remove_attribute(obj, name);
  Handle space = dataspace({values.size()});
  Handle a =
      own(H5Acreate2(obj, name.c_str(), H5T_STD_I32LE, space.get(), H5P_DEFAULT, H5P_DEFAULT),
          "writing attribute " + name);
  check(H5Awrite(a.get(), H5T_NATIVE_INT32, values.data()), "writing attribute " + name);
}

void write_string_array_attribute(hid_t obj, const std::string& name,
                                  const std::vector<std::string>& values) {
  remove_attribute(obj, name);
  Handle type = string_type();
  Handle space = dataspace({values.size()});
  std::vector<const char*> pointers;
  for (const auto& v : values) pointers.push_back(v.c_str());
  Handle a = own(H5Acreate2(obj, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                 "writing attribute " + name);
  check(H5Awrite(a.get(), type.get(), pointers.data()), "writing attribute " + name);
}

// A scalar attribute as int64, double or string; nullopt for other kinds (arrays, compounds).
std::optional<AttributeValue> read_attribute(hid_t attr, const std::string& name) {
  const std::string what = "reading attribute " + name;
  Handle type = own(H5Aget_type(attr), what);
  Handle space = own(H5Aget_space(attr), what);
  if (check(H5Sget_simple_extent_npoints(space.get()), what) != 1) return std::nullopt;
  switch (H5Tget_class(type.get())) {
    case H5T_INTEGER: {
      std::int64_t v = 0;
      check(H5Aread(attr, H5T_NATIVE_INT64, &v), what);
      return v;
    }
    case H5T_FLOAT: {
      double v = 0.0;
      check(H5Aread(attr, H5T_NATIVE_DOUBLE, &v), what);
      return v;
    }
    case H5T_STRING: {
      if (check(H5Tis_variable_str(type.get()), what) > 0) {
        Handle memory = string_type();
        char* text = nullptr;
        check(H5Aread(attr, memory.get(), &text), what);
        std::string s = text ? text : "";
        H5free_memory(text);
        return s;
      }
      const std::size_t size = H5Tget_size(type.get());
      if (size == 0 || size > (std::size_t{1} << 26))
        bad_file(fmt::format("{}: a string of {} bytes", what, size));
      Handle memory = own(H5Tcopy(H5T_C_S1), what);
      check(H5Tset_size(memory.get(), size + 1), what);  // room for the terminator
      check(H5Tset_cset(memory.get(), H5Tget_cset(type.get())), what);
      std::string s(size + 1, '\0');
      check(H5Aread(attr, memory.get(), s.data()), what);
      s.resize(std::strlen(s.c_str()));
      return s;
    }
    default:
      return std::nullopt;
  }
}

AttributeValue read_attribute(hid_t obj, const std::string& name, const std::string& where) {
  if (check(H5Aexists(obj, name.c_str()), "attribute " + name) <= 0) {
    throw TrajectoryError(fmt::format("{} has no attribute {}", where, name));
  }
  Handle a = own(H5Aopen(obj, name.c_str(), H5P_DEFAULT), "opening attribute " + name);
  auto v = read_attribute(a.get(), name);
  if (!v) throw TrajectoryError(fmt::format("{}: attribute {} is not a scalar", where, name));
  return *v;
}

std::int64_t read_integer_attribute(hid_t obj, const std::string& name, const std::string& where) {
  const AttributeValue v = read_attribute(obj, name, where);
  if (const auto* i = std::get_if<std::int64_t>(&v)) return *i;
  throw TrajectoryError(fmt::format("{}: attribute {} is not an integer", where, name));
}

double read_double_attribute(hid_t obj, const std::string& name, const std::string& where) {
  const AttributeValue v = read_attribute(obj, name, where);
  if (const auto* d = std::get_if<double>(&v)) return *d;
  throw TrajectoryError(fmt::format("{}: attribute {} is not a float", where, name));
}

std::map<std::string, AttributeValue> read_attributes(hid_t obj) {
  std::map<std::string, AttributeValue> out;
  const auto visit = [](hid_t loc, const char* name, const H5A_info_t*, void* data) -> herr_t {
    auto* map = static_cast<std::map<std::string, AttributeValue>*>(data);
    const hid_t a = H5Aopen(loc, name, H5P_DEFAULT);
    if (a < 0) return -1;
    try {
      if (auto v = read_attribute(a, name)) map->emplace(name, std::move(*v));
    } catch (const TrajectoryError&) {
      H5Aclose(a);
      return -1;
    }
    H5Aclose(a);
    return 0;
  };
  hsize_t index = 0;
  check(H5Aiterate2(obj, H5_INDEX_NAME, H5_ITER_INC, &index, visit, &out), "reading attributes");
  return out;
}

std::vector<std::string> link_names(hid_t group) {
  std::vector<std::string> names;
  const auto visit = [](hid_t, const char* name, const H5L_info_t*, void* data) -> herr_t {
    static_cast<std::vector<std::string>*>(data)->emplace_back(name);
    return 0;
  };
  hsize_t index = 0;
  check(H5Literate(group, H5_INDEX_NAME, H5_ITER_INC, &index, visit, &names), "listing a group");
  return names;
}

// ---------------------------------------------------------------------------------------------
// Fixed-size datasets.

// Arrays of numbers are stored as one chunk with HDF5's Fletcher32 checksum, which every read
// verifies: a damaged byte is then an error naming the dataset, not a wrong number.
Handle create_dataset(hid_t parent, const std::string& name, hid_t file_type,
                      const std::vector<hsize_t>& dims) {
  Handle space = dataspace(dims);
  Handle dcpl = own(H5Pcreate(H5P_DATASET_CREATE), "dataset properties");
  if (!dims.empty() && product(dims) > 0 && H5Tget_class(file_type) != H5T_STRING) {
    check(H5Pset_chunk(dcpl.get(), static_cast<int>(dims.size()), dims.data()), "chunking");
    check(H5Pset_fletcher32(dcpl.get()), "checksum filter");
  }
  return own(H5Dcreate2(parent, name.c_str(), file_type, space.get(), H5P_DEFAULT, dcpl.get(),
                        H5P_DEFAULT),
             "creating dataset " + name);
}

void write_all(hid_t dataset, hid_t memory_type, const void* data, const std::string& name) {
  check(H5Dwrite(dataset, memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data),
        "writing dataset " + name);
}

// Writes `data` into `name`, reusing the dataset when its shape and kind match (an overwrite
// in place keeps the file from growing at every checkpoint).
void put_dataset(hid_t parent, const std::string& name, hid_t file_type, hid_t memory_type,
                 const std::vector<hsize_t>& dims, const void* data) {
  if (exists(parent, name)) {
    Handle old = own(H5Dopen2(parent, name.c_str(), H5P_DEFAULT), "opening dataset " + name);
    Handle old_type = own(H5Dget_type(old.get()), "dataset type");
    if (dims_of(old.get()) == dims && H5Tequal(old_type.get(), file_type) > 0) {
      if (product(dims) > 0) write_all(old.get(), memory_type, data, name);
      return;
    }
    old.reset();
    check(H5Ldelete(parent, name.c_str(), H5P_DEFAULT), "replacing dataset " + name);
  }
  Handle d = create_dataset(parent, name, file_type, dims);
  if (product(dims) > 0) write_all(d.get(), memory_type, data, name);
}

template <class T>
std::vector<T> read_all(hid_t dataset, hid_t memory_type, const std::string& name) {
  std::vector<T> values(product(stored_dims(dataset, name)));
  if (!values.empty()) {
    check(H5Dread(dataset, memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()),
          "reading dataset " + name);
  }
  return values;
}

template <class T>
std::vector<T> read_all(hid_t parent, const std::string& name, hid_t memory_type) {
  Handle d = own(H5Dopen2(parent, name.c_str(), H5P_DEFAULT), "opening dataset " + name);
  return read_all<T>(d.get(), memory_type, name);
}

// Reads entry `index` (along the first axis) of a dataset whose entries have `entry_shape`
// (`out` holds exactly one such entry).
void read_entry(hid_t dataset, hsize_t index, const std::vector<hsize_t>& entry_shape,
                hid_t memory_type, void* out, const std::string& name) {
  std::vector<hsize_t> dims = dims_of(dataset);
  if (dims.empty() || index >= dims[0]) {
    bad_file(fmt::format("{} has no entry {}", name, index));
  }
  if (!std::equal(dims.begin() + 1, dims.end(), entry_shape.begin(), entry_shape.end())) {
    bad_file(fmt::format("{}: entries of shape {}, expected {}", name,
                         dims_text({dims.begin() + 1, dims.end()}), dims_text(entry_shape)));
  }
  std::vector<hsize_t> start(dims.size(), 0), count = dims;
  start[0] = index;
  count[0] = 1;
  Handle file_space = own(H5Dget_space(dataset), name);
  check(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(),
                            nullptr),
        name);
  Handle memory_space = dataspace(count);
  check(H5Dread(dataset, memory_type, memory_space.get(), file_space.get(), H5P_DEFAULT, out),
        "reading " + name);
}

// ---------------------------------------------------------------------------------------------
// Time series: an H5MD time-dependent element, a group with step [n], time [n], value [n, ...].

constexpr std::size_t kFrameChunk = 1u << 16;  // [bytes] chunk of compressed per-frame arrays
constexpr std::size_t kMaxChunk = 1u << 20;    // [bytes]
constexpr std::size_t kSmallChunk = 4096;      // [bytes] chunk of small observables
constexpr unsigned kDeflateLevel = 4;

// Per-frame particle arrays (`compress`) are shuffled and deflated, about 64 KiB of frames per
// chunk (one frame when larger, split along particles above 1 MiB); small observables are
// stored plain in 4 KiB chunks.
Handle extensible_dataset(hid_t parent, const char* name, hid_t file_type,
                          const std::vector<hsize_t>& entry_shape, std::size_t element_bytes,
                          bool compress) {
  std::vector<hsize_t> dims = {0}, max_dims = {H5S_UNLIMITED};
  dims.insert(dims.end(), entry_shape.begin(), entry_shape.end());
  max_dims.insert(max_dims.end(), entry_shape.begin(), entry_shape.end());
  std::vector<hsize_t> chunk = dims;
  const std::size_t entry_bytes = std::max<std::size_t>(element_bytes * product(entry_shape), 1);
  chunk[0] = std::max<hsize_t>(1, (compress ? kFrameChunk : kSmallChunk) / entry_bytes);
  if (entry_bytes > kMaxChunk && !entry_shape.empty()) {
    chunk[1] = std::max<hsize_t>(1, entry_shape[0] * kMaxChunk / entry_bytes);
  }
  Handle space = own(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), max_dims.data()),
                     "dataspace");
  Handle dcpl = own(H5Pcreate(H5P_DATASET_CREATE), "dataset properties");
  check(H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data()), "chunking");
  if (compress) {
    check(H5Pset_shuffle(dcpl.get()), "shuffle filter");
    check(H5Pset_deflate(dcpl.get(), kDeflateLevel), "deflate filter");
  }
  check(H5Pset_fletcher32(dcpl.get()), "checksum filter");  // last: it checks the stored bytes
  return own(H5Dcreate2(parent, name, file_type, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
             std::string("creating dataset ") + name);
}

class TimeSeries {
 public:
  // `value_type` is the file type; entries are written from `memory_type`.
  static TimeSeries create(hid_t file, const std::string& path, hid_t value_type, hid_t memory_type,
                           std::vector<hsize_t> entry_shape, const char* unit, bool compress) {
    TimeSeries s;
    s.path_ = path;
    s.group_ = create_group(file, path);
    s.step_ = extensible_dataset(s.group_.get(), "step", H5T_STD_I64LE, {}, 8, false);
    s.time_ = extensible_dataset(s.group_.get(), "time", H5T_IEEE_F64LE, {}, 8, false);
    s.value_ = extensible_dataset(s.group_.get(), "value", value_type, entry_shape,
                                  H5Tget_size(memory_type), compress);
    if (unit) write_attribute(s.value_.get(), "unit", std::string(unit));
    s.entry_shape_ = std::move(entry_shape);
    s.memory_type_ = memory_type;
    return s;
  }

  static TimeSeries open(hid_t file, const std::string& path) {
    TimeSeries s;
    s.path_ = path;
    s.group_ = open_group(file, path);
    s.step_ = own(H5Dopen2(s.group_.get(), "step", H5P_DEFAULT), path + "/step");
    s.time_ = own(H5Dopen2(s.group_.get(), "time", H5P_DEFAULT), path + "/time");
    s.value_ = own(H5Dopen2(s.group_.get(), "value", H5P_DEFAULT), path + "/value");
    const std::vector<hsize_t> dims = stored_dims(s.value_.get(), path + "/value");
    if (dims.empty()) bad_file(path + "/value is not a time series");
    s.entry_shape_.assign(dims.begin() + 1, dims.end());
    Handle type = own(H5Dget_type(s.value_.get()), path);
    s.memory_type_ = H5Tget_class(type.get()) == H5T_INTEGER ? H5T_NATIVE_INT32 : H5T_NATIVE_DOUBLE;
    s.size_ = dims[0];
    expect_dims(s.step_.get(), {s.size_}, path + "/step", "one step per value");
    expect_dims(s.time_.get(), {s.size_}, path + "/time", "one time per value");
    return s;
  }

  // Refuses to append to a series whose entries have another shape than the run's.
  void expect_entry_shape(const std::vector<hsize_t>& expected) const {
    if (entry_shape_ != expected) {
      bad_file(fmt::format("{}/value has entries of shape {}; the run writes {}", path_,
                           dims_text(entry_shape_), dims_text(expected)));
    }
  }

  hsize_t size() const { return size_; }
  const std::vector<hsize_t>& entry_shape() const { return entry_shape_; }
  const std::string& path() const { return path_; }

  void append(std::int64_t step, double time, const void* value) {
    write_at(step_.get(), {}, H5T_NATIVE_INT64, &step);
    write_at(time_.get(), {}, H5T_NATIVE_DOUBLE, &time);
    write_at(value_.get(), entry_shape_, memory_type_, value);
    ++size_;
  }

  void truncate(hsize_t n) {
    if (n > size_) {
      throw TrajectoryError(
          fmt::format("{} holds {} entries, fewer than the checkpoint's {}", path_, size_, n));
    }
    if (n == size_) return;
    set_length(step_.get(), {}, n);
    set_length(time_.get(), {}, n);
    set_length(value_.get(), entry_shape_, n);
    size_ = n;
  }

 private:
  void set_length(hid_t dataset, const std::vector<hsize_t>& shape, hsize_t n) {
    std::vector<hsize_t> dims = {n};
    dims.insert(dims.end(), shape.begin(), shape.end());
    check(H5Dset_extent(dataset, dims.data()), "resizing " + path_);
  }

  void write_at(hid_t dataset, const std::vector<hsize_t>& shape, hid_t memory_type,
                const void* data) {
    set_length(dataset, shape, size_ + 1);
    std::vector<hsize_t> start(shape.size() + 1, 0), count = {1};
    start[0] = size_;
    count.insert(count.end(), shape.begin(), shape.end());
    Handle file_space = own(H5Dget_space(dataset), path_);
    check(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(),
                              nullptr),
          path_);
    Handle memory_space = dataspace(count);
    check(H5Dwrite(dataset, memory_type, memory_space.get(), file_space.get(), H5P_DEFAULT, data),
          "appending to " + path_);
  }

  std::string path_;
  Handle group_, step_, time_, value_;
  std::vector<hsize_t> entry_shape_;
  hid_t memory_type_ = H5T_NATIVE_DOUBLE;
  hsize_t size_ = 0;
};

Series read_series(hid_t file, const std::string& path) {
  if (!exists(file, path)) throw TrajectoryError("no time series " + path);
  Handle group = open_group(file, path);
  Handle value = own(H5Dopen2(group.get(), "value", H5P_DEFAULT), path + "/value");
  const std::vector<hsize_t> dims = stored_dims(value.get(), path + "/value");
  if (dims.empty()) bad_file(path + "/value is not a time series");
  for (const char* name : {"step", "time"}) {
    Handle d = own(H5Dopen2(group.get(), name, H5P_DEFAULT), path + "/" + name);
    expect_dims(d.get(), {dims[0]}, path + "/" + name, "one entry per value");
  }
  Series s;
  s.step = read_all<std::int64_t>(file, path + "/step", H5T_NATIVE_INT64);
  s.time = read_all<double>(file, path + "/time", H5T_NATIVE_DOUBLE);
  s.value_shape.assign(dims.begin() + 1, dims.end());
  s.values = read_all<double>(value.get(), H5T_NATIVE_DOUBLE, path + "/value");
  return s;
}

// ---------------------------------------------------------------------------------------------
// Shared pieces of the layout.

void check_observable_name(const std::string& name) {
  const bool ok = !name.empty() && name.find_first_of("/.") == std::string::npos;
  if (!ok) throw TrajectoryError(fmt::format("observable name \"{}\": use a plain name", name));
  if (name == "lees_edwards_offset" || name == "contacts_per_fiber" || name == "stress") {
    throw TrajectoryError(fmt::format("observable {} has its own field in FrameObservables", name));
  }
}

void check_extra_name(const std::string& name) {
  if (name.empty() || name.find_first_of("/.") != std::string::npos) {
    throw TrajectoryError(fmt::format("checkpoint extra \"{}\": use a plain name", name));
  }
}

std::vector<hsize_t> array_dims(const Array& a, const std::string& name) {
  std::vector<hsize_t> dims(a.shape.begin(), a.shape.end());
  if (product(dims) != a.values.size() ||
      std::find(dims.begin(), dims.end(), hsize_t{0}) != dims.end()) {
    throw TrajectoryError(
        fmt::format("{}: {} values do not fill the shape", name, a.values.size()));
  }
  return dims;
}

std::vector<double> quaternions_wxyz(const std::vector<Quat>& q) {
  std::vector<double> out;
  out.reserve(4 * q.size());
  for (const Quat& x : q) {
    out.insert(out.end(), {x.w(), x.x(), x.y(), x.z()});
  }
  return out;
}

std::vector<Quat> quaternions_from_wxyz(const std::vector<double>& v) {
  std::vector<Quat> q(v.size() / 4);
  for (std::size_t i = 0; i < q.size(); ++i) {
    q[i] = Quat(v[4 * i], v[4 * i + 1], v[4 * i + 2], v[4 * i + 3]);
  }
  return q;
}

static_assert(sizeof(Vec3) == 3 * sizeof(double), "positions are written as a [segment, 3] array");

std::vector<Vec3> positions_from(const std::vector<double>& v) {
  std::vector<Vec3> r(v.size() / 3);
  for (std::size_t i = 0; i < r.size(); ++i) r[i] = Vec3(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
  return r;
}

void write_analysis_group(hid_t file, const AnalysisRecord& record) {
  if (exists(file, "/analysis")) {
    check(H5Ldelete(file, "/analysis", H5P_DEFAULT), "replacing /analysis");
  }
  Handle group = create_group(file, "/analysis");
  for (const auto& [name, value] : record.attributes) write_attribute(group.get(), name, value);
  for (const auto& [name, array] : record.datasets) {
    const std::vector<hsize_t> dims = array_dims(array, "/analysis/" + name);
    Handle d = create_dataset(group.get(), name, H5T_IEEE_F64LE, dims);
    write_all(d.get(), H5T_NATIVE_DOUBLE, array.values.data(), name);
  }
}

std::optional<AnalysisRecord> read_analysis_group(hid_t file) {
  if (!exists(file, "/analysis")) return std::nullopt;
  Handle group = open_group(file, "/analysis");
  AnalysisRecord record;
  record.attributes = read_attributes(group.get());
  for (const std::string& name : link_names(group.get())) {
    Handle d = own(H5Dopen2(group.get(), name.c_str(), H5P_DEFAULT), "/analysis/" + name);
    Array a;
    for (const hsize_t n : dims_of(d.get())) a.shape.push_back(n);
    a.values = read_all<double>(d.get(), H5T_NATIVE_DOUBLE, name);
    record.datasets.emplace(name, std::move(a));
  }
  return record;
}

// Length of every time series when the checkpoint was taken, by group path.
std::map<std::string, hsize_t> checkpoint_series_lengths(hid_t checkpoint) {
  Handle type = string_type();
  Handle names_set = own(H5Dopen2(checkpoint, "series_names", H5P_DEFAULT), "series_names");
  const std::vector<hsize_t> names_dims = stored_dims(names_set.get(), "/checkpoint/series_names");
  Handle lengths_set =
      own(H5Dopen2(checkpoint, "series_lengths", H5P_DEFAULT), "/checkpoint/series_lengths");
  if (names_dims.size() != 1) bad_file("/checkpoint/series_names is not a list");
  expect_dims(lengths_set.get(), names_dims, "/checkpoint/series_lengths",
              "one length per entry of /checkpoint/series_names");
  std::vector<char*> names(product(names_dims), nullptr);
  if (!names.empty()) {
    check(H5Dread(names_set.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, names.data()),
          "reading series_names");
  }
  const auto lengths = read_all<std::int64_t>(checkpoint, "series_lengths", H5T_NATIVE_INT64);
  std::map<std::string, hsize_t> out;
  bool negative = false;
  for (std::size_t i = 0; i < names.size() && i < lengths.size(); ++i) {
    out[names[i] ? names[i] : ""] = static_cast<hsize_t>(std::max<std::int64_t>(lengths[i], 0));
    negative = negative || lengths[i] < 0;
    H5free_memory(names[i]);
  }
  if (negative) bad_file("/checkpoint/series_lengths: a negative length");
  return out;
}

// What a checkpoint must agree with: the trajectory it belongs to and the run's parameters.
struct RunShape {
  int segments = 0;
  int segments_per_fiber = 0;    // 0: fibers of different lengths
  std::vector<int> fiber_lengths;  // segments of each fiber
  double dt = 0.0;      // [strain]
  double strain = 0.0;  // the run's total strain
  hsize_t frames = 0;   // frames in the trajectory
};

RunShape run_shape(hid_t file, const std::vector<int>& fiber_lengths, hsize_t frames) {
  Handle parameters = open_group(file, "/parameters");
  const int segments = std::accumulate(fiber_lengths.begin(), fiber_lengths.end(), 0);
  RunShape r{segments, common_fiber_length(fiber_lengths), fiber_lengths, 0.0, 0.0, frames};
  for (auto [name, value] : {std::pair{"dt", &r.dt}, std::pair{"strain", &r.strain}}) {
    const AttributeValue v = read_attribute(parameters.get(), name, "/parameters");
    const double* d = std::get_if<double>(&v);
    if (!d || !std::isfinite(*d) || !(*d > 0.0))
      bad_file(fmt::format("/parameters: attribute {} is not a positive number", name));
    *value = *d;
  }
  return r;
}

// The checkpoint, checked against `run` before anything is read whole: a checkpoint of another
// shape, or at a step the run can never have taken, is refused (a resume would read past its
// arrays, or report a run finished that never ran).
std::optional<Checkpoint> read_checkpoint_group(hid_t file, const RunShape& run) {
  if (!exists(file, kCheckpoint)) return std::nullopt;
  Handle g = open_group(file, kCheckpoint);
  Checkpoint c;
  c.frames = read_integer_attribute(g.get(), "frames", kCheckpoint);
  const std::int64_t spf = read_integer_attribute(g.get(), "segments_per_fiber", kCheckpoint);
  c.state.strain = read_double_attribute(g.get(), "strain", kCheckpoint);
  c.state.step = read_integer_attribute(g.get(), "step", kCheckpoint);
  if (spf != run.segments_per_fiber)
    bad_file(fmt::format("/checkpoint: segments_per_fiber = {}; the trajectory has {}", spf,
                         run.segments_per_fiber));
  c.state.set_fiber_lengths(run.fiber_lengths);
  if (c.frames < 0 || static_cast<hsize_t>(c.frames) > run.frames)
    bad_file(fmt::format("/checkpoint: frames = {}; the trajectory holds {}", c.frames,
                         run.frames));
  const double steps = std::round(run.strain / run.dt);  // the run's last step
  if (c.state.step < 0 || static_cast<double>(c.state.step) > steps)
    bad_file(fmt::format("/checkpoint: step = {}; the run has steps 0 to {:.0f} (strain {} in "
                         "steps of {})", c.state.step, steps, run.strain, run.dt));
  const double strain = static_cast<double>(c.state.step) * run.dt;
  if (!(std::abs(c.state.strain - strain) <= 1e-9 * std::max(1.0, strain)))
    bad_file(fmt::format("/checkpoint: strain = {} at step {}; steps of {} give {}",
                         c.state.strain, c.state.step, run.dt, strain));
  const auto n = static_cast<hsize_t>(run.segments);
  for (const auto& [name, width] : {std::pair{"position", 3}, std::pair{"orientation", 4}}) {
    Handle d = own(H5Dopen2(g.get(), name, H5P_DEFAULT), std::string("/checkpoint/") + name);
    expect_dims(d.get(), {n, static_cast<hsize_t>(width)}, std::string("/checkpoint/") + name,
                fmt::format("a trajectory of {} segments", n));
  }
  c.state.r = positions_from(read_all<double>(g.get(), "position", H5T_NATIVE_DOUBLE));
  c.state.q = quaternions_from_wxyz(read_all<double>(g.get(), "orientation", H5T_NATIVE_DOUBLE));
  const auto lengths = checkpoint_series_lengths(g.get());
  if (!lengths.count(kPosition) || lengths.at(kPosition) != static_cast<hsize_t>(c.frames))
    bad_file(fmt::format("/checkpoint: series_lengths gives no {} frames for {}", c.frames,
                         kPosition));
  for (std::size_t i = 0; i < c.state.r.size(); ++i) {
    if (!c.state.r[i].allFinite() || !std::isfinite(c.state.q[i].norm()) ||
        std::abs(c.state.q[i].norm() - 1.0) > 1e-6)
      bad_file(fmt::format("/checkpoint: segment {} has a position or orientation that is not "
                           "finite or not a unit quaternion", i));
  }
  if (exists(g.get(), "doubles")) {
    Handle d = open_group(g.get(), "doubles");
    for (const std::string& name : link_names(d.get())) {
      c.extras.doubles[name] = read_all<double>(d.get(), name, H5T_NATIVE_DOUBLE);
    }
  }
  if (exists(g.get(), "integers")) {
    Handle d = open_group(g.get(), "integers");
    for (const std::string& name : link_names(d.get())) {
      c.extras.integers[name] = read_all<std::int64_t>(d.get(), name, H5T_NATIVE_INT64);
    }
  }
  return c;
}

// Writes each extra, reusing datasets of the same size and deleting those no longer given.
template <class T>
void put_extras(hid_t checkpoint, const char* group_name,
                const std::map<std::string, std::vector<T>>& extras, hid_t file_type,
                hid_t memory_type) {
  Handle g = open_or_create_group(checkpoint, group_name);
  for (const std::string& name : link_names(g.get())) {
    if (!extras.count(name))
      check(H5Ldelete(g.get(), name.c_str(), H5P_DEFAULT), "deleting " + name);
  }
  for (const auto& [name, values] : extras) {
    put_dataset(g.get(), name, file_type, memory_type, {values.size()}, values.data());
  }
}

// The time-independent shape of a trajectory, checked against itself: the segments are whole
// fibers of `segments_per_fiber`, or with segments_per_fiber = 0 (a polydisperse run) runs of
// one fiber_index each, fiber after fiber; and the box has a side.
struct Layout {
  int segments_per_fiber = 0;
  std::vector<int> fiber_lengths;  // segments of each fiber
  int segments = 0;
  int fibers = 0;
  double box_side = 0.0;         // [b]
  bool edges_per_frame = false;  // box/edges a time series (else a [3] dataset, older files)
  std::vector<std::int32_t> fiber_index;
};

constexpr std::int64_t kMaxSegmentsPerFiber = 1 << 20;

Layout read_layout(hid_t f) {
  Layout l;
  Handle parameters = open_group(f, "/parameters");
  const std::int64_t spf =
      read_integer_attribute(parameters.get(), "segments_per_fiber", "/parameters");
  if (spf < 0 || spf > kMaxSegmentsPerFiber)
    bad_file(fmt::format("/parameters: segments_per_fiber = {}; must be 0 (fibers of different "
                         "lengths) or 1 to {}", spf, kMaxSegmentsPerFiber));
  l.segments_per_fiber = static_cast<int>(spf);

  const char* index_path = "/particles/segments/fiber_index";
  Handle index_set = own(H5Dopen2(f, index_path, H5P_DEFAULT), index_path);
  const std::vector<hsize_t> dims = stored_dims(index_set.get(), index_path);
  if (dims.size() != 1 || dims[0] < 1 ||
      dims[0] > static_cast<hsize_t>(std::numeric_limits<int>::max()))
    bad_file(fmt::format("{} has shape {}; it needs one entry per segment", index_path,
                         dims_text(dims)));
  l.fiber_index = read_all<std::int32_t>(index_set.get(), H5T_NATIVE_INT32, index_path);
  l.segments = static_cast<int>(l.fiber_index.size());
  if (l.segments_per_fiber == 0) {
    // Runs of equal indices 0, 1, 2, ...: each fiber's segments together, fibers in order.
    for (int i = 0; i < l.segments; ++i) {
      if (i > 0 && l.fiber_index[i] == l.fiber_index[i - 1]) {
        ++l.fiber_lengths.back();
      } else if (l.fiber_index[i] == static_cast<int>(l.fiber_lengths.size())) {
        l.fiber_lengths.push_back(1);
      } else {
        bad_file(fmt::format("{}: segment {} is in fiber {}; fibers must follow in order, each "
                             "with its segments together",
                             index_path, i, l.fiber_index[i]));
      }
    }
    l.fibers = static_cast<int>(l.fiber_lengths.size());
    if (std::adjacent_find(l.fiber_lengths.begin(), l.fiber_lengths.end(),
                           std::not_equal_to<>()) == l.fiber_lengths.end())
      bad_file(fmt::format("/parameters: segments_per_fiber = 0 (fibers of different lengths), "
                           "but every fiber of {} has {} segments",
                           index_path, l.fiber_lengths.front()));
    if (exists(parameters.get(), "fiber_segments")) {
      Handle d = own(H5Dopen2(parameters.get(), "fiber_segments", H5P_DEFAULT),
                     "/parameters/fiber_segments");
      expect_dims(d.get(), {static_cast<hsize_t>(l.fibers)}, "/parameters/fiber_segments",
                  "one entry per fiber");
      const auto stored = read_all<std::int32_t>(d.get(), H5T_NATIVE_INT32,
                                                 "/parameters/fiber_segments");
      if (!std::equal(stored.begin(), stored.end(), l.fiber_lengths.begin()))
        bad_file(fmt::format("/parameters/fiber_segments disagrees with {}", index_path));
    }
  } else {
    if (l.segments % l.segments_per_fiber != 0)
      bad_file(fmt::format("{}: {} segments are not whole fibers of segments_per_fiber = {}",
                           index_path, l.segments, l.segments_per_fiber));
    l.fibers = l.segments / l.segments_per_fiber;
    for (int i = 0; i < l.segments; ++i) {
      if (l.fiber_index[i] != i / l.segments_per_fiber)
        bad_file(fmt::format("{}: segment {} is in fiber {}; with segments_per_fiber = {} it is "
                             "in fiber {}",
                             index_path, i, l.fiber_index[i], l.segments_per_fiber,
                             i / l.segments_per_fiber));
    }
    l.fiber_lengths.assign(static_cast<std::size_t>(l.fibers), l.segments_per_fiber);
  }
  if (check(H5Aexists(parameters.get(), "total_segments"), "/parameters") > 0) {
    const std::int64_t total =
        read_integer_attribute(parameters.get(), "total_segments", "/parameters");
    if (total != l.segments)
      bad_file(fmt::format("/parameters: total_segments = {}; {} has {}", total, index_path,
                           l.segments));
  }

  l.edges_per_frame = exists(f, std::string(kBoxEdges) + "/value");
  if (l.edges_per_frame) {
    l.box_side = read_double_attribute(parameters.get(), "box_side", "/parameters");
  } else {
    Handle edges = own(H5Dopen2(f, kBoxEdges, H5P_DEFAULT), kBoxEdges);
    expect_dims(edges.get(), {3}, kBoxEdges, "a cubic box");
    const auto e = read_all<double>(edges.get(), H5T_NATIVE_DOUBLE, kBoxEdges);
    if (e[1] != e[0] || e[2] != e[0])
      bad_file(fmt::format("{} = [{}, {}, {}]: the box is a cube", kBoxEdges, e[0], e[1], e[2]));
    l.box_side = e[0];
  }
  if (!std::isfinite(l.box_side) || !(l.box_side > 0.0))
    bad_file(fmt::format("box side {} b: must be a positive number", l.box_side));
  return l;
}

// The 3x3 Lees–Edwards image lattice (rows: the images of the box along x, y, z [b]); the z+
// image is shifted by the offset in x. A reader that applies minimum images over this lattice
// finds flocsim's (LeesEdwardsBox::minimum_image).
std::array<double, 9> image_lattice(const LeesEdwardsBox& box) {
  return {box.side, 0.0, 0.0, 0.0, box.side, 0.0, box.offset, 0.0, box.side};
}

// A TOML list of the values, e.g. "[0.5, 0.5]".
template <class T>
std::string list_text(const std::vector<T>& values) {
  return fmt::format("[{}]", fmt::join(values, ", "));
}

// /parameters of a polydisperse run: each fiber's class and the values it has from it.
void write_fiber_parameters(hid_t parameters, const Params& p) {
  const auto n = static_cast<hsize_t>(p.N_fib);
  std::vector<std::int32_t> fiber_class(n), segments(n);
  std::vector<double> stiffness(n), theta_eq(n), phi_eq(n);
  for (int f = 0; f < p.N_fib; ++f) {
    const FiberClass& c = p.fiber(f);
    fiber_class[f] = p.fiber_class[f];
    segments[f] = c.N_seg;
    stiffness[f] = c.stiffness;
    theta_eq[f] = c.theta_eq;
    phi_eq[f] = c.phi_eq;
  }
  for (const auto& [name, values] : {std::pair{"fiber_class", &fiber_class},
                                     std::pair{"fiber_segments", &segments}}) {
    Handle d = create_dataset(parameters, name, H5T_STD_I32LE, {n});
    write_all(d.get(), H5T_NATIVE_INT32, values->data(), name);
  }
  for (const auto& [name, values] : {std::pair{"fiber_stiffness", &stiffness},
                                     std::pair{"fiber_theta_eq", &theta_eq},
                                     std::pair{"fiber_phi_eq", &phi_eq}}) {
    Handle d = create_dataset(parameters, name, H5T_IEEE_F64LE, {n});
    write_all(d.get(), H5T_NATIVE_DOUBLE, values->data(), name);
  }
}

}  // namespace

// -----------------------------------------------------------------------------------------------

std::vector<NamedValue> parameter_attributes(const Params& p) {
  const ModelSpec& s = p.spec;
  using I = std::int64_t;
  return {
      // The user's parameters (ModelSpec), under their scene key names.
      {"segments_per_fiber", I{common_fiber_length(p.fiber_lengths())},
       "N_seg (fiber.segments); 0: fibers of different lengths (/parameters/fiber_segments)"},
      {"aspect_ratio", s.aspect_ratio, "r_p = L/d"},
      {"stiffness", s.stiffness, "S_eff = E_Y I/(eta0 gammadot L^4)"},
      {"stiffness_hard", s.stiffness_hard, "(S_eff)_hard; 0 = isotropic"},
      {"twist_ratio", s.twist_ratio, "kappa_t / (kappa_b)_easy"},
      {"theta_eq", s.theta_eq, "equilibrium bend angle [rad]"},
      {"phi_eq", s.phi_eq, "equilibrium twist angle [rad]"},
      {"joint", std::string(to_string(s.joint)), "ball or pin"},
      {"equivalent_aspect_ratio_requested", s.equivalent_aspect_ratio,
       "fiber.equivalent_aspect_ratio as given; 0 = 0.7 r_p/N_seg"},
      {"concentration", s.concentration, "nL^3"},
      {"box", s.box, "zeta = box side / L"},
      {"fibers_requested", I{s.fibers}, "suspension.fibers as given; 0 = from nL^3"},
      {"mu_stat", s.mu_stat, "Coulomb static friction coefficient"},
      {"mu_kin", s.mu_kin, "Coulomb kinetic friction coefficient"},
      {"kinetic_law", std::string(to_string(s.kinetic_law)),
       "kinetic force above the holding force: eq7 (carried) or no_reversal (the contact holds)"},
      {"repulsion", s.repulsion, "F/(6 pi eta0 l b gammadot)"},
      {"decay", s.decay, "a b"},
      {"range", s.range, "h_c / b"},
      {"attraction", s.attraction, "A_N"},
      {"attraction_decay", s.attraction_decay, "a_A b^2"},
      {"dt", s.dt, "gammadot dt [strain]"},
      {"strain", s.strain, "total strain gamma"},
      {"integrator", std::string(to_string(s.integrator)), "time integrator"},
      {"bending", std::string(to_string(s.bending)), "joint torques implicit or explicit"},
      {"shear_rate", s.shear_rate,
       "ambient shear rate / gammadot (run.flow: 1 shear, 0 quiescent)"},
      {"drift_beta", s.drift_beta, "constraint drift correction per step"},
      {"max_approach", s.max_approach, "largest gap closing per step / h_c (substeps beyond)"},
      {"seed", static_cast<I>(s.seed), "random seed of the initial configuration"},
      // [classes] as TOML lists ([] = monodisperse); each fiber's values are the datasets
      // /parameters/fiber_class, fiber_segments, fiber_stiffness, fiber_theta_eq, fiber_phi_eq.
      {"class_fraction", list_text(s.class_fraction), "classes.fraction: share of N_fib"},
      {"class_segments", list_text(s.class_segments), "classes.segments: N_seg of each class"},
      {"class_stiffness", list_text(s.class_stiffness),
       "classes.stiffness: S_eff of each class by its own length; [] = the E_Y I of [fiber]"},
      {"class_theta_eq", list_text(s.class_theta_eq), "classes.theta_eq [rad]"},
      {"class_phi_eq", list_text(s.class_phi_eq), "classes.phi_eq [rad]"},
      // Derived quantities (Params).
      {"fibers", I{p.N_fib}, "N_fib"},
      {"total_segments", I{p.total_segments()}, "sum of N_seg over the fibers"},
      {"segment_half_length", p.l, "l [b]"},
      {"fiber_length", p.L, "L = 2 l N_seg [b]; polydisperse: the number-mean length"},
      {"bending_stiffness", p.EI, "EI = S_eff L^4 [eta0 gammadot b^4]"},
      {"kappa_b", p.kappa_b, "(kappa_b)_easy = EI/(2l) [eta0 gammadot b^3]"},
      {"kappa_hard", p.kappa_hard, "(kappa_b)_hard [eta0 gammadot b^3]"},
      {"kappa_t", p.kappa_t, "kappa_t [eta0 gammadot b^3]"},
      {"equivalent_aspect_ratio", p.r_e, "r_e of the segment spheroid"},
      {"box_side", p.box_side, "zeta L [b]"},
      {"number_density", p.number_density, "n = N_fib / V [b^-3]"},
      {"repulsion_force", p.F_rep, "F = 6 pi l repulsion [eta0 gammadot b^2]"},
      {"contact_range", p.h_c, "h_c [b]"},
      {"resistance_XA", p.res.XA, "X^A(r_e)"},
      {"resistance_YA", p.res.YA, "Y^A(r_e)"},
      {"resistance_XC", p.res.XC, "X^C(r_e)"},
      {"resistance_YC", p.res.YC, "Y^C(r_e)"},
      {"resistance_YH", p.res.YH, "Y^H(r_e)"},
  };
}

namespace {
// /parameters' attributes of a run: its scene text and the parameters the scene resolves to.
void write_run_parameters(hid_t parameters, const Params& params, const std::string& scene_text) {
  write_attribute(parameters, "scene", scene_text);
  for (const NamedValue& v : parameter_attributes(params)) write_attribute(parameters, v.name, v.value);
}
}  // namespace

// -----------------------------------------------------------------------------------------------
// Writer.

struct TrajectoryWriter::Impl {
  std::string path;
  Handle file;
  int segments = 0;
  int segments_per_fiber = 0;      // 0: fibers of different lengths
  std::vector<int> fiber_lengths;  // segments of each fiber
  int fibers = 0;
  double box_side = 0.0;                     // [b]
  std::int64_t frames = 0;                   // length of the position series
  std::map<std::string, TimeSeries> series;  // by group path
  // Files written before the box edges and fiber centres became time series keep their layout
  // when resumed.
  bool edges_per_frame = true;

  bool failed = false;  // an update failed halfway: never commit again

  TimeSeries& at(const std::string& group_path) { return series.at(group_path); }

  void require_open() const {
    if (!file.valid()) throw TrajectoryError("trajectory already closed");
    if (failed) {
      throw TrajectoryError(
          "an earlier write failed; the file keeps its last commit (resume with open_append)");
    }
  }

  // Runs an update of the file. If it fails halfway, the file must not keep half of it: the
  // writer refuses further work and closing rolls the file back to its last commit.
  template <class F>
  void update(F&& body) {
    require_open();
    try {
      body();
    } catch (...) {
      failed = true;
      try {
        journaled_file::discard_on_close(file.get());
      } catch (const std::exception&) {
        // The file is then rolled back by the next opener instead.
      }
      throw;
    }
  }

  void check_state(const State& s, const char* what) const {
    if (s.segments() != segments || s.segments_per_fiber != segments_per_fiber ||
        s.q.size() != s.r.size() || (segments_per_fiber == 0 && s.fiber_lengths() != fiber_lengths)) {
      throw TrajectoryError(fmt::format(
          "{}: the state has {} positions, {} orientations, {} segments per fiber; the "
          "trajectory {} segments of {} per fiber (0: the lengths of /parameters/fiber_segments)",
          what, s.r.size(), s.q.size(), s.segments_per_fiber, segments, segments_per_fiber));
    }
  }

  void commit() {
    check(H5Fflush(file.get(), H5F_SCOPE_GLOBAL), "flushing");
    journaled_file::commit(file.get());
  }

  // Closing commits, unless a write failed since the last commit: the file then goes back to it.
  void close() {
    if (!file.valid()) return;
    series.clear();
    const std::string write_error = journaled_file::write_error(file.get());
    if (!write_error.empty()) journaled_file::discard_on_close(file.get());
    check(H5Fclose(file.release()), "closing");
    if (!write_error.empty()) throw TrajectoryError("closing: " + write_error);
  }

  void add_series(const std::string& group_path, hid_t value_type, hid_t memory_type,
                  std::vector<hsize_t> shape, const char* unit, bool compress = false) {
    series.emplace(group_path, TimeSeries::create(file.get(), group_path, value_type, memory_type,
                                                  std::move(shape), unit, compress));
  }

  void open_series(const std::string& group_path) {
    series.emplace(group_path, TimeSeries::open(file.get(), group_path));
  }
};

TrajectoryWriter::TrajectoryWriter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
TrajectoryWriter::TrajectoryWriter(TrajectoryWriter&&) noexcept = default;
TrajectoryWriter& TrajectoryWriter::operator=(TrajectoryWriter&& other) noexcept {
  if (this != &other) {
    try {
      close();
    } catch (const TrajectoryError&) {
      // Assignment cannot report it; close() explicitly to see close errors.
    }
    impl_ = std::move(other.impl_);
  }
  return *this;
}

TrajectoryWriter::~TrajectoryWriter() {
  try {
    close();
  } catch (const TrajectoryError&) {
    // A destructor cannot report it; close() explicitly to see close errors.
  }
}

TrajectoryWriter TrajectoryWriter::create(const std::string& path, const Params& params,
                                          const std::string& scene_text) {
  return guarded(path, [&] {
    auto m = std::make_unique<Impl>();
    m->path = path;
    m->fiber_lengths = params.fiber_lengths();
    m->segments_per_fiber = common_fiber_length(m->fiber_lengths);
    m->fibers = params.N_fib;
    m->segments = params.total_segments();
    m->box_side = params.box_side;

    Handle fapl(journaled_file::access_plist());
    // The 1.10 formats checksum every piece of metadata (object headers, chunk indexes, the
    // superblock), so that a damaged file is found on reading; HDF5 1.10 and later read them.
    check(H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V110, H5F_LIBVER_LATEST), "file format");
    m->file = own(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), "creating");
    const hid_t f = m->file.get();
    // A failure from here on (a full disk) leaves a file to roll back, closed with the writer.
    m->update([&] {
      {
        Handle h5md = create_group(f, "/h5md");
        write_int32_array_attribute(h5md.get(), "version", {1, 1});
        Handle author = create_group(h5md.get(), "author");
        const char* user = std::getenv("USER");
        write_attribute(author.get(), "name", std::string(user && *user ? user : "unknown"));
        Handle creator = create_group(h5md.get(), "creator");
        write_attribute(creator.get(), "name", std::string("flocsim"));
        write_attribute(creator.get(), "version", std::string(kCreatorVersion));
      }
      {
        // Readers such as MDAnalysis take the first group under /particles as the particles:
        // links in creation order, segments first.
        Handle gcpl = own(H5Pcreate(H5P_GROUP_CREATE), "group properties");
        check(H5Pset_link_creation_order(gcpl.get(), H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED),
              "link order");
        Handle particles = own(
            H5Gcreate2(f, "/particles", H5P_DEFAULT, gcpl.get(), H5P_DEFAULT), "creating /particles");
        Handle segments = create_group(f, "/particles/segments");
        Handle box = create_group(segments.get(), "box");
        write_attribute(box.get(), "dimension", std::int64_t{3});
        write_string_array_attribute(box.get(), "boundary", {"periodic", "periodic", "periodic"});
        m->add_series(kBoxEdges, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {3, 3}, nullptr);

        std::vector<std::int32_t> fiber_index(static_cast<std::size_t>(m->segments));
        for (int fiber = 0, i = 0; fiber < m->fibers; ++fiber)
          for (int k = 0; k < m->fiber_lengths[fiber]; ++k) fiber_index[i++] = fiber;
        Handle index_set =
            create_dataset(segments.get(), "fiber_index", H5T_STD_I32LE, {fiber_index.size()});
        write_all(index_set.get(), H5T_NATIVE_INT32, fiber_index.data(), "fiber_index");

        const auto n = static_cast<hsize_t>(m->segments);
        m->add_series(kPosition, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {n, 3}, nullptr, true);
        m->add_series(kOrientation, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {n, 4}, nullptr, true);

        Handle fibers = create_group(f, "/particles/fibers");
        check(H5Lcreate_hard(f, "/particles/segments/box", f, "/particles/fibers/box", H5P_DEFAULT,
                             H5P_DEFAULT),
              "linking /particles/fibers/box");
        m->add_series(kFiberPosition, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                      {static_cast<hsize_t>(m->fibers), 3}, nullptr, true);
        m->add_series(kFlocId, H5T_STD_I32LE, H5T_NATIVE_INT32, {static_cast<hsize_t>(m->fibers)},
                      nullptr, true);
      }
      {
        Handle observables = create_group(f, kObservables);
        m->add_series(kLeesEdwardsOffset, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {}, "b");
        m->add_series(kContactsPerFiber, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {}, nullptr);
        m->add_series(kStress, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {3, 3}, "eta0 gammadot");
      }
      {
        Handle parameters = create_group(f, "/parameters");
        write_run_parameters(parameters.get(), params, scene_text);
        if (params.polydisperse()) write_fiber_parameters(parameters.get(), params);
      }
      m->commit();
    });
    return TrajectoryWriter(std::move(m));
  });
}

TrajectoryWriter TrajectoryWriter::open_append(const std::string& path) {
  return guarded(path, [&] {
    journaled_file::recover(path);
    auto m = std::make_unique<Impl>();
    m->path = path;
    Handle fapl(journaled_file::access_plist());
    m->file = own(H5Fopen(path.c_str(), H5F_ACC_RDWR, fapl.get()), "opening for writing");
    const hid_t f = m->file.get();

    // Everything is checked before the first write: a file that does not fit is left as it was.
    const Layout layout = read_layout(f);
    m->segments_per_fiber = layout.segments_per_fiber;
    m->fiber_lengths = layout.fiber_lengths;
    m->segments = layout.segments;
    m->fibers = layout.fibers;
    m->box_side = layout.box_side;
    m->edges_per_frame = layout.edges_per_frame;

    const auto n = static_cast<hsize_t>(m->segments);
    const auto n_fib = static_cast<hsize_t>(m->fibers);
    const std::vector<std::pair<const char*, std::vector<hsize_t>>> fixed = {
        {kPosition, {n, 3}},           {kOrientation, {n, 4}},  {kFlocId, {n_fib}},
        {kLeesEdwardsOffset, {}},      {kContactsPerFiber, {}}, {kStress, {3, 3}},
        {kBoxEdges, {3, 3}},           {kFiberPosition, {n_fib, 3}}};
    Handle observables = open_group(f, kObservables);
    for (const std::string& name : link_names(observables.get())) {
      m->open_series(std::string(kObservables) + "/" + name);
    }
    for (const auto& [group_path, shape] : fixed) {
      if (!m->series.count(group_path)) {
        const bool optional = !layout.edges_per_frame &&
                              (group_path == std::string(kBoxEdges) || group_path == std::string(kFiberPosition));
        if (optional) continue;
        m->open_series(group_path);
      }
      m->at(group_path).expect_entry_shape(shape);
    }

    if (!exists(f, kCheckpoint)) {
      throw TrajectoryFormatError("no checkpoint to resume from (the run ended before its first)");
    }
    const auto checkpoint_read =
        read_checkpoint_group(f, run_shape(f, m->fiber_lengths, m->at(kPosition).size()));
    Handle checkpoint = open_group(f, kCheckpoint);
    const auto frames = checkpoint_read->frames;
    const auto lengths = checkpoint_series_lengths(checkpoint.get());
    for (const auto& [group_path, s] : m->series) {
      const auto it = lengths.find(group_path);
      if (it != lengths.end() && it->second > s.size())
        throw TrajectoryFormatError(fmt::format("{} holds {} entries, fewer than the checkpoint's {}",
                                                group_path, s.size(), it->second));
    }
    if (lengths.count(kPosition) && lengths.at(kPosition) != static_cast<hsize_t>(frames))
      throw TrajectoryFormatError(fmt::format(
          "the checkpoint records {} frames and {} positions", frames, lengths.at(kPosition)));
    if (!lengths.count(kPosition) && m->at(kPosition).size() != static_cast<hsize_t>(frames))
      throw TrajectoryFormatError(fmt::format(
          "the checkpoint records {} frames, the trajectory has {}", frames, m->at(kPosition).size()));
    m->update([&] {
      for (auto& [group_path, s] : m->series) {
        const auto it = lengths.find(group_path);
        s.truncate(it != lengths.end() ? it->second : 0);  // absent then: created after it
      }
      m->commit();
    });
    m->frames = frames;
    return TrajectoryWriter(std::move(m));
  });
}

void TrajectoryWriter::append_frame(const State& state, const LeesEdwardsBox& box,
                                    const FrameObservables& observables) {
  Impl& m = *impl_;
  guarded(m.path, [&] {
    m.require_open();
    m.check_state(state, "append_frame");
    if (std::abs(box.side - m.box_side) > 1e-12 * m.box_side) {
      throw TrajectoryError(fmt::format("append_frame: box side {} b, the trajectory's is {} b",
                                        box.side, m.box_side));
    }
    if (!observables.floc_id.empty() &&
        observables.floc_id.size() != static_cast<std::size_t>(m.fibers)) {
      throw TrajectoryError(fmt::format("append_frame: {} floc ids for {} fibers",
                                        observables.floc_id.size(), m.fibers));
    }
    for (const auto& [name, array] : observables.more) {
      check_observable_name(name);
      const std::vector<hsize_t> dims = array_dims(array, name);
      const auto it = m.series.find(std::string(kObservables) + "/" + name);
      if (it != m.series.end() && it->second.entry_shape() != dims) {
        throw TrajectoryError(fmt::format("observable {}: shape changed between frames", name));
      }
    }

    m.update([&] {
      const std::int64_t step = state.step;
      const double time = state.strain;
      m.at(kPosition).append(step, time, state.r.data());
      const std::vector<double> q = quaternions_wxyz(state.q);
      m.at(kOrientation).append(step, time, q.data());
      m.at(kLeesEdwardsOffset).append(step, time, &box.offset);
      if (m.edges_per_frame) {
        const std::array<double, 9> lattice = image_lattice(box);
        m.at(kBoxEdges).append(step, time, lattice.data());
        std::vector<double> centres;
        centres.reserve(3 * static_cast<std::size_t>(m.fibers));
        for (int fiber = 0; fiber < m.fibers; ++fiber) {
          const Vec3 c = fiber_center(state, fiber);
          centres.insert(centres.end(), {c.x(), c.y(), c.z()});
        }
        m.at(kFiberPosition).append(step, time, centres.data());
      }
      if (observables.contacts_per_fiber) {
        m.at(kContactsPerFiber).append(step, time, &*observables.contacts_per_fiber);
      }
      if (observables.stress) {
        const Mat3& s = *observables.stress;
        const double row_major[9] = {s(0, 0), s(0, 1), s(0, 2), s(1, 0), s(1, 1),
                                     s(1, 2), s(2, 0), s(2, 1), s(2, 2)};
        m.at(kStress).append(step, time, row_major);
      }
      if (!observables.floc_id.empty())
        m.at(kFlocId).append(step, time, observables.floc_id.data());
      for (const auto& [name, array] : observables.more) {
        const std::string group_path = std::string(kObservables) + "/" + name;
        if (!m.series.count(group_path)) {
          m.add_series(group_path, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, array_dims(array, name),
                       nullptr);
        }
        m.at(group_path).append(step, time, array.values.data());
      }
      ++m.frames;
    });
  });
}

void TrajectoryWriter::write_checkpoint(const State& state, const CheckpointExtras& extras) {
  Impl& m = *impl_;
  guarded(m.path, [&] {
    m.require_open();
    m.check_state(state, "write_checkpoint");
    for (const auto& [name, values] : extras.doubles) check_extra_name(name);
    for (const auto& [name, values] : extras.integers) check_extra_name(name);
    m.update([&] {
      const hid_t f = m.file.get();
      Handle g = open_or_create_group(f, kCheckpoint);
      const auto n = static_cast<hsize_t>(m.segments);
      put_dataset(g.get(), "position", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {n, 3}, state.r.data());
      const std::vector<double> q = quaternions_wxyz(state.q);
      put_dataset(g.get(), "orientation", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {n, 4}, q.data());
      write_attribute(g.get(), "strain", state.strain);
      write_attribute(g.get(), "step", std::int64_t{state.step});
      write_attribute(g.get(), "segments_per_fiber", std::int64_t{state.segments_per_fiber});
      write_attribute(g.get(), "frames", static_cast<std::int64_t>(m.at(kPosition).size()));

      std::vector<std::string> names;
      std::vector<std::int64_t> lengths;
      for (const auto& [group_path, s] : m.series) {
        names.push_back(group_path);
        lengths.push_back(static_cast<std::int64_t>(s.size()));
      }
      if (exists(g.get(), "series_names")) {
        check(H5Ldelete(g.get(), "series_names", H5P_DEFAULT), "replacing series_names");
      }
      Handle type = string_type();
      Handle names_set = create_dataset(g.get(), "series_names", type.get(), {names.size()});
      std::vector<const char*> pointers;
      for (const auto& s : names) pointers.push_back(s.c_str());
      write_all(names_set.get(), type.get(), pointers.data(), "series_names");
      put_dataset(g.get(), "series_lengths", H5T_STD_I64LE, H5T_NATIVE_INT64, {lengths.size()},
                  lengths.data());

      put_extras(g.get(), "doubles", extras.doubles, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE);
      put_extras(g.get(), "integers", extras.integers, H5T_STD_I64LE, H5T_NATIVE_INT64);
      m.commit();
    });
  });
}

void TrajectoryWriter::write_analysis(const AnalysisRecord& record) {
  Impl& m = *impl_;
  guarded(m.path, [&] {
    for (const auto& [name, array] : record.datasets) array_dims(array, "/analysis/" + name);
    m.update([&] {
      write_analysis_group(m.file.get(), record);
      m.commit();
    });
  });
}

void TrajectoryWriter::set_run_length(const Params& params, const std::string& scene_text) {
  Impl& m = *impl_;
  guarded(m.path, [&] {
    m.update([&] {
      Handle parameters = open_group(m.file.get(), "/parameters");
      write_run_parameters(parameters.get(), params, scene_text);
      m.commit();
    });
  });
}

void TrajectoryWriter::flush() {
  Impl& m = *impl_;
  guarded(m.path, [&] { m.update([&] { m.commit(); }); });
}

void TrajectoryWriter::close() {
  if (!impl_) return;
  Impl& m = *impl_;
  guarded(m.path, [&] { m.close(); });
}

std::int64_t TrajectoryWriter::frames() const {
  return impl_->frames;
}

std::optional<Checkpoint> TrajectoryWriter::checkpoint() const {
  Impl& m = *impl_;
  return guarded(m.path, [&] {
    if (!m.file.valid()) throw TrajectoryError("trajectory already closed");
    return read_checkpoint_group(
        m.file.get(), run_shape(m.file.get(), m.fiber_lengths, static_cast<hsize_t>(m.frames)));
  });
}

const std::string& TrajectoryWriter::path() const {
  return impl_->path;
}

void write_analysis(const std::string& path, const AnalysisRecord& record) {
  guarded(path, [&] {
    journaled_file::recover(path);
    Handle fapl(journaled_file::access_plist());
    Handle file = own(H5Fopen(path.c_str(), H5F_ACC_RDWR, fapl.get()), "opening for writing");
    try {
      write_analysis_group(file.get(), record);
      check(H5Fflush(file.get(), H5F_SCOPE_GLOBAL), "flushing");
      journaled_file::commit(file.get());
    } catch (...) {
      journaled_file::discard_on_close(file.get());  // back to the file as it was
      throw;
    }
    check(H5Fclose(file.release()), "closing");
  });
}

// -----------------------------------------------------------------------------------------------
// Reader.

// Limits of what a frame may hold (read_frame).
constexpr double kMaxPositionOverSide = 1e3;
constexpr double kUnitQuaternionTolerance = 1e-6;

struct TrajectoryReader::Impl {
  std::string path;
  Handle file;
  int segments = 0;
  int segments_per_fiber = 0;      // 0: fibers of different lengths
  std::vector<int> fiber_lengths;  // segments of each fiber
  int fibers = 0;
  double box_side = 0.0;
  double shear_rate = 1.0;  // of the Lees-Edwards box [gammadot]
  std::vector<std::int32_t> fiber_index;
  Handle position, orientation, offset, floc_id;  // value datasets
  std::vector<std::int64_t> steps;                // per frame
  std::vector<double> times;                      // per frame [strain]
  std::vector<std::int64_t> floc_steps;           // per floc_id entry
};

TrajectoryReader::TrajectoryReader(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
TrajectoryReader::TrajectoryReader(TrajectoryReader&&) noexcept = default;
TrajectoryReader& TrajectoryReader::operator=(TrajectoryReader&&) noexcept = default;
TrajectoryReader::~TrajectoryReader() = default;

TrajectoryReader TrajectoryReader::open(const std::string& path) {
  return guarded_read(path, [&] {
    journaled_file::recover(path);
    auto m = std::make_unique<Impl>();
    m->path = path;
    m->file = own(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), "opening");
    const hid_t f = m->file.get();
    if (!exists(f, "/h5md") || !exists(f, kPosition)) {
      throw TrajectoryError("not a flocsim H5MD trajectory (no /h5md or " + std::string(kPosition) +
                            ")");
    }
    const Layout layout = read_layout(f);
    m->segments_per_fiber = layout.segments_per_fiber;
    m->fiber_lengths = layout.fiber_lengths;
    m->segments = layout.segments;
    m->fibers = layout.fibers;
    m->box_side = layout.box_side;
    m->fiber_index = layout.fiber_index;
    Handle parameters = open_group(f, "/parameters");
    if (check(H5Aexists(parameters.get(), "shear_rate"), "/parameters") > 0) {
      m->shear_rate = read_double_attribute(parameters.get(), "shear_rate", "/parameters");
      if (!std::isfinite(m->shear_rate))
        bad_file(fmt::format("/parameters: shear_rate = {}", m->shear_rate));
    }

    // Every per-frame series has one entry per frame of the shape the layout gives, checked
    // before any is read: a reader trusting the file would read past its buffers.
    const auto open_value = [&](const std::string& group_path) {
      return own(H5Dopen2(f, (group_path + "/value").c_str(), H5P_DEFAULT), group_path + "/value");
    };
    const auto n = static_cast<hsize_t>(m->segments);
    const auto n_fib = static_cast<hsize_t>(m->fibers);
    Handle steps = own(H5Dopen2(f, (std::string(kPosition) + "/step").c_str(), H5P_DEFAULT),
                       std::string(kPosition) + "/step");
    const std::vector<hsize_t> step_dims =
        stored_dims(steps.get(), std::string(kPosition) + "/step");
    if (step_dims.size() != 1) bad_file(std::string(kPosition) + "/step is not a list");
    const hsize_t frames = step_dims[0];
    const std::string segments_text = fmt::format("{} frames of {} segments", frames, n);
    const std::string frames_text = fmt::format("{} frames", frames);
    const std::string fibers_text = fmt::format("{} frames of {} fibers", frames, n_fib);
    std::vector<std::tuple<const char*, std::vector<hsize_t>, const std::string*>> per_frame = {
        {kPosition, {frames, n, 3}, &segments_text},
        {kOrientation, {frames, n, 4}, &segments_text},
        {kLeesEdwardsOffset, {frames}, &frames_text}};
    if (layout.edges_per_frame) {
      per_frame.emplace_back(kBoxEdges, std::vector<hsize_t>{frames, 3, 3}, &frames_text);
      per_frame.emplace_back(kFiberPosition, std::vector<hsize_t>{frames, n_fib, 3}, &fibers_text);
    }
    for (const auto& [group_path, shape, why] : per_frame) {
      const std::string g = group_path;
      Handle value = open_value(g);
      expect_dims(value.get(), shape, g + "/value", *why);
      for (const char* name : {"/step", "/time"}) {
        Handle d = own(H5Dopen2(f, (g + name).c_str(), H5P_DEFAULT), g + name);
        expect_dims(d.get(), {frames}, g + name, fmt::format("{} frames", frames));
      }
    }
    m->position = open_value(kPosition);
    m->orientation = open_value(kOrientation);
    m->offset = open_value(kLeesEdwardsOffset);
    m->steps = read_all<std::int64_t>(steps.get(), H5T_NATIVE_INT64, std::string(kPosition) + "/step");
    m->times = read_all<double>(f, std::string(kPosition) + "/time", H5T_NATIVE_DOUBLE);
    for (hsize_t k = 0; k < frames; ++k) {
      if (!std::isfinite(m->times[k]) || (k > 0 && m->steps[k] <= m->steps[k - 1]))
        bad_file(fmt::format("{}: frame {} at step {}, strain {}: steps must increase and "
                             "strains be finite", kPosition, k, m->steps[k], m->times[k]));
    }
    if (exists(f, kFlocId)) {
      m->floc_id = open_value(kFlocId);
      const std::string g = kFlocId;
      const std::vector<hsize_t> dims = stored_dims(m->floc_id.get(), g + "/value");
      if (dims.size() != 2 || dims[1] != n_fib || dims[0] > frames)
        bad_file(fmt::format("{}/value has shape {}; it needs at most {} frames of {} fibers", g,
                             dims_text(dims), frames, n_fib));
      Handle d = own(H5Dopen2(f, (g + "/step").c_str(), H5P_DEFAULT), g + "/step");
      expect_dims(d.get(), {dims[0]}, g + "/step", "one step per entry");
      m->floc_steps = read_all<std::int64_t>(d.get(), H5T_NATIVE_INT64, g + "/step");
      if (!std::is_sorted(m->floc_steps.begin(), m->floc_steps.end()))
        bad_file(g + "/step: steps must increase");
    }
    return TrajectoryReader(std::move(m));
  });
}

std::int64_t TrajectoryReader::frames() const {
  return static_cast<std::int64_t>(impl_->steps.size());
}
int TrajectoryReader::segments() const {
  return impl_->segments;
}
int TrajectoryReader::segments_per_fiber() const {
  return impl_->segments_per_fiber;
}
int TrajectoryReader::fibers() const {
  return impl_->fibers;
}
const std::vector<int>& TrajectoryReader::fiber_lengths() const {
  return impl_->fiber_lengths;
}
double TrajectoryReader::box_side() const {
  return impl_->box_side;
}
const std::vector<std::int32_t>& TrajectoryReader::fiber_index() const {
  return impl_->fiber_index;
}

Frame TrajectoryReader::read_frame(std::int64_t k) const {
  const Impl& m = *impl_;
  return guarded_read(m.path, [&] {
    if (k < 0 || k >= frames()) {
      throw TrajectoryError(fmt::format("no frame {} (the trajectory has {})", k, frames()));
    }
    const auto index = static_cast<hsize_t>(k);
    const auto n = static_cast<hsize_t>(m.segments);
    Frame frame;
    frame.step = m.steps[index];
    frame.strain = m.times[index];
    std::vector<double> buffer(3 * n);
    read_entry(m.position.get(), index, {n, 3}, H5T_NATIVE_DOUBLE, buffer.data(), kPosition);
    frame.r = positions_from(buffer);
    buffer.resize(4 * n);
    read_entry(m.orientation.get(), index, {n, 4}, H5T_NATIVE_DOUBLE, buffer.data(), kOrientation);
    frame.q = quaternions_from_wxyz(buffer);
    frame.box.side = m.box_side;
    frame.box.shear_rate = m.shear_rate;
    read_entry(m.offset.get(), index, {}, H5T_NATIVE_DOUBLE, &frame.box.offset,
               kLeesEdwardsOffset);
    if (!std::isfinite(frame.box.offset))
      bad_file(fmt::format("{}: frame {} has offset {}", kLeesEdwardsOffset, k, frame.box.offset));
    // Fibers are kept whole with their centres in the box: a segment far outside it, or a
    // rotation that is not one, is damage (and would overflow the cell indices of a search).
    const double reach = kMaxPositionOverSide * m.box_side;
    for (std::size_t i = 0; i < frame.r.size(); ++i) {
      if (!(frame.r[i].cwiseAbs().maxCoeff() <= reach))
        bad_file(fmt::format("{}: frame {}, segment {} at ({}, {}, {}) b, beyond {} box sides",
                             kPosition, k, i, frame.r[i].x(), frame.r[i].y(), frame.r[i].z(),
                             kMaxPositionOverSide));
      if (!(std::abs(frame.q[i].norm() - 1.0) <= kUnitQuaternionTolerance))
        bad_file(fmt::format("{}: frame {}, segment {}: |q| = {}, not a unit quaternion",
                             kOrientation, k, i, frame.q[i].norm()));
    }
    const auto it = std::lower_bound(m.floc_steps.begin(), m.floc_steps.end(), frame.step);
    if (it != m.floc_steps.end() && *it == frame.step) {
      frame.floc_id.resize(static_cast<std::size_t>(m.fibers));
      read_entry(m.floc_id.get(), static_cast<hsize_t>(it - m.floc_steps.begin()),
                 {static_cast<hsize_t>(m.fibers)}, H5T_NATIVE_INT32, frame.floc_id.data(), kFlocId);
    }
    return frame;
  });
}

State TrajectoryReader::read_state(std::int64_t k) const {
  Frame frame = read_frame(k);
  State s;
  s.set_fiber_lengths(impl_->fiber_lengths);
  s.r = std::move(frame.r);
  s.q = std::move(frame.q);
  s.strain = frame.strain;
  s.step = frame.step;
  return s;
}

std::string TrajectoryReader::scene_text() const {
  const Impl& m = *impl_;
  return guarded_read(m.path, [&] {
    Handle parameters = open_group(m.file.get(), "/parameters");
    const AttributeValue v = read_attribute(parameters.get(), "scene", "/parameters");
    if (const auto* s = std::get_if<std::string>(&v)) return *s;
    throw TrajectoryError("/parameters: attribute scene is not text");
  });
}

std::map<std::string, AttributeValue> TrajectoryReader::parameters() const {
  const Impl& m = *impl_;
  return guarded_read(m.path, [&] {
    Handle parameters = open_group(m.file.get(), "/parameters");
    auto all = read_attributes(parameters.get());
    all.erase("scene");
    return all;
  });
}

std::vector<std::string> TrajectoryReader::observable_names() const {
  const Impl& m = *impl_;
  return guarded_read(m.path, [&] {
    Handle observables = open_group(m.file.get(), kObservables);
    return link_names(observables.get());
  });
}

Series TrajectoryReader::read_observable(const std::string& name) const {
  return read_series(std::string(kObservables) + "/" + name);
}

Series TrajectoryReader::read_series(const std::string& group_path) const {
  const Impl& m = *impl_;
  return guarded_read(m.path, [&] { return flocsim::read_series(m.file.get(), group_path); });
}

std::optional<Checkpoint> TrajectoryReader::read_checkpoint() const {
  const Impl& m = *impl_;
  return guarded_read(m.path, [&] {
    return read_checkpoint_group(
        m.file.get(), run_shape(m.file.get(), m.fiber_lengths, m.steps.size()));
  });
}

std::optional<AnalysisRecord> TrajectoryReader::read_analysis() const {
  const Impl& m = *impl_;
  return guarded_read(m.path, [&] { return read_analysis_group(m.file.get()); });
}

}  // namespace flocsim
