# Tests with real parts: the HAL against the kernel's virtual capture
# drivers, in Debian's kernel under qemu (docs/hal.md). The probes run in
# the VM; run-vm.sh boots it and passes on their result. The VM is
# prepared by tools/scripts/setup-vm.sh (setup.sh runs it) into
# EIGENTRACK_VM_CACHE. Included from hal/CMakeLists.txt once the top-level
# file has been read (the tests need GoogleTest and enable_testing()).

# Not under a sanitizer (the asan and tsan presets): the probes are linked
# statically, which the sanitizer runtimes refuse, and they run in the
# guest, where no sanitizer runtime is. tools/scripts/sanitize.sh says so.
if(CMAKE_CXX_FLAGS MATCHES "-fsanitize=")
  message(STATUS "tests/vm: the VM tests are not built under a sanitizer")
  return()
endif()
set(EIGENTRACK_VM_CACHE "${PROJECT_BINARY_DIR}/../vm-cache" CACHE PATH
    "Where tools/scripts/setup-vm.sh cached the test VM's kernel and initramfs")
if(DEFINED ENV{EIGENTRACK_VM_CACHE})
  set(EIGENTRACK_VM_CACHE "$ENV{EIGENTRACK_VM_CACHE}")
endif()

find_package(GTest REQUIRED)  # its targets are local to tests/

# Statically linked: the initramfs has no C library.
add_executable(vm_v4l2_probe ${CMAKE_CURRENT_LIST_DIR}/vm_v4l2_probe.cpp)
target_link_libraries(vm_v4l2_probe PRIVATE eigentrack_hal_base GTest::gtest)
target_link_options(vm_v4l2_probe PRIVATE -static)
add_test(NAME vm_vivid_v4l2
         COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/run-vm.sh ${EIGENTRACK_VM_CACHE} vivid
                 $<TARGET_FILE:vm_v4l2_probe> /dev/video0 --gtest_color=no)
# One VM at a time: two emulated CPUs on two cores starve the drivers' threads.
set_tests_properties(vm_vivid_v4l2 PROPERTIES TIMEOUT 300 LABELS vm RESOURCE_LOCK eigentrack_vm)

if(EIGENTRACK_HAVE_LIBCAMERA)
  # libcamera is a shared library: run-vm.sh copies it and its IPA modules.
  add_executable(vm_libcamera_probe ${CMAKE_CURRENT_LIST_DIR}/vm_libcamera_probe.cpp)
  target_link_libraries(vm_libcamera_probe PRIVATE eigentrack_hal GTest::gtest GTest::gtest_main)
  add_test(NAME vm_vimc_libcamera
           COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/run-vm.sh ${EIGENTRACK_VM_CACHE} vimc
                   $<TARGET_FILE:vm_libcamera_probe> --gtest_color=no)
  set_tests_properties(vm_vimc_libcamera PROPERTIES TIMEOUT 300 LABELS vm RESOURCE_LOCK eigentrack_vm)
endif()
