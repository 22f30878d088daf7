# granmix::closure — the diffusivity law D(I, C) and its calibration (paper eqs 8–10).
# Never links PETSc or SUNDIALS.
granmix_add_library(closure INTERFACE)
target_link_libraries(granmix_closure INTERFACE granmix::common)
