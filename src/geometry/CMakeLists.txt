afford_add_library(geometry SOURCES primitive.cc properties.cc polygon.cc DEPS afford::core Eigen3::Eigen)
afford_add_test(geometry_test SOURCES geometry_test.cc DEPS afford::geometry)
