# eigentrack_core: the one implementation of every algorithm, used by the
# firmware, the host tools and the tests alike.
file(GLOB EIGENTRACK_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(eigentrack_core STATIC ${EIGENTRACK_CORE_SOURCES})
target_include_directories(eigentrack_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(eigentrack_core PUBLIC Eigen3::Eigen)
target_compile_options(eigentrack_core PRIVATE -fno-exceptions -fno-rtti)
# Eigen must never allocate behind our back; fixed-size storage is not
# vectorised across unaligned boundaries, so keep the default alignment.
target_compile_definitions(eigentrack_core PUBLIC EIGEN_MPL2_ONLY)
