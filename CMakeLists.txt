# ironfit: magnetometer calibration by nonlinear least squares.
#
# One library per layer, linked bottom-up so that a lower layer cannot use a higher one:
#   common (status, UTF-8, limits, parallelism, outcomes, atomic files)
#     <- sensors (raw counts -> uT), solver (mathematics, no files)
#     <- io (file formats) <- report (what people and firmware read)
#     <- pipeline (what a command does) <- service (HTTP, storage) <- tools (thin commands)
# tests/layering_test.sh also checks the #include lines, which linking alone cannot see.
cmake_minimum_required(VERSION 3.18)
project(ironfit VERSION 0.6.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
add_compile_options(-Wall -Wextra -Wpedantic)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)
find_package(gflags REQUIRED)
find_package(glog REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Threads REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(ZLIB REQUIRED)
find_package(fmt 9 REQUIRED)
# GeographicLib evaluates the World Magnetic Model (io/field_model.cc); Debian ships only its
# find module, outside CMake's default module path.
list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
find_package(GeographicLib REQUIRED)

add_compile_definitions(IRONFIT_VERSION="${PROJECT_VERSION}")
# The layers' static libraries also go into the shared libironfit (library/), so their code is
# position-independent; on x86-64 that costs nothing measurable in the fit.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
include(GNUInstallDirs)

add_subdirectory(common)
add_subdirectory(sensors)
add_subdirectory(solver)
add_subdirectory(io)
add_subdirectory(data)  # the bundled magnetic model, a dependency of ironfit_io
add_subdirectory(report)
add_subdirectory(pipeline)
add_subdirectory(service)
add_subdirectory(tools)
add_subdirectory(library)  # the public C++ interface: libironfit, include/ironfit/ironfit.h


option(IRONFIT_BUILD_TESTS "Build the test suite and benchmarks" ON)
if(IRONFIT_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  find_package(benchmark REQUIRED)
  add_subdirectory(tests)
endif()

# After the tests, whose switch they read: the Python bindings of the public interface
# (pybind11, NumPy), python/.
option(IRONFIT_PYTHON "Build the Python module (needs pybind11-dev, python3-dev, python3-numpy)" ON)
if(IRONFIT_PYTHON)
  add_subdirectory(python)
endif()
# Installed files only the package needs (man page, completion, systemd unit) and CPack's
# Debian package: packaging/.
add_subdirectory(packaging)

# libFuzzer targets, with clang in a sanitized build (tests/sanitize.sh).
option(IRONFIT_FUZZ "Build the fuzz targets in fuzz/ (clang, sanitized build)" OFF)
if(IRONFIT_FUZZ)
  add_subdirectory(fuzz)
endif()
