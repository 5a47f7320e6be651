// Runs a libFuzzer-style target without libFuzzer.
//   fuzz_driver FILE...                       run the target once on each file
//   fuzz_driver --mutate N [--seed S] [FILE...]
//                                             N runs on random mutations (byte flips, cuts,
//                                             insertions, duplicated chunks) of the files and
//                                             of built-in seeds (small OBJ/OFF/PLY/XYZ texts)
// Exit status 0 when every run returned; a crash aborts the process.

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

int run(const std::string& bytes) {
  return LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()),
                                bytes.size());
}

std::vector<std::string> builtin_seeds() {
  std::vector<std::string> seeds;
  seeds.push_back("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3/1/1 4//2\n"
                  "f -1 -2 -3 -4\n");
  seeds.push_back("COFF\n# tetrahedron\n4 4 6\n0 0 0 255 0 0\n1 0 0 0 255 0\n0 1 0 0 0 255\n"
                  "0 0 1 9 9 9\n3 0 2 1\n3 0 1 3\n3 0 3 2\n4 1 2 3 0\n");
  seeds.push_back("ply\nformat ascii 1.0\ncomment x\nelement vertex 4\nproperty float x\n"
                  "property float y\nproperty float z\nproperty uchar class\n"
                  "property float radius\nelement face 2\nproperty list uchar int vertex_indices\n"
                  "end_header\n0 0 0 0 0.1\n1 0 0 1 0.2\n1 1 0 2 0.3\n0 1 0 0 0.4\n3 0 1 2\n"
                  "4 0 1 2 3\n");
  std::string binary =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
      "property float y\nproperty float z\nelement face 1\n"
      "property list uchar uint vertex_indices\nend_header\n";
  const float coordinates[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  binary.append(reinterpret_cast<const char*>(coordinates), sizeof coordinates);
  binary.push_back(3);
  const std::uint32_t indices[3] = {0, 1, 2};
  binary.append(reinterpret_cast<const char*>(indices), sizeof indices);
  seeds.push_back(binary);
  seeds.push_back("# points\n0 0 0 0 0 1\n1 0 0 0 0 1\n0.5, 1, 0, 0, 0, 1\n");
  return seeds;
}

std::string mutate(std::string bytes, std::mt19937_64& random) {
  const int edits = 1 + static_cast<int>(random() % 6);
  for (int e = 0; e < edits; ++e) {
    const std::size_t size = bytes.size();
    const std::size_t at = size == 0 ? 0 : random() % size;
    switch (random() % 5) {
      case 0:  // flip one byte
        if (size > 0) bytes[at] = static_cast<char>(random());
        break;
      case 1:  // cut the tail
        bytes.resize(at);
        break;
      case 2:  // insert random bytes
        bytes.insert(at, std::string(1 + random() % 8, static_cast<char>(random())));
        break;
      case 3:  // duplicate a chunk
        if (size > 0) bytes.insert(at, bytes.substr(random() % size, 1 + random() % 64));
        break;
      case 4:  // replace a digit run by a large number
        if (size > 0) bytes.insert(at, std::to_string(random()));
        break;
    }
  }
  return bytes;
}

}  // namespace

int main(int argc, char** argv) {
  long iterations = 0;
  std::uint64_t seed = 1;
  std::vector<std::string> inputs;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--mutate" && i + 1 < argc) {
      iterations = std::atol(argv[++i]);
    } else if (arg == "--seed" && i + 1 < argc) {
      seed = std::strtoull(argv[++i], nullptr, 10);
    } else {
      std::ifstream file(arg, std::ios::binary);
      if (!file) {
        std::fprintf(stderr, "fuzz_driver: cannot read %s\n", arg.c_str());
        return 2;
      }
      inputs.emplace_back(std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>());
    }
  }
  for (const std::string& input : inputs) run(input);
  if (iterations <= 0) return 0;
  for (std::string& seed_bytes : builtin_seeds()) inputs.push_back(std::move(seed_bytes));
  std::mt19937_64 random(seed);
  for (long i = 0; i < iterations; ++i) {
    run(mutate(inputs[random() % inputs.size()], random));
  }
  std::printf("fuzz_driver: %ld mutated inputs, seed %llu: ok\n", iterations,
              static_cast<unsigned long long>(seed));
  return 0;
}
