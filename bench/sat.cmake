# bench/sat.cpp compares against OpenCV's cv::integral.
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
target_link_libraries(${name} PRIVATE ${OpenCV_LIBS})
# OpenCV 4.6's headers mix enum types, which C++20 deprecates: not our warnings.
target_compile_options(${name} PRIVATE -Wno-deprecated-enum-enum-conversion)
