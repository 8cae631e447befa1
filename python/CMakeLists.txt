# The Python module `ironfit` (docs/library.md): pybind11 bindings of the public C++ interface,
# linking libironfit (ironfit_library) and using its one header only. Without pybind11,
# Python's headers or NumPy the module is skipped with a message; the rest of the build does not
# need it.

# Debian's python3, whose NumPy (python3-numpy) the module is for, rather than the first python3
# on the PATH (a pyenv one, say, without NumPy). -DPython_EXECUTABLE=... chooses another.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the module is built for")
endif()
# Found here, without REQUIRED, so that pybind11 uses this Python (PYBIND11_FINDPYTHON's mode)
# instead of failing the configure when one is missing.
find_package(Python 3.7 COMPONENTS Interpreter Development.Module NumPy)
if(NOT Python_FOUND)
  set(missing)
  foreach(component Interpreter Development.Module NumPy)
    if(NOT Python_${component}_FOUND)
      list(APPEND missing ${component})
    endif()
  endforeach()
  string(REPLACE ";" ", " missing "${missing}")
  message(STATUS "Python module: skipped, Python's ${missing} not found for "
                 "${Python_EXECUTABLE} (Debian: python3-dev python3-numpy)")
  return()
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.6 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(STATUS "Python module: skipped (needs pybind11-dev)")
  return()
endif()
message(STATUS "Python module: for ${Python_EXECUTABLE} (${Python_VERSION}), "
               "pybind11 ${pybind11_VERSION}")

# NO_EXTRAS: no link-time optimisation, which would redo the module's code generation at every
# link; the fitting runs in libironfit, not here.
pybind11_add_module(ironfit_python MODULE NO_EXTRAS ironfit_module.cc)
target_link_libraries(ironfit_python PRIVATE ironfit_library)
# The module converts arguments and results; the work is libironfit's, built as the build type
# says. At -O1 the module compiles in about half of -O3's time.
target_compile_options(ironfit_python PRIVATE -O1)
set_target_properties(ironfit_python PROPERTIES
  OUTPUT_NAME ironfit
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)

# Installed where the Python it was built for imports it: Debian's dist-packages under /usr,
# and under /usr/local the version's dist-packages that Debian's python3 also searches;
# elsewhere the version's site-packages (PYTHONPATH then names it). -DIRONFIT_PYTHON_INSTALL_DIR
# (relative to the prefix) chooses another.
set(python_version ${Python_VERSION_MAJOR}.${Python_VERSION_MINOR})
if(IRONFIT_PYTHON_INSTALL_DIR)
  set(python_install_dir ${IRONFIT_PYTHON_INSTALL_DIR})
elseif(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(python_install_dir lib/python3/dist-packages)
elseif(CMAKE_INSTALL_PREFIX STREQUAL "/usr/local")
  set(python_install_dir lib/python${python_version}/dist-packages)
else()
  set(python_install_dir lib/python${python_version}/site-packages)
endif()
# The installed module finds libironfit as the dynamic linker finds any library in the
# standard directories (/usr/lib/x86_64-linux-gnu); from another prefix's lib, by an RPATH
# relative to the module. The build tree's RPATH is never installed (CMake's default).
if(NOT "${CMAKE_INSTALL_FULL_LIBDIR}" IN_LIST CMAKE_CXX_IMPLICIT_LINK_DIRECTORIES)
  file(RELATIVE_PATH module_to_libdir ${CMAKE_INSTALL_PREFIX}/${python_install_dir}
       ${CMAKE_INSTALL_FULL_LIBDIR})
  set_target_properties(ironfit_python PROPERTIES INSTALL_RPATH "$ORIGIN/${module_to_libdir}")
endif()
install(TARGETS ironfit_python LIBRARY DESTINATION ${python_install_dir})

if(IRONFIT_BUILD_TESTS)
  # Python's unittest: the module's numbers against `ironfit fit --json` run on the bundled
  # recordings (tests/test_fit_matches_cli.py).
  add_test(NAME python_bindings
    COMMAND ${Python_EXECUTABLE} -m unittest discover -s ${CMAKE_CURRENT_SOURCE_DIR}/tests -v)
  set(python_test_environment
    PYTHONPATH=$<TARGET_FILE_DIR:ironfit_python>
    IRONFIT_BINARY=$<TARGET_FILE:ironfit>
    IRONFIT_SOURCE_DIR=${PROJECT_SOURCE_DIR})
  # No IRONFIT_MAGNETIC_DIR: the module's fits with a location find the model from libironfit's
  # own directory (build/lib/../share), as an installed one does.
  set_tests_properties(python_bindings PROPERTIES
    LABELS package ENVIRONMENT "${python_test_environment}"
    ENVIRONMENT_MODIFICATION IRONFIT_MAGNETIC_DIR=unset:)
endif()
