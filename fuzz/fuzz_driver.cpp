// A harness without libFuzzer (the GCC builds, every CI run): runs LLVMFuzzerTestOneInput on each
// file given (directories read recursively), then on random mutations of them for --seconds. Not
// coverage guided - the campaigns are scripts/fuzz.sh's, with libFuzzer - but the same harnesses,
// their seeds and the sanitizers on every commit. Mutations come from --seed alone, so a run that
// fails fails again; the input that failed is written to --crash-dir before the process dies.
//   fuzz_pcd [--seconds S] [--seed N] [--max-len BYTES] [--crash-dir DIR] FILE|DIR...
#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/common_interface_defs.h>
#endif

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

// The input being run, for the death handlers: they may only call async-signal-safe functions.
const std::vector<std::uint8_t>* g_current = nullptr;
char g_crash_path[4096] = "";

void write_current() {
  if (!g_current || g_crash_path[0] == 0) return;
  const int fd = ::open(g_crash_path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) return;
  std::size_t done = 0;
  while (done < g_current->size()) {
    const ssize_t n = ::write(fd, g_current->data() + done, g_current->size() - done);
    if (n <= 0) break;
    done += static_cast<std::size_t>(n);
  }
  ::close(fd);
  static const char said[] = "fuzz driver: the failing input is in ";
  (void)!::write(2, said, sizeof said - 1);
  (void)!::write(2, g_crash_path, std::strlen(g_crash_path));
  (void)!::write(2, "\n", 1);
}
void on_signal(int sig) {
  write_current();
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

void read_inputs(const std::filesystem::path& p, std::size_t max_len, std::vector<std::vector<std::uint8_t>>& out) {
  namespace fs = std::filesystem;
  if (fs::is_directory(p)) {
    std::vector<fs::path> files;
    for (const auto& e : fs::recursive_directory_iterator(p))
      if (e.is_regular_file()) files.push_back(e.path());
    std::sort(files.begin(), files.end());  // the same order on every machine: reproducible mutations
    for (const auto& f : files) read_inputs(f, max_len, out);
    return;
  }
  std::ifstream in(p, std::ios::binary);
  if (!in) {
    std::fprintf(stderr, "fuzz driver: cannot read %s\n", p.c_str());
    std::exit(2);
  }
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.size() > max_len) bytes.resize(max_len);
  out.push_back(std::move(bytes));
}

