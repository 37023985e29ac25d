cmake_minimum_required(VERSION 3.22)
project(avatar_eval VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# The static libraries are also linked into the Python module (a shared
# object), so everything is position-independent.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(AE_BUILD_TESTS "Build the tests" ON)
option(AE_BUILD_BENCHMARKS "Build the benchmarks" ON)
# libFuzzer harnesses for every reader of outside data (tests/fuzz/, run by
# scripts/fuzz.sh). Clang only; instruments all of our code with
# libFuzzer coverage, AddressSanitizer and UndefinedBehaviorSanitizer, so use
# a build folder of its own.
option(AE_FUZZ "Build the libFuzzer harnesses (clang, ASan + UBSan)" OFF)

# Third-party libraries, all from Debian 12 packages (scripts/install-deps.sh).
find_package(embree 3 CONFIG REQUIRED)
find_package(TBB CONFIG REQUIRED)
find_package(OpenImageIO CONFIG REQUIRED)
find_package(OpenEXR CONFIG REQUIRED)
find_package(OpenCV CONFIG REQUIRED COMPONENTS core imgproc imgcodecs objdetect face dnn videoio)
find_package(Ceres CONFIG REQUIRED)
find_package(TinyGLTF CONFIG REQUIRED)
find_package(glm CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
if(AE_BUILD_TESTS)
  find_package(GTest CONFIG REQUIRED)
endif()
if(AE_BUILD_BENCHMARKS)
  find_package(benchmark CONFIG REQUIRED)
endif()

# Sanitizer build (`scripts/test.sh --sanitize`): AddressSanitizer and
# UndefinedBehaviorSanitizer on everything we compile (third-party libraries
# are Debian's, not instrumented); any report aborts the test that made it.
set(AE_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address,undefined (empty: none)")
if(AE_SANITIZE)
  add_compile_options(-fsanitize=${AE_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer -g1)
  add_link_options(-fsanitize=${AE_SANITIZE})
endif()

if(AE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "AE_FUZZ=ON needs clang (libFuzzer): CXX=clang++ cmake -DAE_FUZZ=ON ...")
  endif()
  # Every target made after this point (our libraries and the harnesses) is
  # instrumented; only the harness executables link the libFuzzer driver.
  # UBSan findings abort instead of printing and going on, so they count as
  # crashes. The renderer's `#pragma omp simd` loops cannot be vectorised
  # once instrumented, which clang reports as -Wpass-failed: not a finding.
  # Line tables are all a sanitizer report's stack needs, at a fraction of
  # full debug information's build time.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -gline-tables-only -Wno-pass-failed)
  add_link_options(-fsanitize=address,undefined)
endif()

# Warnings as errors on our own code only (third-party headers are SYSTEM).
add_library(ae_warnings INTERFACE)
target_compile_options(ae_warnings INTERFACE -Wall -Wextra -Werror)
if(AE_SANITIZE)
  # GCC 12 warns "may be used uninitialized" inside libstdc++'s std::function
  # (std::regex) once ASan instruments it: false positives (GCC's manual
  # says the warning is unreliable with sanitizers). Not off elsewhere.
  target_compile_options(ae_warnings INTERFACE -Wno-maybe-uninitialized)
endif()

# Everything includes as "module/name.h" from the repository root.
add_library(ae_root INTERFACE)
target_include_directories(ae_root INTERFACE ${PROJECT_SOURCE_DIR})

# Where the generated built-in assets live in the build tree.
set(AE_ASSET_BUILD_DIR ${PROJECT_BINARY_DIR}/assets)

add_subdirectory(decoder)
add_subdirectory(render)
add_subdirectory(landmarks)
add_subdirectory(metrics)
add_subdirectory(assets)
add_subdirectory(pipeline)

if(AE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

if(AE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
