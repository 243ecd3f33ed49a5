file(GLOB parvo_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(parvo ${parvo_sources})
add_library(parvo::parvo ALIAS parvo)
target_include_directories(parvo PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_options(parvo PRIVATE -O3)
# sqrt without errno vectorizes (the argument is always >= 1 there); results are unchanged.
set_source_files_properties(src/normal.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)
# OIIO and OpenEXR stay private: only src/io*.cpp include them.
target_link_libraries(parvo PRIVATE OpenImageIO::OpenImageIO OpenEXR::OpenEXR OpenEXR::OpenEXRUtil Imath::Imath
  fmt::fmt nlohmann_json::nlohmann_json PUBLIC TBB::tbb)
set_target_properties(parvo PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
  EXPORT_NAME parvo)

install(TARGETS parvo EXPORT parvoTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/parvo DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT parvoTargets NAMESPACE parvo:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/parvo)
include(CMakePackageConfigHelpers)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/parvoConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/parvoConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/parvo)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/parvoConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/parvoConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/parvoConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/parvo)
configure_file(${PROJECT_SOURCE_DIR}/cmake/parvo.pc.in ${CMAKE_CURRENT_BINARY_DIR}/parvo.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/parvo.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
