# core unit tests. The io tests reach the per-format functions through core's private
# io/formats.h, and the analysis's unit tests its steps through analysis/*.h, hence the extra
# include directory.
find_package(nlohmann_json 3 REQUIRED)

bluedart_add_test(mesh_test SOURCES mesh_test.cpp LIBS bluedart::core)
bluedart_add_test(shapes_test SOURCES shapes_test.cpp LIBS bluedart::core)
bluedart_add_test(sampler_test MEASURES SOURCES sampler_test.cpp LIBS bluedart::core)
bluedart_add_test(golden_output_test SOURCES golden_output_test.cpp LIBS bluedart::core)
bluedart_add_test(memory_budget_test SOURCES memory_budget_test.cpp LIBS bluedart::core)
bluedart_add_test(threads_test SOURCES threads_test.cpp LIBS bluedart::core)
target_include_directories(threads_test PRIVATE ${CMAKE_SOURCE_DIR}/core/src)  # dart thrower
bluedart_add_test(classification_test SOURCES classification_test.cpp LIBS bluedart::core)
bluedart_add_test(feature_detection_test MEASURES SOURCES feature_detection_test.cpp LIBS bluedart::core)
bluedart_add_test(sampler_data_test MEASURES SOURCES sampler_data_test.cpp LIBS bluedart::core)
bluedart_add_test(io_test SOURCES io_test.cpp LIBS bluedart::core GTest::gmock)
bluedart_add_test(subdivision_test SOURCES subdivision_test.cpp LIBS bluedart::core)
bluedart_add_test(geodesic_test MEASURES SOURCES geodesic_test.cpp LIBS bluedart::core)
bluedart_add_test(spacing_reference_test MEASURES SOURCES spacing_reference_test.cpp LIBS bluedart::core)
bluedart_add_test(refinement_test MEASURES SOURCES refinement_test.cpp LIBS bluedart::core)
bluedart_add_test(relaxation_test MEASURES SOURCES relaxation_test.cpp LIBS bluedart::core)
bluedart_add_test(planar_exact_test SOURCES planar_exact_test.cpp LIBS bluedart::core)

bluedart_add_test(gltf_io_test SOURCES gltf_io_test.cpp
  LIBS bluedart::core nlohmann_json::nlohmann_json)
target_include_directories(gltf_io_test PRIVATE ${CMAKE_SOURCE_DIR}/core/src)

bluedart_add_test(draco_io_test SOURCES draco_io_test.cpp LIBS bluedart::core)
target_include_directories(draco_io_test PRIVATE ${CMAKE_SOURCE_DIR}/core/src)

bluedart_add_test(gltf_points_test SOURCES gltf_points_test.cpp
  LIBS bluedart::core nlohmann_json::nlohmann_json)
target_include_directories(gltf_points_test PRIVATE ${CMAKE_SOURCE_DIR}/core/src)
bluedart_add_test(spectrum_test SOURCES spectrum_test.cpp LIBS bluedart::core)
bluedart_add_test(spectrum_svg_test SOURCES spectrum_svg_test.cpp LIBS bluedart::core)
# The analysis's steps, reached through core's private analysis/*.h.
foreach(unit spectrum_closest_point_test spectrum_fourier_test spectrum_searches_test)
  bluedart_add_test(${unit} SOURCES ${unit}.cpp LIBS bluedart::core)
  target_include_directories(${unit} PRIVATE ${CMAKE_SOURCE_DIR}/core/src)
endforeach()

# Draco in a child process: the test encodes its own crafted streams with the Draco library.
find_package(draco REQUIRED)
bluedart_add_test(draco_isolation_test SOURCES draco_isolation_test.cpp
  LIBS bluedart::core draco::draco_static)
target_include_directories(draco_isolation_test PRIVATE ${CMAKE_SOURCE_DIR}/core/src)
# Issue 21's point attributes through every writer and reader (it makes foreign Draco streams).
bluedart_add_test(point_attributes_io_test SOURCES point_attributes_io_test.cpp
  LIBS bluedart::core nlohmann_json::nlohmann_json draco::draco_static)
target_include_directories(point_attributes_io_test PRIVATE ${CMAKE_SOURCE_DIR}/core/src)

# Texture decoding (core's private io/image_decode.h); JPEGs are made with stb_image_write
# from the same Debian package as the decoder (BLUEDART_STB_INCLUDE_DIR, core/CMakeLists.txt).
bluedart_add_test(image_decode_test SOURCES image_decode_test.cpp LIBS bluedart::core)
target_include_directories(image_decode_test PRIVATE ${CMAKE_SOURCE_DIR}/core/src)
target_include_directories(image_decode_test SYSTEM PRIVATE ${BLUEDART_STB_INCLUDE_DIR})

# The pieces the restructuring made visible (issue 17), through core's private headers.
bluedart_add_test(core_pieces_test
  SOURCES count_control_test.cpp distance_fields_test.cpp gap_fill_test.cpp graph_assembly_test.cpp
          point_grid_test.cpp random_test.cpp shortest_paths_test.cpp topology_test.cpp
  LIBS bluedart::core)
target_include_directories(core_pieces_test PRIVATE ${CMAKE_SOURCE_DIR}/core/src)

# The attribute stage (its texture lookup reached through core's private attributes/*.h).
bluedart_add_test(attribute_transfer_test SOURCES attribute_transfer_test.cpp LIBS bluedart::core)
target_include_directories(attribute_transfer_test PRIVATE ${CMAKE_SOURCE_DIR}/core/src)
bluedart_add_test(attribute_readers_test SOURCES attribute_readers_test.cpp LIBS bluedart::core)

# The mesh writers (issue 22), every format through the readers and the Khronos validator.
bluedart_add_test(mesh_writer_test SOURCES mesh_writer_test.cpp LIBS bluedart::core)

# The remesh stage (issue 22).
bluedart_add_test(core_remesh_test SOURCES remesh_test.cpp LIBS bluedart::core)
# Cells of the remesh labelling that are no disk, through core's private remesh/*.h.
bluedart_add_test(remesh_cells_test SOURCES remesh_cells_test.cpp LIBS bluedart::core)
target_include_directories(remesh_cells_test PRIVATE ${CMAKE_SOURCE_DIR}/core/src)
