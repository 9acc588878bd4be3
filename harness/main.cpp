#include "harness/cli.hpp"
#include "harness/process_memory.hpp"
#include "harness/run_pool.hpp"

int main(int argc, char** argv) {
  hb::keep_freed_memory();  // before the run allocates (harness/process_memory.hpp)
  hb::die_with_parent();  // a sweep's run ends with its sweep (harness/run_pool.hpp)
  return hb::cli_main(argc, argv);
}
