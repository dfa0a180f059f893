cmake_minimum_required(VERSION 3.18)
project(rmbcore VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Eigen headers: a system install (Debian's libeigen3-dev) or the cmeel-eigen
# wheel from PyPI (a build requirement in pyproject.toml; `pip install cmeel-eigen`
# for a plain CMake build). Nothing is downloaded at build time.
find_package(Eigen3 3.3 CONFIG QUIET)
if(NOT Eigen3_FOUND)
  find_package(Python COMPONENTS Interpreter QUIET)
  if(Python_Interpreter_FOUND)
    execute_process(
      COMMAND "${Python_EXECUTABLE}" -c
              "import cmeel, pathlib; print(pathlib.Path(cmeel.__file__).resolve().parent.parent / 'cmeel.prefix')"
      OUTPUT_VARIABLE RMB_CMEEL_PREFIX OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  endif()
  find_package(Eigen3 3.3 CONFIG HINTS "${RMB_CMEEL_PREFIX}")
endif()
if(NOT Eigen3_FOUND)
  message(FATAL_ERROR "Eigen 3 headers not found: `apt-get install libeigen3-dev` or `pip install cmeel-eigen`")
endif()

# The header-only core.
add_library(rmb INTERFACE)
target_include_directories(rmb INTERFACE "${CMAKE_CURRENT_SOURCE_DIR}/include")
target_link_libraries(rmb INTERFACE Eigen3::Eigen)
# Same floating-point results on every processor (no fused multiply-add), so
# tie-breaking matches the pure-Python reference planner bit for bit.
target_compile_options(rmb INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang,AppleClang>:-ffp-contract=off -Wall -Wextra -Wpedantic>)

add_executable(bench_rmb cpp/bench_rmb.cpp)
target_link_libraries(bench_rmb PRIVATE rmb)

# C++ tests of the core (tests/cpp), run with ctest; outside the Python build:
#   cmake -S . -B build/ctest -DRMB_BUILD_TESTS=ON && cmake --build build/ctest
#   ctest --test-dir build/ctest --output-on-failure
# The movingai test reads RMB_MOVINGAI_DIR (default ../shared/datasets/movingai
# beside this folder) and is skipped when it holds no maps.
option(RMB_BUILD_TESTS "Build the C++ tests of the core (ctest)" OFF)
if(RMB_BUILD_TESTS AND NOT SKBUILD)
  enable_testing()
  add_executable(rmb_tests tests/cpp/test_core.cpp)
  target_link_libraries(rmb_tests PRIVATE rmb)
  target_compile_options(rmb_tests PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang,AppleClang>:-Werror>)
  set(RMB_MOVINGAI_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared/datasets/movingai"
      CACHE PATH "MovingAI maps and .scen files for the movingai test")
  foreach(group hand_drawn registry errors)
    add_test(NAME ${group} COMMAND rmb_tests ${group})
  endforeach()
  add_test(NAME movingai COMMAND rmb_tests movingai "${RMB_MOVINGAI_DIR}")
  set_tests_properties(movingai PROPERTIES SKIP_RETURN_CODE 77)
endif()

if(SKBUILD)
  find_package(Python COMPONENTS Interpreter Development.Module REQUIRED)
  find_package(pybind11 CONFIG REQUIRED)
  pybind11_add_module(_core cpp/_core.cpp)
  target_link_libraries(_core PRIVATE rmb)
  install(TARGETS _core DESTINATION rmbcore)
  install(TARGETS bench_rmb DESTINATION "${SKBUILD_SCRIPTS_DIR}")
endif()
