cmake_minimum_required(VERSION 3.20)
project(apvt VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_C_STANDARD 11)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

add_compile_options(-Wall -Wextra)
# The default build optimises at -O3 (with its debug information): the engine's small
# fixed-size Eigen algebra and per-satellite loops gain about 6 % of a whole-day run over
# -O2, for the same compile time (spp.cpp, filter.cpp measured), and the same output (no
# -ffast-math: IEEE arithmetic either way). The sanitizer build's -O1 below still wins.
add_compile_options($<$<CONFIG:RelWithDebInfo>:-O3>)
# Nothing reads errno after a math function: without it, sqrt is one instruction and not a
# call guarded for negative input (IEEE results are the same).
add_compile_options(-fno-math-errno)
# CI builds with -Werror (.ci/run): a new warning fails the build there.
option(APVT_WERROR "treat compiler warnings as errors" OFF)
if(APVT_WERROR)
  add_compile_options(-Werror)
endif()
# AddressSanitizer + UndefinedBehaviorSanitizer on everything built here (scripts/sanitize.sh):
# the first report stops the program, so a test cannot pass over one.
option(APVT_SANITIZE "build with -fsanitize=address,undefined" OFF)
if(APVT_SANITIZE)
  set(APVT_SANITIZE_FLAGS -fsanitize=address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=all)
  # -O1 and line tables only (these come after the build type's -O2 -g, so they win): the
  # instrumented Eigen code builds three times faster than at -O2 -g (filter.cpp: 57 s of CPU
  # instead of 188 s) and the reports still name file and line.
  add_compile_options(${APVT_SANITIZE_FLAGS} -O1 -g1)
  add_link_options(${APVT_SANITIZE_FLAGS})
endif()

# Fuzzing (tests/fuzz, scripts/fuzz.sh): every library instrumented for libFuzzer's coverage
# and checked by ASan and UBSan, a finding stopping the run (no recovery).
option(APVT_FUZZ "build the libFuzzer targets of tests/fuzz (clang only)" OFF)
if(APVT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "APVT_FUZZ needs clang (libFuzzer): CC=clang CXX=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
    -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# Real data sets used by accuracy tests and benchmarks; never copied into the project.
set(APVT_SHARED_DATA "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "shared real-data folder")

list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(GeographicLib REQUIRED)
find_package(ZLIB REQUIRED)
find_package(cmocka REQUIRED)

# The bus: LCM 1.5 from the project's virtualenv (scripts/setup.sh passes CMAKE_PREFIX_PATH).
# Its static library needs a GLib2::glib target; Java builds the types jar for lcm-spy.
find_package(lcm 1.5 REQUIRED)
include(${LCM_USE_FILE})
find_package(PkgConfig REQUIRED)
pkg_check_modules(GLIB2 REQUIRED IMPORTED_TARGET GLOBAL glib-2.0)
add_library(GLib2::glib ALIAS PkgConfig::GLIB2)
find_package(Java 11 REQUIRED COMPONENTS Development)
include(UseJava)

enable_testing()

add_subdirectory(lcm_types)
add_subdirectory(plugin)
add_subdirectory(plugin/node)
add_subdirectory(sensors)
add_subdirectory(replay)
add_subdirectory(sensors/sim)
add_subdirectory(bench)
add_subdirectory(tests)
