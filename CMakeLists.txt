cmake_minimum_required(VERSION 3.20)
project(landslide-dda VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(DDA_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(DDA_BUILD_TESTS "Build the Catch2 test suite" ON)
# Solver only (docs/install.md): libdda without GDAL, assimp, zlib and plotting (no cut, terrain,
# post, rasters, meshes), dda-run alone (a run from a BLK), and the tests that need nothing else.
option(DDA_SOLVER_ONLY "Build only dda-run and what it needs (no GDAL, assimp, zlib, plots)" OFF)

add_compile_options(-Wall -Wextra -pedantic)
option(DDA_FUZZ "Build the libFuzzer harnesses in fuzz/ (clang; ASan + UBSan + coverage)" OFF)
if(DDA_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "DDA_FUZZ needs clang (CMAKE_CXX_COMPILER=clang++); see scripts/fuzz.sh")
  endif()
  # Everything is instrumented for coverage; only the harnesses link libFuzzer's main.
  add_compile_options(-O1 -g -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(DDA_SANITIZE)
  # -O1 keeps the sanitized test run short; the checks are the same.
  add_compile_options(-O1 -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
if(NOT DDA_SOLVER_ONLY)
  find_package(GDAL REQUIRED)
  find_package(assimp REQUIRED)
  find_package(ZLIB REQUIRED)
endif()
find_package(CHOLMOD REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)

# Installed layout (cmake --install, the Debian package): bin/ finds lib/ relative to itself, so
# the tree can be moved anywhere (RUNPATH $ORIGIN/../lib; the build tree keeps absolute paths).
include(GNUInstallDirs)
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

add_subdirectory(libdda)
add_subdirectory(tools)
include(cmake/install.cmake)
option(DDA_BUILD_BENCH "Build the benchmark programs in bench/" ON)
if(DDA_BUILD_BENCH AND NOT DDA_SOLVER_ONLY AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()

if(DDA_FUZZ)
  add_subdirectory(fuzz)
endif()

if(DDA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
