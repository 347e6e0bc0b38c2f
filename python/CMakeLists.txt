# The Python package `blobcast` (docs/python.md): the extension module _blobcast on the core
# layer, and the package's __init__.py, assembled in BUILD/python/blobcast (the tests import it
# from there) and installed by `pip install .` (pyproject.toml, scikit-build-core).
find_package(Python 3.8 COMPONENTS Interpreter Development.Module REQUIRED)
find_package(pybind11 CONFIG REQUIRED)
pybind11_add_module(_blobcast MODULE blobcast_python.cpp)
target_link_libraries(_blobcast PRIVATE blobcast_core)
set(BLOBCAST_PYTHON_PACKAGE ${CMAKE_BINARY_DIR}/python/blobcast)
set_target_properties(_blobcast PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${BLOBCAST_PYTHON_PACKAGE})
add_custom_command(TARGET _blobcast POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/blobcast/__init__.py
          ${BLOBCAST_PYTHON_PACKAGE}/__init__.py
  # Image.save of formats besides PNG loads OpenEXR's or OpenImageIO's module from the package's folder.
  COMMAND ${CMAKE_COMMAND} -E copy_if_different $<TARGET_FILE:blobcast_oiio_module> ${BLOBCAST_PYTHON_PACKAGE}/
  COMMAND ${CMAKE_COMMAND} -E copy_if_different $<TARGET_FILE:blobcast_exr_module> ${BLOBCAST_PYTHON_PACKAGE}/)
add_dependencies(_blobcast blobcast_oiio_module blobcast_exr_module)
# Only pip install . (pyproject.toml: install.components) installs these, into the wheel.
install(TARGETS _blobcast LIBRARY DESTINATION blobcast COMPONENT python EXCLUDE_FROM_ALL)
install(FILES blobcast/__init__.py DESTINATION blobcast COMPONENT python EXCLUDE_FROM_ALL)
install(TARGETS blobcast_oiio_module blobcast_exr_module LIBRARY DESTINATION blobcast COMPONENT python EXCLUDE_FROM_ALL)

# pytest on the built package, in the virtual environment `make` creates (BUILD/python-venv, with
# Debian's numpy and pytest); without it the test is skipped with a message.
if(BUILD_TESTING)
  set(BLOBCAST_PYTHON_VENV ${CMAKE_BINARY_DIR}/python-venv)
  add_test(NAME python_package
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/run_pytest.sh ${BLOBCAST_PYTHON_VENV} ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python_package PROPERTIES SKIP_RETURN_CODE 77 ENVIRONMENT
    "PYTHONPATH=${CMAKE_BINARY_DIR}/python;BLOBCAST_BINARY=$<TARGET_FILE:blobcast>;BLOBCAST_DEVICE=Portable Computing Language;BLOBCAST_CACHE_DIR=${CMAKE_BINARY_DIR}/kernel-cache;POCL_CACHE_DIR=${CMAKE_BINARY_DIR}/pocl-cache")
endif()
