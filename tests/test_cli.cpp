// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// Tests of the afdmesh command line: outputs written, exit codes, messages.
#include <afd/mesher.h>
#include <afd/version.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

// AddressSanitizer reserves terabytes of address space for its shadow memory (so
// `ulimit -v` stops it before main) and roughly doubles the heap: the memory tests
// measure the real program and skip under it (scripts/sanitize.sh).
#if defined(__SANITIZE_ADDRESS__)
#define AFD_UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define AFD_UNDER_ASAN 1
#endif
#endif

namespace
{
  struct CliRun
  {
    int         code = -1;
    std::string output; // stdout and stderr
  };

  /// Runs afdmesh with `args` through the shell, after `before` (shell commands).
  CliRun afdmesh(const std::string &args, const std::string &before = "")
  {
    const std::string cmd = before + std::string(AFD_CLI_PATH) + " " + args + " 2>&1";
    CliRun            r;
    FILE             *pipe = popen(cmd.c_str(), "r");
    if (!pipe)
      return r;
    char buf[4096];
    while (std::size_t n = std::fread(buf, 1, sizeof buf, pipe))
      r.output.append(buf, n);
    const int status = pclose(pipe);
    r.code           = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
  }

  std::string temp_dir()
  {
    const char *t   = std::getenv("TMPDIR");
    std::string dir = std::string(t ? t : "/tmp") + "/afd_cli_test_" + std::to_string(::getpid());
    std::system(("mkdir -p " + dir).c_str());
    return dir;
  }

  std::string read_file(const std::string &path)
  {
    std::ifstream     in(path);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

  void write_file(const std::string &path, const std::string &text)
  {
    std::ofstream(path) << text;
  }

  const std::string examples = std::string(AFD_SOURCE_DIR) + "/examples/inputs/";

  /// Runs afdmesh with `args` (no shell), its stderr into `log`; returns the exit code
  /// and the child's own peak resident set in bytes (wait4).
  std::pair<int, double> afdmesh_peak(const std::vector<std::string> &args, const std::string &log)
  {
    std::vector<std::string> all = {AFD_CLI_PATH};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char *> argv;
    for (std::string &a : all)
      argv.push_back(a.data());
    argv.push_back(nullptr);
    const pid_t pid = ::fork();
    if (pid == 0)
      {
        if (std::freopen(log.c_str(), "w", stderr) == nullptr)
          std::_Exit(127);
        ::execv(argv[0], argv.data());
        std::_Exit(127);
      }
    int    status = 0;
    rusage usage{};
    ::wait4(pid, &status, 0, &usage);
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, 1024.0 * static_cast<double>(usage.ru_maxrss)};
  }

  /// The bytes after `key` in `text` ("1.5 GiB": a number, then bytes, KiB, MiB or
  /// GiB), or -1.
  double bytes_after(const std::string &text, const std::string &key)
  {
    const auto at = text.find(key);
    if (at == std::string::npos)
      return -1;
    char              unit[8] = "";
    double            x       = 0;
    const int         n       = std::sscanf(text.c_str() + at + key.size(), "%lf %7s", &x, unit);
    const std::string u       = unit;
    const double      scale   = u == "bytes" ? 1.0
                                : u == "KiB" ? 1024.0
                                : u == "MiB" ? 1024.0 * 1024.0
                                : u == "GiB" ? 1024.0 * 1024.0 * 1024.0
                                             : -1;
    return n == 2 ? x * scale : -1;
  }
} // namespace

TEST(Cli, HelpListsTheOptions)
{
  const CliRun r = afdmesh("--help");
  EXPECT_EQ(r.code, 0);
  for (const char *flag :
       {"--h", "--density", "--report", "--quiet", "--output", "--max-elements", "--check"})
    EXPECT_NE(r.output.find(flag), std::string::npos) << flag;
}

TEST(Cli, VersionPrintsTheProjectVersion)
{
  const CliRun r = afdmesh("--version");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(r.output, std::string("afdmesh ") + AFD_VERSION_STRING + "\n");
  EXPECT_EQ(r.output, "afdmesh " + std::to_string(AFD_VERSION_MAJOR) + "." +
                          std::to_string(AFD_VERSION_MINOR) + "." + std::to_string(AFD_VERSION_PATCH) + "\n");
}

