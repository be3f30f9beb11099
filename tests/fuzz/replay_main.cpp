// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// Replays files through LLVMFuzzerTestOneInput without libFuzzer (any
// compiler): replay [--expect-valid] <file-or-dir>... ; every regular file
// in a directory is one input. Fails if no input was found, and with
// --expect-valid if an input did not validate and run init/update/plan to
// the end (the seed corpus holds real packs: if this fails after a pack
// format change, regenerate it with tests/fuzz/make_corpus). Used by CTest.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);
extern "C" int sarrt_fuzz_last_depth();
// The structure-aware mutators call libFuzzer's; never called by the replay.
extern "C" __attribute__((weak)) std::size_t LLVMFuzzerMutate(std::uint8_t*, std::size_t size, std::size_t) {
  return size;
}

namespace {
bool run_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) {
    std::fprintf(stderr, "replay: cannot open %s\n", p.c_str());
    return false;
  }
  const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
  return true;
}
}  // namespace

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  int n = 0;
  bool expect_valid = false;
  for (int a = 1; a < argc; ++a) {
    if (std::string(argv[a]) == "--expect-valid") {
      expect_valid = true;
      continue;
    }
    const fs::path p = argv[a];
    std::vector<fs::path> files;
    if (fs::is_directory(p)) {
      for (const auto& e : fs::directory_iterator(p))
        if (e.is_regular_file() && e.path().filename().string()[0] != '.') files.push_back(e.path());
    } else {
      files.push_back(p);
    }
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
      if (!run_file(f)) return 1;
      ++n;
      if (expect_valid && sarrt_fuzz_last_depth() != 3) {
        std::fprintf(stderr, "replay: %s stopped at depth %d (0 refused by validate_pack, 1 init failed, 2 a call "
                     "after init); a seed must run through: regenerate with tests/fuzz/make_corpus\n",
                     f.c_str(), sarrt_fuzz_last_depth());
        return 1;
      }
    }
  }
  std::printf("replay: %d inputs, no crash\n", n);
  return n > 0 ? 0 : 1;
}
