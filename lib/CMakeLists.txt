# The library in layers (docs/architecture.md). Each folder lib/<layer>/ is an object library
# that sees only its own headers and those of the layers it links, so a lower layer that
# includes a higher layer's header fails to compile (tests/layers checks that it does).
# Public headers are lib/<layer>/include/parvo/*.h; lib/core/detail/ holds the few internals
# shared upward inside the build (never installed).
set(PARVO_LAYERS core io ocio pyramid sat normal solid texfile sample render scene jobs)
set(PARVO_LAYERS ${PARVO_LAYERS} PARENT_SCOPE)
# Kernels for one architecture are named by it: *_x86.cpp, *_avx2.cpp and *_avx512.cpp hold x86
# intrinsics and are built only for x86-64; *_neon.cpp only for arm64. Everything else is
# portable C++ and builds for both (docs/architecture.md, "Portability").
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  set(PARVO_ARCH x86)
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64|ARM64)$")
  set(PARVO_ARCH neon)
else()
  message(FATAL_ERROR "parvo builds for x86-64 and arm64, not ${CMAKE_SYSTEM_PROCESSOR}")
endif()
function(parvo_layer name)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/src/*.cpp)
  if(NOT PARVO_ARCH STREQUAL x86)
    list(FILTER sources EXCLUDE REGEX "_(x86|avx2|avx512)\\.cpp$")
  endif()
  if(NOT PARVO_ARCH STREQUAL neon)
    list(FILTER sources EXCLUDE REGEX "_neon\\.cpp$")
  endif()
  add_library(parvo_${name} OBJECT ${sources})
  target_include_directories(parvo_${name}
    PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/${name}/include>
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/${name}/src)
  target_compile_options(parvo_${name} PRIVATE -O3)
  target_link_libraries(parvo_${name} PUBLIC ${ARGN})
endfunction()

# libdeflate (Debian 12 ships no CMake config for it): EXR ZIP, TIFF and PNG streams.
find_path(PARVO_DEFLATE_INCLUDE libdeflate.h REQUIRED)
find_library(PARVO_DEFLATE_LIBRARY deflate REQUIRED)
find_package(TIFF REQUIRED)
# zlib (CMake's FindZLIB): PNG's deflate in bands (libdeflate cannot end a stream on a sync flush).
find_package(ZLIB REQUIRED)
find_package(tinyobjloader CONFIG REQUIRED)
# xxHash (header only, XXH_INLINE_ALL): build keys' input checksums (jobs/src/build_key.cpp).
find_path(PARVO_XXHASH_INCLUDE xxhash.h REQUIRED)

parvo_layer(core TBB::tbb Imath::Imath fmt::fmt)
target_include_directories(parvo_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/core/detail>)
parvo_layer(io parvo_core)
target_include_directories(parvo_io SYSTEM PRIVATE ${PARVO_DEFLATE_INCLUDE})
target_link_libraries(parvo_io PRIVATE OpenEXR::OpenEXR TIFF::TIFF ZLIB::ZLIB tinyobjloader::tinyobjloader)
# OpenColorIO in its own layer beside io (never through OIIO): the config, names, conversions.
parvo_layer(ocio parvo_core)
if(PARVO_OCIO)
  # Debian 12 puts OpenColorIOConfig.cmake straight in /usr/share/cmake, where find_package does
  # not look; its pkg-config file is where pkg-config looks.
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(PARVO_OCIO_PC REQUIRED IMPORTED_TARGET OpenColorIO)
  target_sources(parvo_ocio PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/ocio/src/opencolorio/ocio_config.cpp)
  target_link_libraries(parvo_ocio PRIVATE PkgConfig::PARVO_OCIO_PC)
  set(parvo_ocio_link PkgConfig::PARVO_OCIO_PC)
  set(PARVO_PC_OCIO " OpenColorIO")
else()
  target_sources(parvo_ocio PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/ocio/src/none/ocio_config.cpp)
  set(parvo_ocio_link "")
  set(PARVO_PC_OCIO "")
endif()
parvo_layer(pyramid parvo_core)
parvo_layer(sat parvo_io)
parvo_layer(normal parvo_pyramid)
parvo_layer(solid parvo_io)
parvo_layer(texfile parvo_pyramid parvo_io)
# OpenSSL's libcrypto: SHA-1 for maketx's pixel fingerprint (SHA-NI where the CPU has it).
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
target_link_libraries(parvo_texfile PRIVATE OpenEXR::OpenEXR OpenSSL::Crypto)
parvo_layer(sample parvo_texfile parvo_sat)
parvo_layer(render parvo_sample parvo_normal parvo_solid)
parvo_layer(scene parvo_render nlohmann_json::nlohmann_json)
parvo_layer(jobs parvo_scene parvo_ocio)
target_include_directories(parvo_jobs SYSTEM PRIVATE ${PARVO_XXHASH_INCLUDE})
# sat_io.cpp keeps the table's description as JSON text in the file; nothing public sees it.
target_link_libraries(parvo_sat PRIVATE nlohmann_json::nlohmann_json OpenEXR::OpenEXR)

# Noise and solid kernels: comparisons and square roots in vectorised loops need
# -fno-trapping-math and -fno-math-errno. Neither changes a value (they drop FP exception
# flags and errno as side effects), so results stay bit-identical.
file(GLOB parvo_noise_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/solid/src/*.cpp)
set_source_files_properties(${parvo_noise_sources} PROPERTIES COMPILE_OPTIONS "-fno-trapping-math;-fno-math-errno")
# sqrt without errno vectorizes (the argument is always >= 1 there); results are unchanged.
set_source_files_properties(normal/src/normal.cpp normal/src/normal_kernels.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)

# libparvo: every layer's objects; the one target users link (parvo::parvo).
set(parvo_objects)
set(parvo_build_includes)
foreach(layer ${PARVO_LAYERS})
  list(APPEND parvo_objects $<TARGET_OBJECTS:parvo_${layer}>)
  list(APPEND parvo_build_includes $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/${layer}/include>)
endforeach()
add_library(parvo ${parvo_objects})
add_library(parvo::parvo ALIAS parvo)
target_include_directories(parvo PUBLIC ${parvo_build_includes}
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/core/detail>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# Public headers include nlohmann JSON (json.h); TBB is public as tools share its thread pool.
target_link_libraries(parvo PUBLIC TBB::tbb nlohmann_json::nlohmann_json
  PRIVATE Imath::Imath fmt::fmt OpenEXR::OpenEXR OpenEXR::OpenEXRUtil OpenEXR::OpenEXRCore ${PARVO_DEFLATE_LIBRARY} OpenSSL::Crypto TIFF::TIFF ZLIB::ZLIB tinyobjloader::tinyobjloader ${parvo_ocio_link} ${CMAKE_DL_LIBS})

# libparvo_oiio.so: everything that needs OpenImageIO or OpenVDB, dlopened on first use so that
# OpenEXR-only runs skip loading OIIO's 260 libraries (src/oiio_plugin.h). It carries its own
# copy of the core objects it uses; --exclude-libs keeps those from being exported (not
# -fvisibility=hidden: OpenVDB's templates keep static members that must stay shared).
if(PARVO_OIIO)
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
endif()
# Where oiio_load.cpp looks for it: beside installed tools, in this build tree, in the prefix.
file(RELATIVE_PATH parvo_plugin_from_bindir ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_LIBDIR}/parvo)
set_source_files_properties(io/src/oiio_load.cpp PROPERTIES COMPILE_DEFINITIONS
  "PARVO_OIIO=$<BOOL:${PARVO_OIIO}>;PARVO_PLUGIN_FROM_BINDIR=\"${parvo_plugin_from_bindir}\";PARVO_PLUGIN_BUILD_DIR=\"${PROJECT_BINARY_DIR}/lib/parvo\";PARVO_BUILD_ROOT=\"${PROJECT_BINARY_DIR}\";PARVO_PLUGIN_INSTALL_DIR=\"${CMAKE_INSTALL_FULL_LIBDIR}/parvo\"")
# A sanitized library needs the sanitizer runtimes wherever it is linked, find_package included.
if(PARVO_SANITIZE)
  target_link_options(parvo INTERFACE -fsanitize=address,undefined)
endif()
set_target_properties(parvo PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
  EXPORT_NAME parvo)

install(TARGETS parvo EXPORT parvoTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
foreach(layer ${PARVO_LAYERS})
  install(DIRECTORY ${layer}/include/parvo DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endforeach()
install(EXPORT parvoTargets NAMESPACE parvo:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/parvo)
get_target_property(PARVO_LIBRARY_TYPE parvo TYPE)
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
if(PARVO_OIIO AND PARVO_SANITIZE AND CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  set_source_files_properties(oiio/oiio_vdb.cpp PROPERTIES
    COMPILE_OPTIONS -fsanitize-ignorelist=${PROJECT_SOURCE_DIR}/cmake/sanitize-ignore.txt)
endif()
