#include "harness/hdf5_image.hpp"

#include <atomic>

#include "harness/atomic_file.hpp"
#include "problems/vocabulary/errors.hpp"

namespace hb {

namespace {

H5::H5File open_in_memory() {
  // The core driver keys open files by name: every image gets its own.
  static std::atomic<unsigned long> counter{0};
  H5::FileAccPropList fapl;
  fapl.setCore(std::size_t(1) << 20, /*backing_store=*/false);
  const std::string name = "hydrobench-image-" + std::to_string(counter.fetch_add(1));
  return H5::H5File(name, H5F_ACC_TRUNC, H5::FileCreatPropList::DEFAULT, fapl);
}

}  // namespace

Hdf5Image::Hdf5Image() : file_(open_in_memory()) {}

std::string Hdf5Image::bytes() {
  file_.flush(H5F_SCOPE_GLOBAL);
  const ssize_t n = H5Fget_file_image(file_.getId(), nullptr, 0);
  if (n < 0) throw H5::FileIException("Hdf5Image::bytes", "H5Fget_file_image failed");
  std::string buf(std::size_t(n), '\0');
  if (H5Fget_file_image(file_.getId(), buf.data(), std::size_t(n)) != n)
    throw H5::FileIException("Hdf5Image::bytes", "H5Fget_file_image failed");
  return buf;
}

void write_hdf5_image(Hdf5Image& image, const std::string& path) { write_file_atomic(path, image.bytes()); }

}  // namespace hb
