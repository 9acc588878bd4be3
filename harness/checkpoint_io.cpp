#include "harness/checkpoint_io.hpp"

#include <H5Cpp.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <vector>

#include "harness/hdf5_image.hpp"
#include "problems/vocabulary/errors.hpp"

namespace hb {

namespace {

constexpr const char* kFormat = "hydrobench-checkpoint";
constexpr std::int32_t kVersion = 1;

std::uint64_t fnv1a(const void* data, std::size_t n, std::uint64_t h = 14695981039346656037ull) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 1099511628211ull;
  }
  return h;
}

std::uint64_t checksum(const std::string& key, const void* data, std::size_t bytes) {
  std::uint64_t h = fnv1a(key.data(), key.size());
  const std::uint64_t len = key.size();
  h = fnv1a(&len, sizeof len, h);  // separates key from data
  return fnv1a(data, bytes, h);
}

std::string escape_name(const std::string& key) {
  if (key.empty()) return "%";
  std::string r;
  for (char c : key) {
    if (c == '%')
      r += "%25";
    else if (c == '/')
      r += "%2F";
    else
      r += c;
  }
  if (r == "." || r == "..") r = r == "." ? "%2E" : "%2E%2E";
  return r;
}

H5::StrType vlen_string() {
  H5::StrType t(H5::PredType::C_S1, H5T_VARIABLE);
  t.setCset(H5T_CSET_UTF8);
  return t;
}

void write_entry(H5::Group& g, const std::string& key, const void* data, std::size_t count, std::size_t elem,
                 const H5::PredType& file_type, const H5::PredType& mem_type) {
  const hsize_t n = count;
  H5::DataSpace sp(1, &n);
  auto ds = g.createDataSet(escape_name(key), file_type, sp);
  if (count > 0) ds.write(data, mem_type);
  const auto st = vlen_string();
  ds.createAttribute("key", st, H5::DataSpace(H5S_SCALAR)).write(st, key);
  const std::uint64_t h = checksum(key, data, count * elem);
  ds.createAttribute("fnv1a64", H5::PredType::STD_U64LE, H5::DataSpace(H5S_SCALAR))
      .write(H5::PredType::NATIVE_UINT64, &h);
}

struct EntryReader {
  const std::string& path;

  H5::Group open_group(H5::H5File& f, const char* gname) {
    try {
      return f.openGroup(gname);
    } catch (const H5::Exception&) {
      throw ConfigError(path, gname, std::string("group /") + gname + " of a hydrobench checkpoint");
    }
  }

  template <class T>
  void read_group(H5::H5File& f, const char* gname, const H5::PredType& mem_type,
                  const std::function<void(const std::string&, std::vector<T>)>& put) {
    H5::Group g = open_group(f, gname);
    const hsize_t n = g.getNumObjs();
    for (hsize_t i = 0; i < n; ++i) {
      const std::string name = g.getObjnameByIdx(i);
      const std::string where = std::string(gname) + "/" + name;
      std::string key;
      std::vector<T> v;
      std::uint64_t stored = 0;
      try {
        auto ds = g.openDataSet(name);
        if (ds.getSpace().getSimpleExtentNdims() != 1) throw ConfigError(path, where, "a 1-D dataset");
        if (!ds.attrExists("key") || !ds.attrExists("fnv1a64"))
          throw ConfigError(path, where, "attributes key and fnv1a64");
        auto ka = ds.openAttribute("key");
        ka.read(ka.getStrType(), key);
        ds.openAttribute("fnv1a64").read(H5::PredType::NATIVE_UINT64, &stored);
        v.resize((std::size_t)ds.getSpace().getSimpleExtentNpoints());
        if (!v.empty()) ds.read(v.data(), mem_type);
      } catch (const H5::Exception& e) {
        throw ConfigError(path, where, "a readable checkpoint entry (" + e.getDetailMsg() + ")");
      }
      if (checksum(key, v.data(), v.size() * sizeof(T)) != stored)
        throw ConfigError(path, where, "data matching its fnv1a64 checksum (the file is corrupted)");
      put(key, std::move(v));
    }
  }
};

