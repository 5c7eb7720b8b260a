find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)

rsoi_add_plugin(fixture_metrics MANIFEST plugin.json SOURCES src/fixture_metrics.cpp
                LINK rsoi_phantom nlohmann_json::nlohmann_json ${OpenCV_LIBS})
target_include_directories(fixture_metrics SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
add_dependencies(fixture_metrics rsoi_data)
