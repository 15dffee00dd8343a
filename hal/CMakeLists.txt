# eigentrack_hal: the capture hardware abstraction (docs/hal.md). It runs on
# the device, so it follows the core's rules: no exceptions, no RTTI, no heap
# after start-up.
#
# eigentrack_hal_base has every source but libcamera's and needs nothing
# beyond the C library (the VM test links it statically); eigentrack_hal
# adds LibcameraSource when libcamera is there, and AnySource.
add_library(eigentrack_hal_base STATIC
    src/frame_source.cpp
    src/frame_order.cpp
    src/luma_conversion.cpp
    src/y4m_source.cpp
    src/device_ops.cpp
    src/v4l2_source.cpp
    src/source_spec.cpp
    src/timestamp_log.cpp)
target_include_directories(eigentrack_hal_base PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(eigentrack_hal_base PUBLIC eigentrack_core)
target_compile_options(eigentrack_hal_base PRIVATE -fno-exceptions -fno-rtti)

set(EIGENTRACK_HAL_SOURCES src/any_source.cpp)

# libcamera is optional: the source is built when pkg-config finds it. A
# cross build would find the build machine's libcamera, so there it is off
# unless asked for (with a pkg-config that looks in the target's sysroot).
if(CMAKE_CROSSCOMPILING)
  option(EIGENTRACK_WITH_LIBCAMERA "Build the libcamera source when libcamera is found" OFF)
else()
  option(EIGENTRACK_WITH_LIBCAMERA "Build the libcamera source when libcamera is found" ON)
endif()
if(EIGENTRACK_WITH_LIBCAMERA)
  find_package(PkgConfig QUIET)
  if(PKG_CONFIG_FOUND)
    pkg_check_modules(LIBCAMERA QUIET IMPORTED_TARGET libcamera)
  endif()
endif()
if(LIBCAMERA_FOUND AND EIGENTRACK_WITH_LIBCAMERA)
  message(STATUS "eigentrack_hal: libcamera ${LIBCAMERA_VERSION} found, building LibcameraSource")
  list(APPEND EIGENTRACK_HAL_SOURCES src/libcamera_source.cpp)
  set(EIGENTRACK_HAVE_LIBCAMERA 1)
else()
  message(STATUS "eigentrack_hal: libcamera not found, LibcameraSource is not built")
  set(EIGENTRACK_HAVE_LIBCAMERA 0)
endif()

set(EIGENTRACK_HAVE_LIBCAMERA ${EIGENTRACK_HAVE_LIBCAMERA} PARENT_SCOPE)  # for tests/vm

add_library(eigentrack_hal STATIC ${EIGENTRACK_HAL_SOURCES})
target_link_libraries(eigentrack_hal PUBLIC eigentrack_hal_base)
target_compile_options(eigentrack_hal PRIVATE -fno-exceptions -fno-rtti)
target_compile_definitions(eigentrack_hal PUBLIC EIGENTRACK_HAVE_LIBCAMERA=${EIGENTRACK_HAVE_LIBCAMERA})
if(EIGENTRACK_HAVE_LIBCAMERA)
  target_link_libraries(eigentrack_hal PRIVATE PkgConfig::LIBCAMERA)
  find_package(Threads REQUIRED)
  target_link_libraries(eigentrack_hal PUBLIC Threads::Threads)
endif()

# The test executables are made by tests/CMakeLists.txt (one per
# *_test.cpp, linking the core and the host library); the HAL's and the
# firmware's tests also need these libraries, and the `eigentrack` program
# needs the HAL for `record`. Those targets exist only once the top-level
# file has been read, so the links are made then.
function(eigentrack_hal_link_dependents)
  # Tests that run the programs run them under the cross build's emulator.
  string(REPLACE ";" " " EIGENTRACK_TEST_EMULATOR "${CMAKE_CROSSCOMPILING_EMULATOR}")
  if(TARGET eigentrack)
    target_link_libraries(eigentrack PRIVATE eigentrack_hal)
  endif()
  if(EIGENTRACK_BUILD_TESTS)
    # tests/fault_*_test.cpp inject faults into the HAL and the firmware
    # (docs/firmware.md#faults): they get both, and the programs to run.
    file(GLOB hal_tests ${PROJECT_SOURCE_DIR}/tests/hal_*_test.cpp ${PROJECT_SOURCE_DIR}/tests/fault_*_test.cpp)
    foreach(src ${hal_tests})
      get_filename_component(name ${src} NAME_WE)
      if(TARGET ${name})
        target_link_libraries(${name} PRIVATE eigentrack_hal)
        if(TARGET eigentrack)  # `eigentrack record`
          target_compile_definitions(${name} PRIVATE EIGENTRACK_PATH="$<TARGET_FILE:eigentrack>"
                                                     EIGENTRACK_TEST_EMULATOR="${EIGENTRACK_TEST_EMULATOR}")
          add_dependencies(${name} eigentrack)
        endif()
        if(name MATCHES "^fault_" AND TARGET eigentrack_firmware)
          target_link_libraries(${name} PRIVATE eigentrack_firmware)
          target_compile_definitions(${name} PRIVATE EIGENTRACKD_PATH="$<TARGET_FILE:eigentrackd>")
          add_dependencies(${name} eigentrackd)
        endif()
      endif()
    endforeach()
    # The VMs are x86-64 and the probes run in them: native x86-64 builds only.
    if(NOT CMAKE_CROSSCOMPILING AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
      include(${PROJECT_SOURCE_DIR}/tests/vm/vm_tests.cmake)
    endif()
  endif()
endfunction()
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL eigentrack_hal_link_dependents)
