#pragma once
// Internal (includes PETSc): assembly of a Newton matrix a·J + b·I from TransportOperator::jacobian
// entries through PETSc's COO interface. The sparsity pattern depends only on the Lees–Edwards stencil
// (which source cells the remapped ghosts overlap), so it is set again only when that changes; between
// changes the values are replaced in place and LU refactorisations reuse the symbolic factorisation.
#include <petscmat.h>

#include <cstdint>
#include <vector>

#include "continuum/transport_operator.hpp"

namespace granmix::continuum::detail {

class NewtonMatrix {
 public:
  // `pattern_key` identifies the sparsity pattern of `entries` (equal keys, equal patterns); it must
  // be the same on every rank of the matrix's communicator, since resetting the pattern is collective.
  // Diagonal entries for the owned rows [first_row_index, end_row_index) carry the b·I term.
  PetscErrorCode assemble(Mat matrix, const std::vector<MatrixEntry>& entries, std::int64_t pattern_key,
                          PetscInt first_row_index, PetscInt end_row_index, double jacobian_scale,
                          double identity_scale);

 private:
  std::int64_t pattern_key_ = -1;
  std::vector<PetscScalar> values_;
};

// The pattern key of the operator's Jacobian at `time`: the remap stencil of the sheared boundary.
std::int64_t jacobian_pattern_key(const TransportOperator& op, double time);

}  // namespace granmix::continuum::detail
