# granmix::continuum — finite-volume advection–diffusion of the red concentration (DESIGN.md §3).
# PETSc and SUNDIALS are private: no public header includes them.
granmix_add_library(continuum
  transport_problem.cpp
  shear_remap.cpp
  transport_operator.cpp
  time_integrator.cpp
  petsc_session.cpp
  petsc_integrator.cpp
  newton_matrix.cpp
  sundials_integrator.cpp
  mixing_run.cpp)
target_link_libraries(granmix_continuum
  PUBLIC granmix::closure granmix::common MPI::MPI_CXX
  PRIVATE fmt::fmt PkgConfig::PETSC SUNDIALS::cvode SUNDIALS::arkode SUNDIALS::nvecserial SUNDIALS::sunlinsolspgmr)
