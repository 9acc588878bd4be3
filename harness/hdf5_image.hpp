// HDF5 files are built in memory and reach the disk only through write_file_atomic.
//
// Why: when HDF5 itself writes a file and the disk fills (or RLIMIT_FSIZE stops it), the failed
// flush leaves the library holding a half-closed file that it tries to close again at exit, and
// the process died there with SIGSEGV; HDF5 also opens by path, so it could not honour O_NOFOLLOW.
// With the core driver and no backing store the library never touches the disk: the finished
// image is taken with H5Fget_file_image and written like any other file (exclusive temp name,
// no links followed, fsync, rename), so a full disk is one clean IoError and nothing is left
// behind. (The default, earliest file format: an image of a 1.8-format file taken before close
// has a stale superblock checksum in HDF5 1.10.)
#pragma once
#include <H5Cpp.h>

#include <string>

namespace hb {

class Hdf5Image {
 public:
  Hdf5Image();
  Hdf5Image(const Hdf5Image&) = delete;
  Hdf5Image& operator=(const Hdf5Image&) = delete;
  H5::H5File& file() { return file_; }
  // Flushes and returns the file's bytes; the file stays open.
  std::string bytes();

 private:
  H5::H5File file_;
};

// bytes() of `image`, written to `path` atomically; throws IoError naming `what` and the path.
void write_hdf5_image(Hdf5Image& image, const std::string& path);

}  // namespace hb
