#pragma once
// How this process was started, as far as MPI is concerned, and the Open MPI defaults of a process that
// runs alone. Header-only (no MPI include): apps/ and continuum/ both start MPI, each its own way.
#include <cstdlib>

namespace granmix::common {

// True when launched by mpirun (Open MPI sets OMPI_COMM_WORLD_SIZE; PMIx launchers set PMIX_RANK, PMI
// ones PMI_SIZE).
inline bool launched_under_mpi() {
  return std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMIX_RANK") || std::getenv("PMI_SIZE");
}

// Before MPI_Init of a process not started by mpirun (an MPI "singleton"): Open MPI 4.1 would otherwise
// fork a runtime daemon and probe UCX and the network, 0.4 s of the 0.6 s a 1D `granmix mix` took
// (docs/verification-continuum.md#speed). One process needs only the loopback transport. Settings the
// user made (environment or mpirun) win: setenv is called without overwrite, and not at all under mpirun.
inline void prefer_singleton_mpi_defaults() {
  if (launched_under_mpi()) return;
  constexpr int keep_existing = 0;
  setenv("OMPI_MCA_ess_singleton_isolated", "1", keep_existing);  // no orted daemon for one process
  setenv("OMPI_MCA_pml", "ob1", keep_existing);                    // not UCX: nothing to talk to
  setenv("OMPI_MCA_btl", "self", keep_existing);                   // loopback only
}

}  // namespace granmix::common