TEST(Cli, ThreadsAndPartsMakeTheSameMeshForEveryThreadCount)
{
  // 0.01 asks for about 23 000 triangles: 11 parts of 2000.
  const std::string dir = temp_dir();
  for (const char *threads : {"1", "2"})
    {
      const CliRun r = afdmesh(examples + "unit_square.json --h 0.01 --part-triangles 2000 --threads " +
                               threads + " -q --check -o " + dir + "/t" + threads + ".msh --report " + dir +
                               "/t" + threads + ".json");
      ASSERT_EQ(r.code, 0) << r.output;
    }
  EXPECT_EQ(read_file(dir + "/t1.msh"), read_file(dir + "/t2.msh"));
  const std::string report = read_file(dir + "/t2.json");
  EXPECT_NE(report.find("\"parts\": 11"), std::string::npos) << report;
  EXPECT_NE(report.find("\"threads\": 2"), std::string::npos) << report;
  CliRun bad = afdmesh(examples + "unit_square.json --h 0.1 --threads -1");
  EXPECT_EQ(bad.code, 2) << bad.output;
  EXPECT_NE(bad.output.find("--threads: must be a whole number >= 0 (got -1)"), std::string::npos)
      << bad.output;
  bad = afdmesh(examples + "unit_square.json --h 0.1 --part-triangles -5");
  EXPECT_EQ(bad.code, 2) << bad.output;
  EXPECT_NE(bad.output.find("--part-triangles: must be >= 0 (got -5)"), std::string::npos) << bad.output;
}

TEST(Cli, WritesEveryRequestedFormatAndTheReport)
{
  const std::string dir = temp_dir();
  const CliRun      r   = afdmesh(examples + "unit_square.json --h 0.1 -o " + dir + "/m.msh -o " + dir +
                                  "/m.vtu -o " + dir + "/m.svg --report " + dir + "/r.json --check");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(read_file(dir + "/m.msh").find("$MeshFormat\n4.1"), std::string::npos);
  EXPECT_NE(read_file(dir + "/m.vtu").find("UnstructuredGrid"), std::string::npos);
  EXPECT_NE(read_file(dir + "/m.svg").find("<svg"), std::string::npos);
  const std::string report = read_file(dir + "/r.json");
  for (const char *key : {"triangles", "quality", "times", "share_in_range"})
    EXPECT_NE(report.find(key), std::string::npos) << key;
  // Progress went to stderr.
  EXPECT_NE(r.output.find("interior nodes"), std::string::npos);
}

TEST(Cli, QuietIsQuiet)
{
  const std::string dir = temp_dir();
  const CliRun      r   = afdmesh(examples + "unit_square.json --h 0.2 -q -o " + dir + "/q.msh");
  EXPECT_EQ(r.code, 0);
  EXPECT_TRUE(r.output.empty()) << r.output;
}

TEST(Cli, BadInputGivesAMessageAndExitCode1)
{
  const std::string dir = temp_dir();
  write_file(dir + "/bad.json", "{\"loops\": [{\"points\": [[0,0],[1,0]]}], \"h\": 0.1}");
  CliRun r = afdmesh(dir + "/bad.json -o " + dir + "/x.msh");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("bad.json"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("loop 0"), std::string::npos) << r.output;

  r = afdmesh(dir + "/does-not-exist.json");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("does-not-exist.json"), std::string::npos) << r.output;

  write_file(dir + "/sq.json", "{\"loops\": [{\"points\": [[0,0],[1,0],[1,1],[0,1]]}]}");
  r = afdmesh(dir + "/sq.json");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("--h"), std::string::npos) << r.output;

  r = afdmesh(dir + "/sq.json --h -1");
  EXPECT_EQ(r.code, 2) << r.output;

  r = afdmesh(dir + "/sq.json --h 0.1 -o " + dir + "/x.unknown");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find(".msh"), std::string::npos) << r.output;
}