H5::H5File open_file(const std::string& path) {
  try {
    return H5::H5File(path, H5F_ACC_RDONLY);
  } catch (const H5::Exception& e) {
    throw ConfigError(path, "",
                      "an HDF5 hydrobench checkpoint (the file cannot be opened as HDF5: " + e.getDetailMsg() + ")");
  }
}

}  // namespace

void write_checkpoint(const std::string& path, const Checkpoint& c) {
  H5::Exception::dontPrint();
  try {
    Hdf5Image image;  // built in memory, written atomically (hdf5_image.hpp)
    H5::H5File& f = image.file();
    const auto st = vlen_string();
    f.createAttribute("format", st, H5::DataSpace(H5S_SCALAR)).write(st, std::string(kFormat));
    f.createAttribute("version", H5::PredType::STD_I32LE, H5::DataSpace(H5S_SCALAR))
        .write(H5::PredType::NATIVE_INT32, &kVersion);
    {
      H5::Group g = f.createGroup("reals");
      for (const auto& [k, v] : c.all_reals())
        write_entry(g, k, v.data(), v.size(), sizeof(double), H5::PredType::IEEE_F64LE, H5::PredType::NATIVE_DOUBLE);
    }
    {
      H5::Group g = f.createGroup("ints");
      for (const auto& [k, v] : c.all_ints())
        write_entry(g, k, v.data(), v.size(), sizeof(std::int64_t), H5::PredType::STD_I64LE,
                    H5::PredType::NATIVE_INT64);
    }
    {
      H5::Group g = f.createGroup("strings");
      for (const auto& [k, v] : c.all_strings())
        write_entry(g, k, v.data(), v.size(), 1, H5::PredType::STD_U8LE, H5::PredType::NATIVE_UINT8);
    }
    write_hdf5_image(image, path);
  } catch (const H5::Exception& e) {
    throw IoError("cannot write checkpoint " + path + ": " + e.getDetailMsg());
  }
}

namespace {

Checkpoint read_checkpoint_file(const std::string& path);

}  // namespace

// A damaged file can make any HDF5 call throw (H5::Exception is not a std::exception: escaping,
// it ended the process in std::terminate): all of them become the ConfigError of a bad input.
Checkpoint read_checkpoint(const std::string& path) {
  try {
    return read_checkpoint_file(path);
  } catch (const H5::Exception& e) {
    throw ConfigError(path, "", "a readable hydrobench checkpoint (" + e.getDetailMsg() + ")");
  }
}

namespace {

Checkpoint read_checkpoint_file(const std::string& path) {
  H5::Exception::dontPrint();
  if (!std::filesystem::exists(path)) throw ConfigError(path, "", "an existing checkpoint file (file not found)");
  H5::H5File f = open_file(path);
  try {
    if (!f.attrExists("format"))
      throw ConfigError(path, "format", "\"" + std::string(kFormat) + "\" (not a checkpoint)");
    std::string fmt;
    auto a = f.openAttribute("format");
    a.read(a.getStrType(), fmt);
    if (fmt != kFormat) throw ConfigError(path, "format", "\"" + std::string(kFormat) + "\", found \"" + fmt + "\"");
    std::int32_t ver = 0;
    if (!f.attrExists("version")) throw ConfigError(path, "version", "checkpoint format version attribute");
    f.openAttribute("version").read(H5::PredType::NATIVE_INT32, &ver);
    if (ver != kVersion)
      throw ConfigError(path, "version", std::to_string(kVersion) + ", found " + std::to_string(ver));
  } catch (const H5::Exception& e) {
    throw ConfigError(path, "format", "a readable checkpoint header (" + e.getDetailMsg() + ")");
  }
  Checkpoint c;
  c.file = path;
  EntryReader r{path};
  r.read_group<double>(f, "reals", H5::PredType::NATIVE_DOUBLE,
                       [&](const std::string& k, std::vector<double> v) { c.put(k, std::move(v)); });
  r.read_group<std::int64_t>(f, "ints", H5::PredType::NATIVE_INT64,
                             [&](const std::string& k, std::vector<std::int64_t> v) { c.put(k, std::move(v)); });
  r.read_group<std::uint8_t>(
      f, "strings", H5::PredType::NATIVE_UINT8,
      [&](const std::string& k, std::vector<std::uint8_t> v) { c.put_string(k, std::string(v.begin(), v.end())); });
  return c;
}

}  // namespace

}  // namespace hb
