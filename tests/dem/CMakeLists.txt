granmix_add_test(test_dem LIBS granmix::dem GTest::gtest_main
  SOURCES test_contacts.cpp test_neighbor_list.cpp test_shear_cell.cpp test_diffusion.cpp test_parameters.cpp
          test_heterogeneous.cpp)
