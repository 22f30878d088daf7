# granmix::closure — the diffusivity law D(I, C) and its calibration (paper eqs 8–10).
# Never links PETSc or SUNDIALS.
granmix_add_library(closure diffusivity_law.cpp
  calibrated_law.cpp cell_size_law.cpp fits.cpp calibration.cpp closure_file.cpp rheology.cpp sweep.cpp)
target_link_libraries(granmix_closure PUBLIC granmix::common PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json fmt::fmt)
# GCC 12 reports -Wmaybe-uninitialized inside its own AVX-512 intrinsics (the `__Y = __Y` idiom of
# _mm256_undefined_pd) when Eigen's reductions are inlined with -march=native; not our code.
set_source_files_properties(fits.cpp rheology.cpp PROPERTIES COMPILE_OPTIONS $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
