cmake_minimum_required(VERSION 3.20)
project(sehdr VERSION 0.1.0 LANGUAGES CXX)

# SystemC 2.3.4 on Debian is built for C++17: a C++20 build fails to link
# (sc_api_version_2_3_4_cxx202002L), so the standard is pinned, not a minimum.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

add_compile_options(-Wall -Wextra -Wpedantic -Wno-unused-parameter)
# Results must not depend on the instruction set the loader picks (target_clones):
# no fused multiply-add contraction anywhere.
add_compile_options(-ffp-contract=off)

# Sanitizer build (CI runs the suite again in build-asan): e.g. -DSEHDR_SANITIZE=address,undefined.
set(SEHDR_SANITIZE "" CACHE STRING "comma-separated -fsanitize= list for a sanitizer build (empty: none)")
if(SEHDR_SANITIZE)
  add_compile_options(-fsanitize=${SEHDR_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  # SystemC threads run on their own stacks (coroutines): ASan's use-after-scope
  # check reports false positives when an exception unwinds after a stack switch.
  if(SEHDR_SANITIZE MATCHES "address")
    add_compile_options(-fno-sanitize-address-use-after-scope)
  endif()
  add_link_options(-fsanitize=${SEHDR_SANITIZE})
endif()
# libFuzzer targets (testbenches/fuzz, docs/reliability.md): clang only; combine
# with SEHDR_SANITIZE.
option(SEHDR_FUZZ "build the libFuzzer targets (clang)" OFF)
if(SEHDR_FUZZ AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SEHDR_FUZZ needs clang: -DCMAKE_CXX_COMPILER=clang++")
endif()

find_package(PkgConfig REQUIRED)
pkg_check_modules(SYSTEMC REQUIRED IMPORTED_TARGET systemc)
pkg_check_modules(TLM REQUIRED IMPORTED_TARGET tlm)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs photo)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(TBB REQUIRED)
find_package(Catch2 2 REQUIRED)
find_package(benchmark REQUIRED)
include(CTest)
include(Catch)

# Where the shared scenes live for tests that use them (absent on a bare clone:
# those tests skip, saying so).
set(SEHDR_SHARED_DIR "${CMAKE_SOURCE_DIR}/../shared" CACHE PATH "shared/ beside the checkout")

add_subdirectory(models)
add_subdirectory(stimuli)
add_subdirectory(testbenches)
