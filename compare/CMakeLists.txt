# granmix::compare — the comparison use case above dem/ and continuum/: reads what `granmix shear` and
# `granmix mix` write and compares their mixing-zone growth (D_mix, profiles, Bagnold baselines).
granmix_add_library(compare mixing_growth.cpp mixing_comparison.cpp)
target_link_libraries(granmix_compare PUBLIC granmix::common granmix::closure PRIVATE nlohmann_json::nlohmann_json fmt::fmt)
