# granmix::dem — the 2D Lees–Edwards shear-cell DEM (DESIGN.md §1). Never links PETSc or SUNDIALS.
granmix_add_library(dem
  parameters.cpp
  packing.cpp
  neighbor_list.cpp
  shear_cell.cpp
  integrator.cpp
  shear_run.cpp
  parameters_json.cpp
  correlator.cpp
  diffusion_analysis.cpp
  diffusion_observer.cpp
  mixing_observer.cpp
  profile_observer.cpp
  local_diffusion_observer.cpp)
target_link_libraries(granmix_dem PUBLIC granmix::common OpenMP::OpenMP_CXX nlohmann_json::nlohmann_json PRIVATE fmt::fmt)
# The integrator without fused multiply-adds (integrator.hpp says why): each grain's update then rounds
# the same wherever the thread blocks put it in a loop.
set_source_files_properties(integrator.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
