cmake_minimum_required(VERSION 3.18)
project(tristereo VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# The layers link into the Python module (a shared object) as well as into the tool.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

find_package(Threads REQUIRED)
find_package(Torch REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
# Debian's interpreter, whose python3-torch and numpy the tests use (not one first on PATH).
if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)

option(TRISTEREO_BUILD_TESTS "Build the unit tests" ON)

# Warnings for our code only; third-party headers are included as system headers.
set(TRISTEREO_WARNINGS -Wall -Wextra -Wpedantic -Wno-unused-parameter)

include(GNUInstallDirs)
include(cmake/tristereo_helpers.cmake)

add_subdirectory(src)

if(TRISTEREO_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
