# The Python module's tests (python3-pytest), against the CLI: the fast cases
# and, with the slow label, the cases marked slow.
foreach(kind fast slow)
  if(kind STREQUAL fast)
    set(select "not slow")
    set(name python_module_test)
  else()
    set(select "slow")
    set(name python_module_slow_test)
  endif()
  add_test(NAME ${name}
    COMMAND ${AE_PYTHON} -m pytest -q -s -p no:cacheprovider -m ${select}
            ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(${name} PROPERTIES
    LABELS ${kind}
    ENVIRONMENT "PYTHONPATH=${AE_PYTHON_DIR};AE_CLI=$<TARGET_FILE:avatar-eval>;AE_ASSET_DIR=${AE_ASSET_BUILD_DIR}")
endforeach()
