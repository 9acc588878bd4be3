#include "harness/process_memory.hpp"

#include <climits>  // also defines __GLIBC__ (through features.h), which the #if below reads

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace hb {

void keep_freed_memory() {
#if defined(__GLIBC__)
  // the same arrays are live at the peak, so the peak resident size hardly moves
  mallopt(M_MMAP_MAX, 0);
  mallopt(M_TRIM_THRESHOLD, INT_MAX);
#endif
}

}  // namespace hb