// One to eight of libFuzzer's simpler mutations: bits, bytes, "interesting" integers of 1-8 bytes
// (either byte order), erased, inserted or repeated ranges, a truncation, a splice with another input.
void mutate(std::vector<std::uint8_t>& b, const std::vector<std::vector<std::uint8_t>>& inputs, std::size_t max_len,
            std::mt19937_64& rng) {
  const auto below = [&](std::size_t n) { return n == 0 ? std::size_t{0} : static_cast<std::size_t>(rng() % n); };
  static constexpr std::uint64_t kInteresting[] = {0,          1,          0x7f,       0x80,       0xff,
                                                   0x7fff,     0x8000,     0xffff,     0x7fffffff, 0x80000000,
                                                   0xffffffff, ~0ull >> 1, ~0ull,      16,         64,
                                                   1000,       4096,       0xfffffffe, 0x40000000, 100000000};
  const int count = 1 + static_cast<int>(below(8));
  for (int k = 0; k < count; ++k) {
    switch (below(b.empty() ? 2 : 9)) {
      case 0:  // insert random bytes
      case 1: {
        const std::size_t at = below(b.size() + 1), n = 1 + below(16);
        std::vector<std::uint8_t> add(n);
        for (auto& x : add) x = static_cast<std::uint8_t>(rng());
        b.insert(b.begin() + static_cast<std::ptrdiff_t>(at), add.begin(), add.end());
        break;
      }
      case 2:
        b[below(b.size())] ^= static_cast<std::uint8_t>(1u << below(8));
        break;
      case 3:
        b[below(b.size())] = static_cast<std::uint8_t>(rng());
        break;
      case 4: {
        const std::size_t width = std::size_t{1} << below(4);  // 1, 2, 4, 8
        if (b.size() < width) break;
        std::uint64_t v = kInteresting[below(std::size(kInteresting))];
        if (below(2)) v = ~v + 1;  // and its negation
        const std::size_t at = below(b.size() - width + 1);
        const bool big_endian = below(2) != 0;
        for (std::size_t i = 0; i < width; ++i)
          b[at + i] = static_cast<std::uint8_t>(v >> (8 * (big_endian ? width - 1 - i : i)));
        break;
      }
      case 5: {  // erase a range
        const std::size_t at = below(b.size()), n = 1 + below(std::min<std::size_t>(b.size() - at, 64));
        b.erase(b.begin() + static_cast<std::ptrdiff_t>(at), b.begin() + static_cast<std::ptrdiff_t>(at + n));
        break;
      }
      case 6: {  // repeat a range in place
        const std::size_t at = below(b.size()), n = 1 + below(std::min<std::size_t>(b.size() - at, 256));
        const std::vector<std::uint8_t> piece(b.begin() + static_cast<std::ptrdiff_t>(at),
                                              b.begin() + static_cast<std::ptrdiff_t>(at + n));
        b.insert(b.begin() + static_cast<std::ptrdiff_t>(at), piece.begin(), piece.end());
        break;
      }
      case 7:  // truncate
        b.resize(below(b.size()));
        break;
      default: {  // splice: this input's head, another's tail
        const auto& other = inputs[below(inputs.size())];
        if (other.empty()) break;
        const std::size_t cut = below(b.size()), from = below(other.size());
        b.resize(cut);
        b.insert(b.end(), other.begin() + static_cast<std::ptrdiff_t>(from), other.end());
        break;
      }
    }
    if (b.size() > max_len) b.resize(max_len);
  }
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 0;
  std::uint64_t seed = 1;
  std::size_t max_len = 262144;
  std::string crash_dir = ".";
  std::vector<std::string> paths;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "fuzz driver: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--seconds")
      seconds = std::stod(value());
    else if (a == "--seed")
      seed = std::stoull(value());
    else if (a == "--max-len")
      max_len = std::stoull(value());
    else if (a == "--crash-dir")
      crash_dir = value();
    else if (a.rfind("--", 0) == 0) {
      std::fprintf(stderr, "fuzz driver: unknown option %s\n", a.c_str());
      return 2;
    } else
      paths.push_back(a);
  }
  std::vector<std::vector<std::uint8_t>> inputs;
  for (const auto& p : paths) read_inputs(p, max_len, inputs);
  if (inputs.empty()) inputs.emplace_back();  // mutations of nothing, then

  const std::string name = std::filesystem::path(argv[0]).filename().string();
  std::snprintf(g_crash_path, sizeof g_crash_path, "%s/crash-%s-seed%llu", crash_dir.c_str(), name.c_str(),
                static_cast<unsigned long long>(seed));
  for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) ::signal(sig, on_signal);
#if defined(__SANITIZE_ADDRESS__)
  __sanitizer_set_death_callback(write_current);
#endif

  std::uint64_t executions = 0;
  for (const auto& input : inputs) {
    g_current = &input;
    LLVMFuzzerTestOneInput(input.data(), input.size());
    ++executions;
  }
  std::mt19937_64 rng(seed);
  std::vector<std::uint8_t> buffer;
  g_current = &buffer;
  const auto start = std::chrono::steady_clock::now();
  const auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  while (elapsed() < seconds) {
    buffer = inputs[static_cast<std::size_t>(rng() % inputs.size())];
    mutate(buffer, inputs, max_len, rng);
    LLVMFuzzerTestOneInput(buffer.data(), buffer.size());
    ++executions;
  }
  g_current = nullptr;
  std::printf("%s: %zu inputs, %llu executions in %.1f s (seed %llu), no findings\n", name.c_str(), inputs.size(),
              static_cast<unsigned long long>(executions), elapsed(), static_cast<unsigned long long>(seed));
  return 0;
}
