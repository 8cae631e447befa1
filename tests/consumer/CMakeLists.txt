# A project of its own, built against an installed ironfit (tests/install_test.sh) as a user's
# would be: find_package(ironfit) and the target ironfit::ironfit, nothing from ironfit's tree.
cmake_minimum_required(VERSION 3.18)
project(ironfit_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(ironfit 0.6 REQUIRED)
add_executable(consumer consumer.cc)
target_link_libraries(consumer PRIVATE ironfit::ironfit)
# docs/library.md's program, which must build and run as the page shows it.
add_executable(calibrate ${IRONFIT_EXAMPLE})
target_link_libraries(calibrate PRIVATE ironfit::ironfit)
