# CMake generated Testfile for 
# Source directory: /work/main/tests/core
# Build directory: /work/main/build/tests/core
# 
# This file includes the relevant testing commands required for 
# testing this directory and lists subdirectories to be tested as well.
include("/work/main/build/tests/core/mesh_test[1]_include.cmake")
include("/work/main/build/tests/core/shapes_test[1]_include.cmake")
include("/work/main/build/tests/core/sampler_test[1]_include.cmake")
include("/work/main/build/tests/core/classification_test[1]_include.cmake")
include("/work/main/build/tests/core/sampler_data_test[1]_include.cmake")
include("/work/main/build/tests/core/io_test[1]_include.cmake")
include("/work/main/build/tests/core/subdivision_test[1]_include.cmake")
include("/work/main/build/tests/core/gltf_io_test[1]_include.cmake")
include("/work/main/build/tests/core/draco_io_test[1]_include.cmake")
include("/work/main/build/tests/core/gltf_points_test[1]_include.cmake")
include("/work/main/build/tests/core/spectrum_test[1]_include.cmake")
include("/work/main/build/tests/core/spectrum_svg_test[1]_include.cmake")
