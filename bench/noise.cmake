# libnoise (Debian: libnoise-dev): /usr/include/libnoise/noise.h, /usr/lib/libnoise.so.
find_path(PARVO_LIBNOISE_INCLUDE libnoise/noise.h REQUIRED)
find_library(PARVO_LIBNOISE_LIBRARY noise REQUIRED)
target_include_directories(${name} SYSTEM PRIVATE ${PARVO_LIBNOISE_INCLUDE})
target_link_libraries(${name} PRIVATE ${PARVO_LIBNOISE_LIBRARY} TBB::tbb)