TEST(Cli, ElementBudgetRefusesWithTheEstimateAndExitCode3)
{
  const CliRun r = afdmesh(examples + "unit_square.json --h 0.001 --max-elements 5000 -q");
  EXPECT_EQ(r.code, 3) << r.output;
  // The unit square at h = 0.001 asks for about 1 / (sqrt(3)/4 h^2) = 2.3 million
  // triangles: the estimate, the budget and the option are in the message.
  const auto at = r.output.find("asks for about ");
  ASSERT_NE(at, std::string::npos) << r.output;
  const long estimate = std::atol(r.output.c_str() + at + std::string("asks for about ").size());
  EXPECT_GT(estimate, 2'000'000) << r.output;
  EXPECT_LT(estimate, 2'700'000) << r.output;
  EXPECT_NE(r.output.find("budget of 5000"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("--max-elements"), std::string::npos) << r.output;
  // Within the budget the same input is meshed.
  const CliRun ok = afdmesh(examples + "unit_square.json --h 0.05 --max-elements 5000 -q --check");
  EXPECT_EQ(ok.code, 0) << ok.output;
}

TEST(Cli, JsonRepairKeyAndRepairFlag)
{
  const std::string dir = temp_dir();
  // A constraint ending on the interior of the bottom side (a T-junction).
  const std::string geometry =
      R"("loops": [{"points": [[0,0],[4,0],[4,4],[0,4]]}], "constraints": [{"points": [[2,2],[2,0]]}], "h": 0.5)";
  write_file(dir + "/t.json", "{" + geometry + "}");
  write_file(dir + "/t_repair.json", "{" + geometry + R"(, "options": {"repair": ["on-segment"]}})");
  CliRun r = afdmesh(dir + "/t.json -o " + dir + "/t.msh");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("(2, 0)"), std::string::npos) << r.output;
  r = afdmesh(dir + "/t_repair.json --check -o " + dir + "/t.msh");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("repaired: split segment 0 of loop 0"), std::string::npos) << r.output;
  r = afdmesh(dir + "/t.json --repair on-segment --check -o " + dir + "/t.msh");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("repaired: split segment 0 of loop 0"), std::string::npos) << r.output;
}

TEST(Cli, DensityFile)
{
  const std::string dir = temp_dir();
  write_file(dir + "/d.txt", "# x y h\n0 0 0.05\n1 0 0.2\n1 1 0.2\n0 1 0.2\n");
  const CliRun r =
      afdmesh(examples + "unit_square.json --density " + dir + "/d.txt --check -o " + dir + "/d.msh");
  EXPECT_EQ(r.code, 0) << r.output;
  // Every density point 1000 units away from the unit square: other units, refused.
  write_file(dir + "/far.txt", "1000 1000 0.1\n1001 1000 0.1\n");
  const CliRun far = afdmesh(examples + "unit_square.json --density " + dir + "/far.txt");
  EXPECT_EQ(far.code, 1) << far.output;
  EXPECT_NE(far.output.find("far.txt"), std::string::npos) << far.output;
  EXPECT_NE(far.output.find("density point 0 at (1000, 1000)"), std::string::npos) << far.output;
  write_file(dir + "/bad.txt", "0 0 0.05\n1 zero 0.2\n");
  const CliRun bad = afdmesh(examples + "unit_square.json --density " + dir + "/bad.txt");
  EXPECT_EQ(bad.code, 1) << bad.output;
  EXPECT_NE(bad.output.find(":2"), std::string::npos) << bad.output;
}

TEST(Cli, NumericOptionsStateTheirRule)
{
  // The rule as a person would state it, not CLI11's range up to the largest double.
  CliRun r = afdmesh(examples + "plate_two_holes.json --h -1");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("--h: must be > 0 (got -1)"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("179769"), std::string::npos) << r.output;
  r = afdmesh(examples + "unit_square.json --h 0.1 --n-nearest 0");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("--n-nearest: must be from 1 to 64 (got 0)"), std::string::npos) << r.output;
  r = afdmesh(examples + "unit_square.json --h 0.1 --smoothing-iterations -1");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("--smoothing-iterations: must be a whole number >= 0 (got -1)"), std::string::npos)
      << r.output;
  r = afdmesh(examples + "unit_square.json --h 0.1 --spacing 2");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("--spacing: must be between 0.3 and 0.99 (got 2)"), std::string::npos) << r.output;
  r = afdmesh(examples + "unit_square.json --h 0.1 --gap-budget -1");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("--gap-budget: must be a finite number >= 0 (got -1)"), std::string::npos)
      << r.output;
}

