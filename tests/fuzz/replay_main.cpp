// The fuzz targets without libFuzzer: runs LLVMFuzzerTestOneInput on every file named on the
// command line, or in a folder named there, so that the committed corpus and the regression
// inputs of each finding go through the same entry point in the ordinary build (ctest
// fuzz_replay_*). A crash or a finding aborts; the exit code is non-zero when an argument
// names nothing, so that a moved folder does not pass silently.
#include <dirent.h>
#include <sys/stat.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

namespace {

void collect(const std::string &path, std::vector<std::string> &files) {
  struct stat st;
  if (stat(path.c_str(), &st) != 0) return;
  if (!S_ISDIR(st.st_mode)) {
    files.push_back(path);
    return;
  }
  DIR *d = opendir(path.c_str());
  if (!d) return;
  std::vector<std::string> names;
  while (dirent *e = readdir(d))
    if (e->d_name[0] != '.') names.push_back(e->d_name);
  closedir(d);
  std::sort(names.begin(), names.end());
  for (const std::string &n : names) collect(path + "/" + n, files);
}

}  // namespace

int main(int argc, char **argv) {
  int status = 0;
  long inputs = 0;
  for (int i = 1; i < argc; ++i) {
    std::vector<std::string> files;
    collect(argv[i], files);
    if (files.empty()) {
      std::fprintf(stderr, "%s: no input there\n", argv[i]);
      status = 1;
    }
    for (const std::string &f : files) {
      std::ifstream in(f, std::ios::binary);
      const std::vector<char> bytes((std::istreambuf_iterator<char>(in)),
                                    std::istreambuf_iterator<char>());
      std::fprintf(stderr, "%s (%zu bytes)\n", f.c_str(), bytes.size());
      // A copy of exactly the input's size, as libFuzzer gives it: a read past its end is one
      // past the allocation.
      std::vector<uint8_t> data(bytes.begin(), bytes.end());
      LLVMFuzzerTestOneInput(data.data(), data.size());
      ++inputs;
    }
  }
  std::fprintf(stderr, "%ld inputs replayed\n", inputs);
  return status;
}
