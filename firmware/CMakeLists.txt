# eigentrackd, the on-device program (docs/firmware.md). It follows the
# core's rules: no exceptions, no RTTI, no heap after start-up. The loop and
# its parts are a library so that the tests can drive them.
add_library(eigentrack_firmware STATIC
    src/config.cpp
    src/osc.cpp
    src/vmc_sender.cpp
    src/daemon.cpp)
target_include_directories(eigentrack_firmware PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(eigentrack_firmware PUBLIC eigentrack_hal eigentrack_core)
target_compile_options(eigentrack_firmware PRIVATE -fno-exceptions -fno-rtti)

add_executable(eigentrackd src/main.cpp)
target_link_libraries(eigentrackd PRIVATE eigentrack_firmware)
target_compile_options(eigentrackd PRIVATE -fno-exceptions -fno-rtti)

# `cmake --install build --prefix /usr/local` puts the program, the systemd
# unit and an example configuration in place (docs/firmware.md).
include(GNUInstallDirs)
install(TARGETS eigentrackd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
configure_file(eigentrackd.service.in ${CMAKE_CURRENT_BINARY_DIR}/eigentrackd.service @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/eigentrackd.service DESTINATION lib/systemd/system)
install(FILES eigentrackd.json DESTINATION ${CMAKE_INSTALL_SYSCONFDIR}/eigentrack RENAME eigentrackd.json.example)

# The firmware's tests (tests/firmware_*_test.cpp, made by tests/) need this
# library, and the end-to-end test runs eigentrackd and eigentrack; those
# targets exist once the top-level file has been read.
function(eigentrack_firmware_link_tests)
  if(NOT EIGENTRACK_BUILD_TESTS)
    return()
  endif()
  # Tests that run the programs run them under the cross build's emulator.
  string(REPLACE ";" " " emulator "${CMAKE_CROSSCOMPILING_EMULATOR}")
  file(GLOB firmware_tests ${PROJECT_SOURCE_DIR}/tests/firmware_*_test.cpp)
  foreach(src ${firmware_tests})
    get_filename_component(name ${src} NAME_WE)
    if(TARGET ${name})
      target_link_libraries(${name} PRIVATE eigentrack_firmware)
      target_compile_definitions(${name} PRIVATE EIGENTRACKD_PATH="$<TARGET_FILE:eigentrackd>"
                                                 EIGENTRACK_TEST_EMULATOR="${emulator}")
      add_dependencies(${name} eigentrackd)
      if(TARGET eigentrack)
        target_compile_definitions(${name} PRIVATE EIGENTRACK_PATH="$<TARGET_FILE:eigentrack>")
        add_dependencies(${name} eigentrack)
      endif()
    endif()
  endforeach()
endfunction()
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL eigentrack_firmware_link_tests)
