// The tinygltf implementation, compiled once inside core. Built with TINYGLTF_NO_STB_IMAGE,
// TINYGLTF_NO_STB_IMAGE_WRITE and TINYGLTF_NO_EXTERNAL_IMAGE (see core/CMakeLists.txt): no image
// codec is linked and no image URI is ever opened. Only the gltf_*.cpp files use the library.
#define TINYGLTF_IMPLEMENTATION
#include <tiny_gltf.h>
