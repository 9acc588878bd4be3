# hydrobench: one build. Targets: hydrobench (CLI), hb_* libraries (one per folder), tests, bench.
cmake_minimum_required(VERSION 3.25)
project(hydrobench VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(HB_NATIVE "Tune for the build machine (-march=native)" OFF)
option(HB_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
add_compile_options(-Wall -Wextra -Wno-unused-parameter)
if(HB_NATIVE)
  add_compile_options(-march=native)
endif()
if(HB_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(nlohmann_json 3 REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS CXX)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)

# Provenance baked into results JSON: the commit at every build (cmake/build_info.cmake), the rest
# at configure time.
string(TOUPPER "${CMAKE_BUILD_TYPE}" _bt)
set(HB_CXX_FLAGS "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_bt}}")
if(HB_NATIVE)
  set(HB_CXX_FLAGS "${HB_CXX_FLAGS} -march=native")
endif()
set(_build_info_args -DSRC_DIR=${CMAKE_SOURCE_DIR} -DIN=${CMAKE_SOURCE_DIR}/harness/build_info.hpp.in
    -DOUT=${CMAKE_BINARY_DIR}/generated/build_info.hpp -DPROJECT_VERSION=${PROJECT_VERSION}
    -DCMAKE_CXX_COMPILER_ID=${CMAKE_CXX_COMPILER_ID} -DCMAKE_CXX_COMPILER_VERSION=${CMAKE_CXX_COMPILER_VERSION}
    "-DHB_CXX_FLAGS=${HB_CXX_FLAGS}" -DCMAKE_BUILD_TYPE=${CMAKE_BUILD_TYPE})
execute_process(COMMAND ${CMAKE_COMMAND} ${_build_info_args} -P ${CMAKE_SOURCE_DIR}/cmake/build_info.cmake)
add_custom_target(hb_build_info ALL COMMAND ${CMAKE_COMMAND} ${_build_info_args} -P
                  ${CMAKE_SOURCE_DIR}/cmake/build_info.cmake BYPRODUCTS ${CMAKE_BINARY_DIR}/generated/build_info.hpp)

function(hb_library name)
  cmake_parse_arguments(A "" "" "DIRS;DEPS;EXCLUDE" ${ARGN})
  set(srcs)
  foreach(d ${A_DIRS})
    file(GLOB s CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/${d}/*.cpp)
    list(APPEND srcs ${s})
  endforeach()
  foreach(e ${A_EXCLUDE})
    list(FILTER srcs EXCLUDE REGEX "${e}")
  endforeach()
  if(NOT srcs)
    add_library(${name} INTERFACE)
    target_include_directories(${name} INTERFACE ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
    target_link_libraries(${name} INTERFACE ${A_DEPS})
  else()
    add_library(${name} STATIC ${srcs})
    target_include_directories(${name} PUBLIC ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
    target_link_libraries(${name} PUBLIC ${A_DEPS})
  endif()
endfunction()

hb_library(hb_reference DIRS reference DEPS nlohmann_json::nlohmann_json)
hb_library(hb_core DIRS solvers solvers/common solvers/effects problems problems/vocabulary
           DEPS hb_reference nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX)
# Every family folder under solvers/ is one library (common/ and effects/ belong to hb_core): adding a
# solver is a folder plus one line in harness/registry.cpp.
find_package(CGAL REQUIRED)
# TBB (libtbb-dev): CGAL's parallel 3D triangulation when running on more than one thread.
find_package(TBB QUIET)
include(CGAL_TBB_support)
set(HB_SOLVER_LIBS)
file(GLOB _families LIST_DIRECTORIES true ${CMAKE_SOURCE_DIR}/solvers/*)
foreach(d ${_families})
  get_filename_component(s ${d} NAME)
  if(IS_DIRECTORY ${d} AND NOT s STREQUAL "common" AND NOT s STREQUAL "effects")
    set(_deps hb_core)
    if(s STREQUAL "voronoi")
      list(APPEND _deps CGAL::CGAL)
      if(TARGET CGAL::TBB_support)
        list(APPEND _deps CGAL::TBB_support)
      endif()
    endif()
    hb_library(hb_${s} DIRS solvers/${s} DEPS ${_deps})
    list(APPEND HB_SOLVER_LIBS hb_${s})
  endif()
endforeach()
hb_library(hb_harness DIRS harness harness/metrics EXCLUDE "harness/main\\.cpp$"
           DEPS ${HB_SOLVER_LIBS} hb_core HDF5::HDF5)
target_compile_definitions(hb_harness PUBLIC HB_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(hb_harness hb_build_info)
# MPI (libopenmpi-dev) for `mpirun -n K hydrobench sweep` (harness/mpi_sweep.hpp); without it the
# build works and a sweep under mpirun says it has no MPI.
find_package(MPI COMPONENTS CXX QUIET)
if(MPI_CXX_FOUND)
  target_link_libraries(hb_harness PUBLIC MPI::MPI_CXX)
  target_compile_definitions(hb_harness PUBLIC HB_HAVE_MPI=1)
  message(STATUS "MPI sweeps: ${MPI_CXX_LIBRARIES}")
else()
  message(STATUS "MPI sweeps: off (no MPI found; install libopenmpi-dev)")
endif()

add_executable(hydrobench harness/main.cpp)
target_link_libraries(hydrobench PRIVATE hb_harness)

# Tests: one executable per folder under tests/, discovered by ctest (label = folder).
enable_testing()
include(GoogleTest)
file(GLOB _test_dirs LIST_DIRECTORIES true ${CMAKE_SOURCE_DIR}/tests/*)
foreach(d ${_test_dirs})
  if(IS_DIRECTORY ${d})
    get_filename_component(label ${d} NAME)
    file(GLOB _t CONFIGURE_DEPENDS ${d}/*.cpp)
    if(_t)
      add_executable(test_${label} ${_t})
      # reference/ tests need only the reference library (fast to build alone); the rest the harness.
      if(label STREQUAL "reference")
        target_link_libraries(test_${label} PRIVATE hb_reference GTest::gtest GTest::gtest_main)
      else()
        target_link_libraries(test_${label} PRIVATE hb_harness GTest::gtest GTest::gtest_main)
      endif()
      target_compile_definitions(test_${label} PRIVATE HB_BINARY_DIR="${CMAKE_BINARY_DIR}")
      # One OpenMP thread per test: ctest runs tests side by side (-j), and two-thread tests times
      # two jobs would oversubscribe the cores. Tests of thread independence set their threads.
      gtest_discover_tests(test_${label} PROPERTIES LABELS ${label} ENVIRONMENT OMP_NUM_THREADS=1
                           DISCOVERY_TIMEOUT 60)
    endif()
  endif()
endforeach()

file(GLOB _bench CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/bench/*.cpp)
if(_bench)
  add_executable(bench ${_bench})
  target_link_libraries(bench PRIVATE hb_harness benchmark::benchmark benchmark::benchmark_main)
endif()
