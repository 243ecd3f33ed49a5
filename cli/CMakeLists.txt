# The shared front of every tool: error handling, exit codes, enum options, progress.
add_library(parvo_cli STATIC src/cli.cpp src/parse.cpp src/bake_options.cpp src/color_options.cpp src/mkmip_options.cpp src/batch_options.cpp src/cache_options.cpp src/streaming_options.cpp)
target_include_directories(parvo_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(parvo_cli PUBLIC parvo::parvo CLI11::CLI11 fmt::fmt)

# parvo_add_tool(name sources...): one tool, installed into bin/.
function(parvo_add_tool name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE parvo_cli)
  install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endfunction()
