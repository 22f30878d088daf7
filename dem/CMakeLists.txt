# granmix::dem — the 2D Lees–Edwards shear-cell DEM (DESIGN.md §1). Never links PETSc or SUNDIALS.
granmix_add_library(dem
  parameters.cpp
  packing.cpp
  grain_storage.cpp
  particles.cpp
  neighbor_list.cpp
  pair_forces.cpp
  shear_cell.cpp
  integrator.cpp
  tile_plan.cpp
  shear_run.cpp
  parameters_json.cpp
  correlator.cpp
  diffusion_analysis.cpp
  diffusion_observer.cpp
  mixing_observer.cpp
  profile_observer.cpp
  local_diffusion_observer.cpp)
target_link_libraries(granmix_dem PUBLIC granmix::common OpenMP::OpenMP_CXX nlohmann_json::nlohmann_json PRIVATE fmt::fmt)
# The integrator and the pair loop (instantiated in shear_cell.cpp) without fused multiply-adds
# (integrator.hpp says why): each grain's update and each pair's law then round the same wherever the
# thread blocks put them in a loop, in its vector body or its scalar remainder (GCC contracts the two
# differently, and on AVX2 the law's loop vectorises).
set_source_files_properties(integrator.cpp shear_cell.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
