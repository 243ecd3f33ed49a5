# texsys measures against OIIO's TextureSystem in process.
target_link_libraries(${name} PRIVATE OpenImageIO::OpenImageIO TBB::tbb nlohmann_json::nlohmann_json)
