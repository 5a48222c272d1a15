// The bad-input corpus (tests/data/bad/) as the loader and CLI tests read it.
#pragma once

#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace kpmp::test {

/// Every *.yaml file in a folder, sorted so test order is stable.
inline std::vector<std::string> yamlFiles(const std::string& dir) {
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    if (entry.path().extension() == ".yaml") files.push_back(entry.path().string());
  std::sort(files.begin(), files.end());
  return files;
}

/// One row of tests/data/bad/EXPECTED.tsv: the line and key a bad file's error must name.
struct Expected {
  std::string file;
  int line = 0;
  std::string key;
};

inline std::vector<Expected> readManifest() {
  std::ifstream in(std::string(KPMP_SOURCE_DIR) + "/tests/data/bad/EXPECTED.tsv");
  REQUIRE(in);
  std::vector<Expected> out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    Expected e;
    std::string number;
    std::getline(fields, e.file, '\t');
    std::getline(fields, number, '\t');
    std::getline(fields, e.key);
    e.line = std::stoi(number);
    out.push_back(e);
  }
  return out;
}

}  // namespace kpmp::test
