# Continuum verification suite (DESIGN.md §3). PETSc needs its own main (test_main.cpp).
granmix_add_test(test_continuum LIBS granmix::continuum granmix::closure
  SOURCES test_main.cpp test_remap.cpp test_exact_solutions.cpp test_manufactured.cpp test_conservation.cpp test_diffusivity_law.cpp)
