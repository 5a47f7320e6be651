# bluedart::core — the library: mesh, subdivision, classification, geodesics, sampler,
# spectrum, mesh/point-set I/O.
add_library(bluedart_core
  src/classification.cpp
  src/error.cpp
  src/geodesic.cpp
  src/mesh.cpp
  src/sampler.cpp
  src/shapes.cpp
  src/subdivision.cpp
  src/io/mesh_io.cpp
  src/io/obj.cpp
  src/io/ply.cpp
  src/io/off.cpp
  src/io/xyz.cpp
  src/io/gltf_placeholder.cpp
)
add_library(bluedart::core ALIAS bluedart_core)
target_include_directories(bluedart_core
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_features(bluedart_core PUBLIC cxx_std_23)
target_compile_options(bluedart_core PRIVATE -Wall -Wextra)
target_link_libraries(bluedart_core PUBLIC Eigen3::Eigen)
