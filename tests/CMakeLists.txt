# One GoogleTest executable per *_test.cpp file; each registered with ctest.
if(CMAKE_CROSSCOMPILING)
  # Cross builds (toolchains/, docs/cross.md): GoogleTest is built for the
  # target from Debian's sources (package googletest), so no target copy
  # needs to be installed. It defines GTest::gtest and GTest::gtest_main too.
  set(EIGENTRACK_GTEST_SOURCE_DIR /usr/src/googletest CACHE PATH "GoogleTest sources built for the target")
  set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
  set(BUILD_GMOCK OFF CACHE BOOL "" FORCE)
  add_subdirectory(${EIGENTRACK_GTEST_SOURCE_DIR} ${CMAKE_BINARY_DIR}/googletest EXCLUDE_FROM_ALL)
else()
  find_package(GTest REQUIRED)
endif()
include(GoogleTest)

set(EIGENTRACK_SHARED_DATA "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Folder holding the shared motion-capture data (../shared/data)")

add_library(eigentrack_testsupport STATIC support/test_data.cpp)
target_include_directories(eigentrack_testsupport PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_compile_definitions(eigentrack_testsupport PRIVATE EIGENTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Replaces the allocation functions of the executable it is linked into:
# only the *allocation* tests get it.
add_library(eigentrack_allocation_counter OBJECT support/allocation_counter.cpp)
target_include_directories(eigentrack_allocation_counter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)

# Under a sanitizer (the asan and tsan presets, docs/static-analysis.md) the
# allocation tests are not built: the sanitizer's runtime replaces malloc,
# free and operator new to track every block, and the counting functions
# would replace them again, so that blocks from glibc reach the sanitizer's
# free (the executable crashes before main). Each is registered as a disabled
# test instead, which ctest lists as "Not Run (Disabled)". The release and
# cross suites run them.
if(CMAKE_CXX_FLAGS MATCHES "-fsanitize=[^ ]*(address|thread|memory)")
  set(EIGENTRACK_SANITIZED ON)
else()
  set(EIGENTRACK_SANITIZED OFF)
endif()

# A test file this build cannot run: registered as a disabled test named
# <name>.<why>, which ctest lists as "Not Run (Disabled)", with the reason
# in the configure log.
function(eigentrack_not_built name why reason)
  message(STATUS "${name}: ${reason}")
  add_test(NAME ${name}.${why} COMMAND ${CMAKE_COMMAND} -E false)
  set_tests_properties(${name}.${why} PROPERTIES DISABLED TRUE)
endfunction()

file(GLOB EIGENTRACK_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src ${EIGENTRACK_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  if(EIGENTRACK_SANITIZED AND name MATCHES "allocation")
    eigentrack_not_built(${name} NotBuiltUnderSanitizer
      "not built under a sanitizer (its counting malloc and the sanitizer's cannot both own the heap)")
    continue()
  endif()
  # The power-cut test traces its own re-executed binary with the host's
  # strace, which cannot follow a target binary under qemu-user.
  if(CMAKE_CROSSCOMPILING AND name STREQUAL "bvh_power_cut_test")
    eigentrack_not_built(${name} NotBuiltWhenCrossCompiling
      "not built when cross-compiling (it runs the host's strace on itself)")
    continue()
  endif()
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE eigentrack_core eigentrack_testsupport GTest::gtest GTest::gtest_main)
  if(TARGET eigentrack_host)
    target_link_libraries(${name} PRIVATE eigentrack_host)
  endif()
  if(name MATCHES "allocation")
    target_link_libraries(${name} PRIVATE eigentrack_allocation_counter)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "EIGENTRACK_DATA=${PROJECT_SOURCE_DIR}/data;EIGENTRACK_SHARED_DATA=${EIGENTRACK_SHARED_DATA}")
endforeach()

include(${CMAKE_CURRENT_SOURCE_DIR}/eigen_nomalloc.cmake)

# libFuzzer targets, one per parser (tests/fuzz; the "fuzz" preset and
# tools/scripts/fuzz.sh build and run them). Clang only.
option(EIGENTRACK_FUZZ "Build the libFuzzer targets of tests/fuzz (clang)" OFF)
if(EIGENTRACK_FUZZ)
  add_subdirectory(fuzz)
endif()

# Benchmarks: one Google Benchmark executable per benchmarks/*_bench.cpp.
# They are not tests (timing never fails a test); run them from the build
# tree, e.g. `./tests/tracker_bench`.
if(EIGENTRACK_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  file(GLOB EIGENTRACK_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/benchmarks/*_bench.cpp)
  foreach(src ${EIGENTRACK_BENCH_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE eigentrack_core eigentrack_testsupport benchmark::benchmark)
    if(TARGET eigentrack_host)
      target_link_libraries(${name} PRIVATE eigentrack_host)
    endif()
  endforeach()
endif()
