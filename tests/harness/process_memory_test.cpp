// harness/process_memory.hpp: once the policy is set, an array above glibc's mmap threshold comes from
// the heap, and freeing it keeps it for the next array instead of returning it to the kernel.
#include "harness/process_memory.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace {

#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__)
TEST(ProcessMemory, LargeArraysComeFromTheHeapAndStayForReuse) {
  hb::keep_freed_memory();
  constexpr std::size_t kBytes = std::size_t(96) << 20;  // three times glibc's largest mmap threshold
  const std::size_t mapped_before = mallinfo2().hblkhd;
  char* a = static_cast<char*>(std::malloc(kBytes));
  ASSERT_NE(a, nullptr);
  std::memset(a, 1, kBytes);
  EXPECT_EQ(mallinfo2().hblkhd, mapped_before) << "a 96 MB array was given its own mapping";
  std::free(a);
  EXPECT_GE(mallinfo2().fordblks, kBytes) << "the freed array went back to the kernel";
  char* b = static_cast<char*>(std::malloc(kBytes));
  ASSERT_NE(b, nullptr);
  EXPECT_EQ(b, a) << "the next array of the same size did not reuse the freed one";
  std::free(b);
}
#endif

}  // namespace
