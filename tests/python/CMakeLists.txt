# pytest suites of the granmix Python package, one CTest test per file so that ctest -j runs them side by
# side. They import the package from the build tree and run the CLI built beside it.
set(granmix_python_tests test_closure test_errors test_heterogeneous test_mixing test_runs)
foreach(name ${granmix_python_tests})
  add_test(NAME python_${name}
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/${name}.py)
  set_tests_properties(python_${name} PROPERTIES TIMEOUT 600 ENVIRONMENT
    "PYTHONPATH=${GRANMIX_PYTHON_BUILD_DIR};PYTHONDONTWRITEBYTECODE=1;GRANMIX_EXECUTABLE=$<TARGET_FILE:granmix>;FAKE_SHEAR_EXECUTABLE=$<TARGET_FILE:fake_shear>;GRANMIX_SOURCE_DIR=${PROJECT_SOURCE_DIR};OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
endforeach()
