file(GLOB parvo_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(parvo ${parvo_sources})
add_library(parvo::parvo ALIAS parvo)
target_include_directories(parvo PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_options(parvo PRIVATE -O3)
# Noise and solid kernels: comparisons and square roots in vectorised loops need
# -fno-trapping-math and -fno-math-errno. Neither changes a value (they drop FP exception
# flags and errno as side effects), so results stay bit-identical.
file(GLOB parvo_noise_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/noise*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/solid*.cpp)
set_source_files_properties(${parvo_noise_sources} PROPERTIES COMPILE_OPTIONS "-fno-trapping-math;-fno-math-errno")
# tinyobjloader reads OBJ meshes (io_obj.cpp).
find_package(tinyobjloader CONFIG REQUIRED)
# libdeflate (Debian 12 ships no CMake config for it) deflates EXR ZIP tiles (io_exr_encode.cpp).
find_path(PARVO_DEFLATE_INCLUDE libdeflate.h REQUIRED)
find_library(PARVO_DEFLATE_LIBRARY deflate REQUIRED)
# libtiff writes tiled MIP TIFFs directly (io_tiff_write.cpp).
find_package(TIFF REQUIRED)
target_include_directories(parvo SYSTEM PRIVATE ${PARVO_DEFLATE_INCLUDE})
# sqrt without errno vectorizes (the argument is always >= 1 there); results are unchanged.
set_source_files_properties(src/normal.cpp src/normal_kernels.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)
# OpenEXR stays private: only src/io*.cpp include it. OIIO and OpenVDB are in the plugin below.
target_link_libraries(parvo PRIVATE OpenEXR::OpenEXR OpenEXR::OpenEXRUtil Imath::Imath
  fmt::fmt nlohmann_json::nlohmann_json ${PARVO_DEFLATE_LIBRARY} TIFF::TIFF tinyobjloader::tinyobjloader ${CMAKE_DL_LIBS}
  PUBLIC TBB::tbb)

# libparvo_oiio.so: everything that needs OpenImageIO or OpenVDB, dlopened on first use so that
# OpenEXR-only runs skip loading OIIO's 260 libraries (src/oiio_plugin.h). It carries its own
# copy of the core objects it uses; --exclude-libs keeps those from being exported (not
# -fvisibility=hidden: OpenVDB's templates keep static members that must stay shared).
find_path(PARVO_OPENVDB_INCLUDE openvdb/openvdb.h REQUIRED)
find_path(PARVO_BOOST_INCLUDE boost/numeric/conversion/conversion_traits.hpp REQUIRED)
find_library(PARVO_OPENVDB_LIBRARY openvdb REQUIRED)
file(GLOB parvo_oiio_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/oiio/*.cpp)
add_library(parvo_oiio MODULE ${parvo_oiio_sources})
target_compile_options(parvo_oiio PRIVATE -O2)
target_include_directories(parvo_oiio SYSTEM PRIVATE ${PARVO_OPENVDB_INCLUDE} ${PARVO_BOOST_INCLUDE})
target_link_libraries(parvo_oiio PRIVATE parvo OpenImageIO::OpenImageIO ${PARVO_OPENVDB_LIBRARY} fmt::fmt)
target_link_options(parvo_oiio PRIVATE -Wl,--exclude-libs,ALL)
# Every symbol resolved at link time, except in sanitized builds: clang's sanitizer runtimes
# live in the executable, and the plugin finds them there when it is loaded.
if(NOT PARVO_SANITIZE)
  target_link_options(parvo_oiio PRIVATE -Wl,--no-undefined)
endif()
set_target_properties(parvo_oiio PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib/parvo)
install(TARGETS parvo_oiio LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/parvo)
# Where oiio_load.cpp looks for it: beside installed tools, in this build tree, in the prefix.
file(RELATIVE_PATH parvo_plugin_from_bindir ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_LIBDIR}/parvo)
set_source_files_properties(src/oiio_load.cpp PROPERTIES COMPILE_DEFINITIONS
  "PARVO_PLUGIN_FROM_BINDIR=\"${parvo_plugin_from_bindir}\";PARVO_PLUGIN_BUILD_DIR=\"${PROJECT_BINARY_DIR}/lib/parvo\";PARVO_PLUGIN_INSTALL_DIR=\"${CMAKE_INSTALL_FULL_LIBDIR}/parvo\"")
# A sanitized library needs the sanitizer runtimes wherever it is linked, find_package included.
if(PARVO_SANITIZE)
  target_link_options(parvo INTERFACE -fsanitize=address,undefined)
endif()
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
# A report inside Debian's oneTBB headers that OpenVDB instantiates (see the file).
if(PARVO_SANITIZE AND CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  set_source_files_properties(oiio/oiio_vdb.cpp PROPERTIES
    COMPILE_OPTIONS -fsanitize-ignorelist=${PROJECT_SOURCE_DIR}/cmake/sanitize-ignore.txt)
endif()
