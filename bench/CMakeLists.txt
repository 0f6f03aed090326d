# The poe-vs-Pinocchio harness. Configured by bench/Makefile:
#   cmake -S bench -B build/bench -DCMAKE_PREFIX_PATH=$(python3 -m cmeel cmake) \
#         -DPOE_ROOT=<repo> -DPOE_LIB=<repo>/build/cc-double/libpoe.a
# The imported Pinocchio targets carry the Boost/variant compile definitions
# the wheel's libraries were built with; linking them is what keeps our
# declarations of Model/Data identical to the library's.
cmake_minimum_required(VERSION 3.16)
project(poe_bench CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

set(POE_ROOT "" CACHE PATH "the poe repository")
set(POE_LIB "" CACHE FILEPATH "libpoe.a (double precision)")
if(NOT EXISTS "${POE_LIB}")
  message(FATAL_ERROR "POE_LIB=${POE_LIB} does not exist")
endif()

find_package(pinocchio REQUIRED)

# example-robot-data ships in the same cmeel prefix as Pinocchio; the path is
# computed here, at configure time, never committed.
find_path(ROBOTS_DIR ur_description/urdf/ur5_robot.urdf
          PATHS ${CMAKE_PREFIX_PATH} PATH_SUFFIXES share/example-robot-data/robots
          NO_DEFAULT_PATH)
if(NOT ROBOTS_DIR)
  message(FATAL_ERROR "example-robot-data not found under ${CMAKE_PREFIX_PATH}")
endif()

add_executable(poe_vs_pinocchio poe_vs_pinocchio.cpp)
target_include_directories(poe_vs_pinocchio PRIVATE "${POE_ROOT}/include")
target_compile_definitions(poe_vs_pinocchio PRIVATE ROBOTS_DIR="${ROBOTS_DIR}")
# Optimization flags come from CMAKE_CXX_FLAGS_RELEASE (bench/Makefile sets
# them): no -march, since the wheel is SSE2 (x86-64 baseline) and Eigen's
# alignment must agree on Model/Data; -mno-avx512f for valgrind 3.19.
target_compile_options(poe_vs_pinocchio PRIVATE -Wall -Wextra)
target_link_libraries(poe_vs_pinocchio PRIVATE "${POE_LIB}" m
                      pinocchio::pinocchio_default pinocchio::pinocchio_parsers)
