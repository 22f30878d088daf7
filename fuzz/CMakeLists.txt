# libFuzzer targets (GRANMIX_FUZZ=ON, clang only): the shear TOML config → parameters path and the
# closure-file parser, built with AddressSanitizer + UndefinedBehaviorSanitizer. Seed inputs are in
# fuzz/corpus/<target>/; scripts/fuzz.sh runs each for a bounded time. See docs/robustness.md.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "GRANMIX_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
endif()
set(granmix_fuzz_flags -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)

add_executable(fuzz_shear_config fuzz_shear_config.cpp)
target_include_directories(fuzz_shear_config PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(fuzz_shear_config PRIVATE granmix::dem fmt::fmt nlohmann_json::nlohmann_json)

add_executable(fuzz_closure_file fuzz_closure_file.cpp)
target_include_directories(fuzz_closure_file PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(fuzz_closure_file PRIVATE granmix::closure)

foreach(target fuzz_shear_config fuzz_closure_file)
  target_compile_options(${target} PRIVATE ${granmix_fuzz_flags})
  target_link_options(${target} PRIVATE ${granmix_fuzz_flags})
endforeach()
