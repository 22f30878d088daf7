# End-to-end tests of the granmix executable (shell scripts; the binary is the argument).
foreach(script shear_bad_input shear_kill_resume threads_identical demo_tiny)
  add_test(NAME cli_${script} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/${script}.sh $<TARGET_FILE:granmix>)
  set_tests_properties(cli_${script} PROPERTIES TIMEOUT 600)
endforeach()
