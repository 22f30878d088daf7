#include "continuum/petsc_session.hpp"

#include <petscsys.h>

#include <stdexcept>

#include "common/mpi_launch.hpp"

namespace granmix::continuum {

PetscSession::PetscSession(const std::vector<std::string>& options) {
  storage_.push_back("granmix");
  storage_.insert(storage_.end(), options.begin(), options.end());
  for (auto& argument : storage_) arguments_.push_back(argument.data());
  arguments_.push_back(nullptr);
  int argc = static_cast<int>(storage_.size());
  char** argv = arguments_.data();
  common::prefer_singleton_mpi_defaults();
  if (PetscInitialize(&argc, &argv, nullptr, nullptr) != 0)
    throw std::runtime_error("PetscInitialize failed");
}

PetscSession::PetscSession(int* argc, char*** argv) {
  common::prefer_singleton_mpi_defaults();
  if (PetscInitialize(argc, argv, nullptr, nullptr) != 0) throw std::runtime_error("PetscInitialize failed");
}

PetscSession::~PetscSession() {
  PetscFinalize();
}

int PetscSession::rank() {
  PetscMPIInt rank = 0;
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  return rank;
}

int PetscSession::size() {
  PetscMPIInt size = 1;
  MPI_Comm_size(PETSC_COMM_WORLD, &size);
  return size;
}

}  // namespace granmix::continuum
