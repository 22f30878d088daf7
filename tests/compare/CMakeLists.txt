granmix_add_test(test_compare LIBS granmix::compare GTest::gtest_main SOURCES test_mixing_growth.cpp test_mixing_comparison.cpp)
# GCC 12 at -O3 warns inside libstdc++'s std::binomial_distribution (random.tcc) about variables it
# does initialise: a known false positive, not in granmix code.
set_source_files_properties(test_mixing_growth.cpp test_mixing_comparison.cpp PROPERTIES COMPILE_OPTIONS
                            $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