TEST(Cli, FrontMethodByName)
{
  CliRun r = afdmesh(examples + "unit_square.json --h 0.1 --front-method rebay");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("--front-method: rebay not in {advancing-front,frontal-delaunay}"),
            std::string::npos)
      << r.output;
  // The same input by each method: the frontal Delaunay nodes make the closer lattice.
  double mean[2] = {0, 0};
  for (int k = 0; k < 2; ++k)
    {
      const std::string report = temp_dir() + "/front_method.json";
      r                        = afdmesh(examples + "plate_two_holes.json --check --report " + report +
                                         (k == 1 ? " --front-method frontal-delaunay" : " --front-method advancing-front"));
      EXPECT_EQ(r.code, 0) << r.output;
      std::ifstream in(report);
      mean[k] = nlohmann::json::parse(in)["quality"]["f_T"]["mean"]["value"].get<double>();
    }
  EXPECT_LT(mean[1], 0.5 * mean[0]) << mean[1] << " against " << mean[0];
}

TEST(Cli, UnknownOutputExtensionIsRefusedBeforeAnythingIsWritten)
{
  const std::string dir = temp_dir() + "/ext";
  std::system(("rm -rf " + dir + " && mkdir -p " + dir).c_str());
  // The valid output comes first: it must not be written either.
  const CliRun r = afdmesh(examples + "unit_square.json --h 0.1 -q -o " + dir + "/good.msh -o " + dir +
                           "/bad.xyz --report " + dir + "/r.json");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("'.xyz'"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(".msh"), std::string::npos) << r.output;
  for (const char *name : {"/good.msh", "/bad.xyz", "/r.json"})
    EXPECT_FALSE(std::ifstream(dir + name).good()) << name;
}

TEST(Cli, MissingOutputDirectoryIsRefusedBeforeMeshing)
{
  const std::string dir = temp_dir() + "/dir";
  std::system(("rm -rf " + dir + " && mkdir -p " + dir).c_str());
  // The element budget would refuse this size field (exit 3): the path is checked first.
  const CliRun r = afdmesh(examples + "unit_square.json --h 0.001 --max-elements 10 -o " + dir +
                           "/m.msh -o " + dir + "/no/such/dir/m.vtu");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("no/such/dir' does not exist"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("interior nodes"), std::string::npos) << r.output; // no progress: nothing meshed
  EXPECT_FALSE(std::ifstream(dir + "/m.msh").good());
  // A report or analysis model into a missing directory too.
  const CliRun report = afdmesh(examples + "unit_square.json --h 0.1 --report " + dir + "/none/r.json");
  EXPECT_EQ(report.code, 1) << report.output;
  EXPECT_NE(report.output.find("none' does not exist"), std::string::npos) << report.output;
}

TEST(Cli, MissingDensityFileIsRefusedBeforeReadingTheInput)
{
  const std::string dir = temp_dir();
  write_file(dir + "/broken.json", "{ not json");
  const CliRun r = afdmesh(dir + "/broken.json --density " + dir + "/no-such-density.txt");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("no-such-density.txt"), std::string::npos) << r.output;
}

TEST(Cli, MaxMemoryStatesItsRule)
{
  for (const char *bad : {"-1", "abc", "8X", "1.5", "8GG", "''"})
    {
      const CliRun r = afdmesh(examples + "unit_square.json --h 0.1 -q --max-memory " + bad);
      EXPECT_EQ(r.code, 2) << bad << ": " << r.output;
      EXPECT_NE(
          r.output.find("--max-memory: must be a whole number of bytes >= 0 or a number with K, M, G or T"),
          std::string::npos)
          << r.output;
    }
  const std::string dir = temp_dir();
  for (const char *good : {"0", "8G", "1.5GiB", "500M", "2000000000"})
    {
      const CliRun r = afdmesh(examples + "unit_square.json --h 0.1 -q --check --max-memory " + good);
      EXPECT_EQ(r.code, 0) << good << ": " << r.output;
    }
  // 1 kB cannot hold even the program: refused with the estimate and the budget.
  const CliRun r = afdmesh(examples + "unit_square.json --h 0.1 --max-memory 1K -o " + dir + "/tiny.msh");
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("memory budget of 1 KiB"), std::string::npos) << r.output;
  EXPECT_FALSE(std::ifstream(dir + "/tiny.msh").good());
}

