# bench/sat.cpp compares against OpenCV's cv::integral.
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
target_link_libraries(${name} PRIVATE ${OpenCV_LIBS})
