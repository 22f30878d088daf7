# granmix::dem — the 2D Lees–Edwards shear-cell DEM (DESIGN.md §1). Never links PETSc or SUNDIALS.
granmix_add_library(dem INTERFACE)
target_link_libraries(granmix_dem INTERFACE granmix::common)
