granmix_add_test(test_dem LIBS granmix::dem GTest::gtest_main
  SOURCES test_contacts.cpp test_neighbor_list.cpp test_shear_cell.cpp test_diffusion.cpp test_parameters.cpp
          test_heterogeneous.cpp test_grain_storage.cpp)
# test_shear_cell.cpp runs the pair loop itself (PairForces.*): compiled like the library's, without
# fused multiply-adds (dem/CMakeLists.txt says why).
set_source_files_properties(test_shear_cell.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
