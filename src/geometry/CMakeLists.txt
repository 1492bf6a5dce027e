afford_add_library(geometry SOURCES primitive.cc properties.cc polygon.cc polygon_hull.cc DEPS afford::core Eigen3::Eigen)
afford_add_test(geometry_test SOURCES geometry_test.cc DEPS afford::geometry)
# No FMA contraction in the polygon module's shared part (DECISIONS 23): perception (built
# for baseline x86-64, no FMA) and geometry (-march=native) call the same hull,
# area and crossing test and must get the same bits.
set_source_files_properties(polygon_hull.cc PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
