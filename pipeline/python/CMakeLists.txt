# The `avatar_eval` Python module (pybind11 and NumPy from Debian), built into
# <build>/python:  PYTHONPATH=<build>/python /usr/bin/python3 -c "import avatar_eval"
# Debian's interpreter unless Python_EXECUTABLE names another.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python COMPONENTS Interpreter Development.Module REQUIRED)
find_package(pybind11 CONFIG REQUIRED)
pybind11_add_module(avatar_eval_python avatar_eval_module.cpp)
set_target_properties(avatar_eval_python PROPERTIES
  OUTPUT_NAME avatar_eval
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
target_link_libraries(avatar_eval_python PRIVATE ae_pipeline ae_warnings)
add_dependencies(avatar_eval_python landmark_schemes)
set(AE_PYTHON_DIR ${PROJECT_BINARY_DIR}/python PARENT_SCOPE)
set(AE_PYTHON ${Python_EXECUTABLE} PARENT_SCOPE)
