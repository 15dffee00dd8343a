# Eigen's own heap check (EIGEN_RUNTIME_NO_MALLOC) reports through
# eigen_assert, which NDEBUG removes from release builds. This file builds
# eigen_nomalloc_test: a second copy of the core, and of the host library
# that renders the test's frames, compiled with the check on and eigen_assert
# forced (eigen_nomalloc/eigen_assert_hook.hpp) to record failures in every
# build type. The whole executable is compiled that way, so every
# translation unit sees the same Eigen inline functions.
#
# Included from tests/CMakeLists.txt, after GTest and eigentrack_testsupport.
option(EIGENTRACK_EIGEN_NOMALLOC_TEST "Build the Eigen no-malloc check (compiles the core a second time)" ON)

if(EIGENTRACK_EIGEN_NOMALLOC_TEST AND TARGET eigentrack_host)
  set(EIGENTRACK_NOMALLOC_DIR ${CMAKE_CURRENT_LIST_DIR}/eigen_nomalloc)

  add_library(eigentrack_eigen_nomalloc_flags INTERFACE)
  target_compile_definitions(eigentrack_eigen_nomalloc_flags INTERFACE EIGEN_RUNTIME_NO_MALLOC)
  target_compile_options(eigentrack_eigen_nomalloc_flags INTERFACE
      "SHELL:-include ${EIGENTRACK_NOMALLOC_DIR}/eigen_assert_hook.hpp")

  # The core's sources, include folders, options and definitions, taken from
  # eigentrack_core itself so that the copy follows any change there.
  get_target_property(EIGENTRACK_NOMALLOC_CORE_SOURCES eigentrack_core SOURCES)
  add_library(eigentrack_core_nomalloc STATIC ${EIGENTRACK_NOMALLOC_CORE_SOURCES}
              ${EIGENTRACK_NOMALLOC_DIR}/eigen_nomalloc_probe.cpp)
  target_include_directories(eigentrack_core_nomalloc PUBLIC
      $<TARGET_PROPERTY:eigentrack_core,INTERFACE_INCLUDE_DIRECTORIES>)
  target_compile_options(eigentrack_core_nomalloc PRIVATE $<TARGET_PROPERTY:eigentrack_core,COMPILE_OPTIONS>)
  target_compile_definitions(eigentrack_core_nomalloc PUBLIC
      $<TARGET_PROPERTY:eigentrack_core,COMPILE_DEFINITIONS>)
  target_link_libraries(eigentrack_core_nomalloc PUBLIC Eigen3::Eigen eigentrack_eigen_nomalloc_flags)

  get_target_property(EIGENTRACK_NOMALLOC_HOST_SOURCES eigentrack_host SOURCES)
  add_library(eigentrack_host_nomalloc STATIC ${EIGENTRACK_NOMALLOC_HOST_SOURCES})
  target_include_directories(eigentrack_host_nomalloc PUBLIC
      $<TARGET_PROPERTY:eigentrack_host,INTERFACE_INCLUDE_DIRECTORIES>)
  target_compile_options(eigentrack_host_nomalloc PRIVATE $<TARGET_PROPERTY:eigentrack_host,COMPILE_OPTIONS>)
  target_link_libraries(eigentrack_host_nomalloc PUBLIC eigentrack_core_nomalloc)

  add_executable(eigen_nomalloc_test ${EIGENTRACK_NOMALLOC_DIR}/eigen_nomalloc_test.cpp)
  target_link_libraries(eigen_nomalloc_test PRIVATE eigentrack_host_nomalloc eigentrack_testsupport
                        GTest::gtest GTest::gtest_main)
  gtest_discover_tests(eigen_nomalloc_test DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "EIGENTRACK_DATA=${PROJECT_SOURCE_DIR}/data;EIGENTRACK_SHARED_DATA=${EIGENTRACK_SHARED_DATA}")
endif()
