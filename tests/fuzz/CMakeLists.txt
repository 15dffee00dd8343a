# libFuzzer targets: one executable per <parser>_fuzz.cpp, run by
# tools/scripts/fuzz.sh over the seed corpora in corpus/<parser>/
# (docs/inputs.md). The tree is configured with the "fuzz" preset, which
# instruments everything for coverage and ASan + UBSan; only these
# executables link libFuzzer's main().
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "EIGENTRACK_FUZZ needs clang (libFuzzer): configure with the \"fuzz\" preset")
endif()

# The parsers and what their results are handed to, from the same sources
# as eigentrack_core, eigentrack_hal_base and eigentrack_firmware. The
# tracker is not among them, which keeps fuzz.sh's build within its CI
# budget; a missing source shows as a link error here.
set(core ${PROJECT_SOURCE_DIR}/core/src)
add_library(eigentrack_fuzz_parsers STATIC
    ${core}/status.cpp ${core}/skeleton.cpp ${core}/bvh.cpp ${core}/json.cpp ${core}/camera.cpp
    ${core}/shape.cpp ${core}/y4m.cpp ${core}/image.cpp ${core}/pose.cpp ${core}/kinematics.cpp
    ${core}/basis_file.cpp ${core}/eigen_basis.cpp ${core}/posture.cpp ${core}/posture_statistics.cpp
    ${PROJECT_SOURCE_DIR}/hal/src/frame_source.cpp ${PROJECT_SOURCE_DIR}/hal/src/y4m_source.cpp
    ${PROJECT_SOURCE_DIR}/firmware/src/config.cpp ${PROJECT_SOURCE_DIR}/firmware/src/osc.cpp
    ${PROJECT_SOURCE_DIR}/firmware/src/vmc_sender.cpp)
target_include_directories(eigentrack_fuzz_parsers PUBLIC
    ${PROJECT_SOURCE_DIR}/core/include ${PROJECT_SOURCE_DIR}/hal/include ${PROJECT_SOURCE_DIR}/firmware/include)
target_link_libraries(eigentrack_fuzz_parsers PUBLIC Eigen3::Eigen)
target_compile_options(eigentrack_fuzz_parsers PRIVATE -fno-exceptions -fno-rtti)
target_compile_definitions(eigentrack_fuzz_parsers PUBLIC EIGEN_MPL2_ONLY)

file(GLOB EIGENTRACK_FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_fuzz.cpp)
set(EIGENTRACK_FUZZ_TARGETS "")
foreach(src ${EIGENTRACK_FUZZ_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE eigentrack_fuzz_parsers)
  target_compile_definitions(${name} PRIVATE EIGENTRACK_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  list(APPEND EIGENTRACK_FUZZ_TARGETS ${name})
endforeach()
add_custom_target(fuzz_targets DEPENDS ${EIGENTRACK_FUZZ_TARGETS})
