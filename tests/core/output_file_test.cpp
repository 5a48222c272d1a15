#include <catch2/catch.hpp>

#include <unistd.h>

#include <filesystem>
#include <functional>
#include <fstream>
#include <sstream>

#include "core/error.h"
#include "core/output_file.h"

using namespace kpmp;
namespace fs = std::filesystem;

namespace {
std::string readAll(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string keyOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.diagnostics().front().key;
  }
  return "(no error)";
}
}  // namespace

TEST_CASE("an output file is replaced whole, and never over a directory or a device", "[output]") {
  const fs::path dir = fs::temp_directory_path() / ("kpmp_output_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string file = (dir / "out.json").string();
  writeFileAtomically(file, "first");
  writeFileAtomically(file, "second");
  CHECK(readAll(file) == "second");
  std::size_t entries = 0;
  for (const auto& e : fs::directory_iterator(dir)) entries += e.is_regular_file() ? 1 : 0;
  CHECK(entries == 1);  // no temporary left behind
  // Refused before anything is written, naming the option that gave the path.
  CHECK(keyOf([&] { requireWritableFile(dir.string(), "--out"); }) == "--out");
  CHECK(keyOf([&] { requireWritableFile((dir / "missing" / "x.json").string(), "--out"); }) == "--out");
  CHECK(keyOf([&] { writeFileAtomically("/dev/null", "x", "--out"); }) == "--out");
  CHECK(fs::is_character_file("/dev/null"));  // still the device
  const fs::path link = dir / "link.json";
  fs::create_symlink(file, link);
  CHECK(keyOf([&] { requireWritableFile(link.string(), "--out"); }) == "--out");
  CHECK(keyOf([&] { requireWritableFile(file, "--out"); }) == "(no error)");
  fs::remove_all(dir);
}

TEST_CASE("an output the file system would refuse is found before anything runs", "[output]") {
  // access() says yes to root in /proc, and misses a name too long for the file system: a plan
  // was refused only when written, after the whole planning time, naming its temporary file.
  auto diagnostic = [](const std::string& path) {
    try {
      requireWritableFile(path, "--out");
    } catch (const Error& e) {
      return e.diagnostics().front();
    }
    return Diagnostic{};
  };
  const fs::path dir = fs::temp_directory_path() / ("kpmp_output_fs_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string tooLong = (dir / (std::string(300, 'x') + ".json")).string();
  for (const std::string& path : {std::string("/proc/kpmp_plan.json"), tooLong}) {
    INFO(path);
    const Diagnostic d = diagnostic(path);
    CHECK(d.key == "--out");
    CHECK(d.file == path);
    // (Not root: access() already refuses /proc.)
    CHECK_THAT(d.message, Catch::Contains("cannot create a file in") || Catch::Contains("is not writable"));
  }
  CHECK_THAT(diagnostic(tooLong).message, Catch::Contains("File name too long"));
  // A path through a regular file says so.
  std::ofstream(dir / "afile") << "x";
  CHECK_THAT(diagnostic((dir / "afile" / "x.json").string()).message, Catch::Contains("is not a directory"));
  // The check leaves nothing behind.
  CHECK(diagnostic((dir / "fine.json").string()).key.empty());
  std::size_t entries = 0;
  for (const auto& e : fs::directory_iterator(dir)) entries += e.is_regular_file() ? 1 : 0;
  CHECK(entries == 1);  // afile
  fs::remove_all(dir);
}

TEST_CASE("an output that is one of the command's input files is refused", "[output]") {
  const fs::path dir = fs::temp_directory_path() / ("kpmp_output_inputs_" + std::to_string(::getpid()));
  fs::create_directories(dir / "sub");
  const std::string input = (dir / "run.yaml").string();
  std::ofstream(input) << "scene: x\n";
  const std::vector<InputFile> inputs = {{"the run file", input}, {"the scene file", ""}};
  // The same file under another spelling, through a symlinked directory, or as a hard link.
  CHECK(keyOf([&] { requireNotAnInput(input, "--out", inputs); }) == "--out");
  CHECK(keyOf([&] { requireNotAnInput((dir / "sub" / ".." / "run.yaml").string(), "--out", inputs); }) == "--out");
  fs::create_directory_symlink(dir, dir / "alias");
  CHECK(keyOf([&] { requireNotAnInput((dir / "alias" / "run.yaml").string(), "--out", inputs); }) == "--out");
  fs::create_hard_link(input, dir / "hard.yaml");
  CHECK(keyOf([&] { requireNotAnInput((dir / "hard.yaml").string(), "--out", inputs); }) == "--out");
  try {
    requireNotAnInput(input, "--out", inputs);
  } catch (const Error& e) {
    CHECK(e.diagnostics().front().file == input);
    CHECK(e.diagnostics().front().message.find("the run file") != std::string::npos);
  }
  // Another file, or one that does not exist yet, is fine.
  std::ofstream((dir / "other.json").string()) << "{}";
  CHECK(keyOf([&] { requireNotAnInput((dir / "other.json").string(), "--out", inputs); }) == "(no error)");
  CHECK(keyOf([&] { requireNotAnInput((dir / "new.json").string(), "--out", inputs); }) == "(no error)");
  CHECK(readAll(input) == "scene: x\n");
  fs::remove_all(dir);
}
