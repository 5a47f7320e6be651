# bluedart::core — the library: mesh, subdivision, classification, geodesics, sampler,
# spectrum, mesh/point-set I/O.

# Format libraries, used only by the files in src/io/. tinygltf is compiled here from its
# header (src/io/tinygltf_impl.cpp) instead of linking Debian's libtinygltf.so, so that image
# decoding is compiled out and the sanitizer and fuzzer builds instrument the parser too; its
# implementation needs the nlohmann JSON header (only that one file includes it).
find_package(TinyGLTF REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(draco REQUIRED)
# stb_image (Debian libstb-dev), for PNG and JPEG textures: compiled here from its header
# (src/io/stb_image_impl.cpp, PNG and JPEG only), not linked from libstb.so, for the same reasons.
find_path(BLUEDART_STB_INCLUDE_DIR stb_image.h PATH_SUFFIXES stb REQUIRED
  DOC "directory of stb_image.h (Debian libstb-dev: /usr/include/stb)")

add_library(bluedart_core
  # The facade: sample() runs the stages below in order.
  src/sampler.cpp
  src/memory_estimate.cpp
  src/common/error.cpp
  # mesh/: the input mesh, its checks and the built-in shapes.
  src/mesh/mesh.cpp
  src/mesh/shapes.cpp
  src/mesh/cad_shapes.cpp
  src/mesh/topology.cpp
  # features/: vertex classes and curvatures (eq. 1-2).
  src/features/classification.cpp
  src/features/crease_curves.cpp
  src/features/feature_transfer.cpp
  # domain/: M_sub, the set of candidate positions, and its graph.
  src/domain/surface_graph.cpp
  src/domain/shortest_paths.cpp
  src/domain/subdivision.cpp
  src/domain/refinement.cpp
  src/domain/sampling_domain.cpp
  # sampling/: dart throwing and what follows it.
  src/sampling/throw_order.cpp
  src/sampling/dart_thrower.cpp
  src/sampling/deferred_lowering.cpp
  src/sampling/count_control.cpp
  src/sampling/gap_fill.cpp
  src/sampling/relaxation.cpp
  # remesh/: the samples as the vertices of a triangle mesh (labelling, dual, repairs, flips).
  src/remesh/labelling.cpp
  src/remesh/dual.cpp
  src/remesh/cell_repair.cpp
  src/remesh/feature_snap.cpp
  src/remesh/flips.cpp
  src/remesh/angle_repair.cpp
  src/remesh/collapse_split.cpp
  src/remesh/measure.cpp
  src/remesh/smoothing.cpp
  src/remesh/remesh.cpp
  # attributes/: per-sample UVs, colours and materials from the source triangle.
  src/attributes/attribute_transfer.cpp
  src/attributes/srgb.cpp
  src/attributes/texture_lookup.cpp
  # analysis/: the spectral analysis (analyze() in spectrum.cpp, its steps beside it).
  src/analysis/analysis_domain.cpp
  src/analysis/closest_point_grid.cpp
  src/analysis/differential_histogram.cpp
  src/analysis/direct_fourier.cpp
  src/analysis/graph_search.cpp
  src/analysis/point_location.cpp
  src/analysis/point_search.cpp
  src/analysis/radial_curves.cpp
  src/analysis/spectrum.cpp
  # io/: one reader and one writer file per format behind the mesh_io.h facade.
  src/io/draco_reader.cpp
  src/io/draco_writer.cpp
  src/io/isolated.cpp
  src/io/gltf_document.cpp
  src/io/gltf_materials.cpp
  src/io/gltf_reader.cpp
  src/io/gltf_writer.cpp
  src/io/image_decode.cpp
  src/io/mesh_io.cpp
  src/io/obj.cpp
  src/io/off.cpp
  src/io/ply_reader.cpp
  src/io/ply_writer.cpp
  src/io/spectrum_svg.cpp
  src/io/stb_image_impl.cpp
  src/io/tinygltf_impl.cpp
  src/io/xyz.cpp
)
add_library(bluedart::core ALIAS bluedart_core)
target_include_directories(bluedart_core
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_features(bluedart_core PUBLIC cxx_std_23)
target_compile_options(bluedart_core PRIVATE -Wall -Wextra)
target_link_libraries(bluedart_core PUBLIC Eigen3::Eigen)
# The library's units share one precompiled header (its private definitions keep other targets
# from reusing it). The two implementation units of third-party headers include neither set.
bluedart_precompile_headers(bluedart_core ${BLUEDART_PCH_STD} ${BLUEDART_PCH_EIGEN})
set_source_files_properties(src/io/tinygltf_impl.cpp src/io/stb_image_impl.cpp PROPERTIES
  SKIP_PRECOMPILE_HEADERS ON)

# tinygltf: header and configuration only (no link to the shared library, see above).
target_include_directories(bluedart_core SYSTEM PRIVATE
  $<TARGET_PROPERTY:TinyGLTF::TinyGLTF,INTERFACE_INCLUDE_DIRECTORIES>)
# stb_image: its header only (image_decode.cpp and the implementation file include it).
target_include_directories(bluedart_core SYSTEM PRIVATE ${BLUEDART_STB_INCLUDE_DIR})
if(BLUEDART_SANITIZE)
  # A PNG whose first IDAT chunk is empty (legal) makes stb_image 2.27 call memcpy(NULL, p, 0):
  # undefined by the letter of C, harmless in glibc, and not ours to patch; UBSan's nonnull
  # check would stop every such input. All other checks stay on for stb_image.
  set_source_files_properties(src/io/stb_image_impl.cpp PROPERTIES
    COMPILE_OPTIONS -fno-sanitize=nonnull-attribute)
endif()
target_compile_definitions(bluedart_core PRIVATE
  TINYGLTF_NO_STB_IMAGE TINYGLTF_NO_STB_IMAGE_WRITE TINYGLTF_NO_EXTERNAL_IMAGE
  BLUEDART_VERSION="${PROJECT_VERSION}")
target_link_libraries(bluedart_core PRIVATE nlohmann_json::nlohmann_json draco::draco_static)
