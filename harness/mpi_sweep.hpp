// `mpirun -n K hydrobench sweep ...`: one sweep over K ranks (Open MPI, or any MPI the build found).
// Rank 0 plans, keeps the books and hands out runs largest first as ranks become free; it runs
// runs itself too. Every rank runs one run at a time, as a child process of its own (posix_spawn),
// into the shared --out, exactly as a serial sweep would; a run's --threads T cores come from the
// launcher's binding (mpirun --map-by slot:PE=T --bind-to core, srun --cpus-per-task=T), which the
// child inherits. Nothing here logs in to other machines or starts processes there: the launcher
// does that.
// Ending: a run ends with its rank (HB_PARENT_PID, harness/run_pool.hpp), and a rank whose launcher
// is gone (its parent pid changes) kills its run and exits, so a killed job leaves no run writing;
// `sweep --resume` then carries on from the runs' checkpoints.
#pragma once
#include <memory>

#include "harness/run_pool.hpp"

namespace hb {

// True when this process was started by an MPI launcher (Open MPI's OMPI_COMM_WORLD_SIZE, PMIx's
// PMIX_RANK, PMI's PMI_RANK), read from the environment without initialising MPI.
bool launched_by_mpi();
// This process's rank from the launcher's environment (0 if not launched by MPI).
int launcher_rank();

// MPI_Init / MPI_Finalize. Throws ConfigError (exit 2) if this build has no MPI.
class MpiSession {
 public:
  MpiSession();
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  int rank() const { return rank_; }
  int size() const { return size_; }

 private:
  int rank_ = 0, size_ = 1;
};

// Rank 0's pool: one slot per rank (its own included). Its destructor tells the other ranks to stop.
std::unique_ptr<RunPool> mpi_pool(const MpiSession& mpi);

// Ranks > 0: start what rank 0 sends, report how it ended, until told to stop. Returns the exit code.
int mpi_worker(const MpiSession& mpi);

}  // namespace hb
