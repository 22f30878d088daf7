#pragma once
// RAII ownership of PetscInitialize/PetscFinalize (and MPI, if PETSc started it). Only the `granmix mix`
// command and the continuum tests create one; the rest of the binary never starts PETSc. Arguments
// not consumed by the caller's parser (e.g. -ts_type bdf) are handed to PETSc's options database.
#include <string>
#include <vector>

namespace granmix::continuum {

class PetscSession {
 public:
  // `options`: PETSc command-line options, e.g. {"-ts_type", "bdf"}.
  explicit PetscSession(const std::vector<std::string>& options = {});
  // Passes argc/argv through unchanged (for test mains).
  PetscSession(int* argc, char*** argv);
  ~PetscSession();
  PetscSession(const PetscSession&) = delete;
  PetscSession& operator=(const PetscSession&) = delete;

  static int rank();   // rank in PETSC_COMM_WORLD
  static int size();

 private:
  std::vector<std::string> storage_;
  std::vector<char*> arguments_;
};

}  // namespace granmix::continuum
