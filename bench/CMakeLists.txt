# In-process benchmarks against library peers: one program per bench/*.cpp. Each names the
# packages it needs in a comment at its top; scripts/bench installs them (PARVO_BENCH_DEPS=1).
file(GLOB parvo_bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src ${parvo_bench_sources})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE parvo::parvo fmt::fmt)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${name}.cmake)
    include(${CMAKE_CURRENT_SOURCE_DIR}/${name}.cmake)  # extra find_package/links for this one
  endif()
endforeach()
