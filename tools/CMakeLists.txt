# Host tools: one program, `eigentrack`, with subcommands that are thin
# command lines over eigentrack_core (and eigentrack_host, the host-only
# parts: the renderer, motion files in memory, evaluation, plotting).
file(GLOB EIGENTRACK_HOST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lib/*.cpp)
add_library(eigentrack_host STATIC ${EIGENTRACK_HOST_SOURCES})
target_include_directories(eigentrack_host PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(eigentrack_host PUBLIC eigentrack_core)

file(GLOB EIGENTRACK_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/eigentrack/*.cpp)
add_executable(eigentrack ${EIGENTRACK_CLI_SOURCES})
target_link_libraries(eigentrack PRIVATE eigentrack_host)
install(TARGETS eigentrack RUNTIME DESTINATION bin)
