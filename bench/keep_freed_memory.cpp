// The bench's main is Google Benchmark's; its runs take memory as `hydrobench run` does
// (harness/process_memory.hpp), so this sets the policy before main, at static initialisation.
#include "harness/process_memory.hpp"

namespace {
const bool kKept = (hb::keep_freed_memory(), true);
}  // namespace