TEST(Cli, RequestTooLargeForMemoryIsRefusedAtOnce)
{
#ifdef AFD_UNDER_ASAN
  GTEST_SKIP() << "AddressSanitizer's shadow memory does not fit under ulimit -v";
#endif
  // 180 x 180 at h = 0.011 asks for about 180^2 / (sqrt(3)/4 h^2) = 6.2·10^8 triangles,
  // tens of gigabytes. The address space is limited to 8 GiB, so that a run that is not
  // refused fails soon instead of filling the machine.
  const std::string limited = "ulimit -v 8388608 && ";
  const std::string dir     = temp_dir();
  write_file(dir + "/big.json", R"({"loops": [{"points": [[0,0],[180,0],[180,180],[0,180]]}], "h": 0.011})");
  const auto   t0 = std::chrono::steady_clock::now();
  const CliRun r  = afdmesh("--max-memory 16G " + dir + "/big.json -o " + dir + "/big.msh", limited);
  const double s  = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_LT(s, 20.0) << r.output; // the boundary stages only (a run would take hours)
  const auto at = r.output.find("asks for about ");
  ASSERT_NE(at, std::string::npos) << r.output;
  const double n = std::atof(r.output.c_str() + at + std::string("asks for about ").size());
  EXPECT_GT(n, 5.5e8) << r.output;
  EXPECT_LT(n, 7e8) << r.output;
  EXPECT_GT(bytes_after(r.output, "need about "), 5e10) << r.output; // about 83 bytes a triangle
  EXPECT_NE(r.output.find("memory budget of 16 GiB"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("larger h"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("interior nodes"), std::string::npos) << r.output; // nothing meshed
  EXPECT_FALSE(std::ifstream(dir + "/big.msh").good());

  // By default the budget is the memory available: refused too where that is less.
  const afd::MeshEstimate e{6.2e8, 6.2e8, afd::estimate_peak_bytes(6.2e8, afd::MeshOptions{})};
  const std::size_t       available = afd::available_memory_bytes();
  if (available == 0 || static_cast<double>(available) > e.peak_bytes)
    GTEST_SKIP() << "this machine has " << available << " bytes available";
  const CliRun d = afdmesh("-q " + dir + "/big.json -o " + dir + "/big.msh", limited);
  EXPECT_EQ(d.code, 3) << d.output;
  EXPECT_NE(d.output.find("(--max-memory, by default the memory available)"), std::string::npos) << d.output;
}

TEST(Cli, PrintsTheEstimateAndItIsAboveTheMeasuredPeak)
{
#ifdef AFD_UNDER_ASAN
  GTEST_SKIP() << "AddressSanitizer roughly doubles the peak the estimate is for";
#endif
  // About 10^6 triangles written to .msh and .vtu: the printed estimate of the peak is
  // above the peak the run had, and not far above. Just above 10^6 expected, so that
  // the two parts of 5·10^5 are meshed at once on two threads: the larger peak at this
  // size (about 165 MB; 127 MB meshed whole, 92 MB with the parts one after the other).
  const std::string dir   = temp_dir();
  const auto [code, peak] = afdmesh_peak({examples + "unit_square.json", "--h", "0.00151", "--threads", "2",
                                          "-o", dir + "/p.msh", "-o", dir + "/p.vtu"},
                                         dir + "/p.log");
  const std::string log   = read_file(dir + "/p.log");
  ASSERT_EQ(code, 0) << log;
  const auto at = log.find("expected about ");
  ASSERT_NE(at, std::string::npos) << log;
  const double n = std::atof(log.c_str() + at + std::string("expected about ").size());
  // "1 million" or "999000"
  EXPECT_TRUE((n >= 0.95 && n <= 1.05) || (n >= 950'000 && n <= 1'050'000)) << log;
  const double estimate = bytes_after(log, "peak memory about ");
  EXPECT_GT(estimate, peak) << log;
  EXPECT_LT(estimate, 1.5 * peak) << log;
  // Progress on the way, when stderr is not a terminal a line per stage at least.
  // (In parts: the parts' own stages run inside "parts".)
  for (const char *stage : {"cuts", "parts", "quality", "done"})
    EXPECT_NE(log.find(stage), std::string::npos) << stage;
}
