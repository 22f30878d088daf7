#include "continuum/detail/newton_matrix.hpp"

#include "continuum/shear_remap.hpp"

namespace granmix::continuum::detail {

std::int64_t jacobian_pattern_key(const TransportOperator& op, double time) {
  const auto& problem = op.problem();
  if (problem.y_boundary != YBoundary::lees_edwards || problem.grid.nx == 1) return 0;
  const auto stencil = remap_stencil(problem.lees_edwards_offset(time), problem.grid.dx(), problem.grid.nx);
  return 1 + 2 * static_cast<std::int64_t>(stencil.whole_cells) + (stencil.fraction > 0.0 ? 1 : 0);
}

PetscErrorCode NewtonMatrix::assemble(Mat matrix, const std::vector<MatrixEntry>& entries, std::int64_t pattern_key,
                                      PetscInt first_row_index, PetscInt end_row_index, double jacobian_scale,
                                      double identity_scale) {
  PetscFunctionBeginUser;
  const std::size_t owned = static_cast<std::size_t>(end_row_index - first_row_index);
  if (pattern_key != pattern_key_) {
    std::vector<PetscInt> rows, columns;
    rows.reserve(entries.size() + owned);
    columns.reserve(entries.size() + owned);
    for (const auto& entry : entries) {
      rows.push_back(static_cast<PetscInt>(entry.row));
      columns.push_back(static_cast<PetscInt>(entry.column));
    }
    for (PetscInt row = first_row_index; row < end_row_index; ++row) {
      rows.push_back(row);
      columns.push_back(row);
    }
    PetscCall(MatSetPreallocationCOO(matrix, static_cast<PetscCount>(rows.size()), rows.data(), columns.data()));
    pattern_key_ = pattern_key;
  }
  values_.resize(entries.size() + owned);
  for (std::size_t k = 0; k < entries.size(); ++k) values_[k] = jacobian_scale * entries[k].value;
  std::fill(values_.begin() + static_cast<std::ptrdiff_t>(entries.size()), values_.end(), identity_scale);
  PetscCall(MatSetValuesCOO(matrix, values_.data(), INSERT_VALUES));
  PetscFunctionReturn(0);
}

}  // namespace granmix::continuum::detail
