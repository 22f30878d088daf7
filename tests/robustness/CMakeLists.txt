# Robustness promises of issue 7 (docs/robustness.md), end to end through the granmix executable.
set(dir ${CMAKE_CURRENT_SOURCE_DIR})
add_test(NAME robustness_bad_inputs
         COMMAND bash ${dir}/bad_inputs.sh $<TARGET_FILE:granmix> --check-doc ${PROJECT_SOURCE_DIR}/docs/robustness.md)
foreach(mode sigkill sigint sigterm)
  add_test(NAME robustness_shear_${mode} COMMAND bash ${dir}/shear_interrupts.sh $<TARGET_FILE:granmix> ${mode})
endforeach()
add_test(NAME robustness_calibrate_kill_rerun
         COMMAND bash ${dir}/calibrate_kill_rerun.sh $<TARGET_FILE:granmix> $<TARGET_FILE:fake_shear>)
# 12 random single-byte flips of a checkpoint per run (checksummed HDF5: 0 crashes in 90 flips by hand).
add_test(NAME robustness_corrupted_files COMMAND bash ${dir}/corrupted_files.sh $<TARGET_FILE:granmix>)
set_tests_properties(robustness_corrupted_files PROPERTIES ENVIRONMENT GRANMIX_FLIPS=12)
set_tests_properties(robustness_bad_inputs robustness_shear_sigkill robustness_shear_sigint robustness_shear_sigterm
                     robustness_calibrate_kill_rerun robustness_corrupted_files PROPERTIES TIMEOUT 300)
