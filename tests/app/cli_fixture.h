// A fresh folder per test for the tests that run the flocsim binary: build/<suite>/<test>/,
// emptied before the test and left behind after it for a look at what the commands wrote.
#pragma once

#include <cctype>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

namespace flocsim::test {

inline const std::string kFlocsimBinary = std::string(FLOCSIM_BINARY_DIR) + "/flocsim";

class CliFolderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = std::filesystem::path(FLOCSIM_BINARY_DIR) / folder_name(info->test_suite_name()) /
           info->name();
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  void write(const std::string& name, const std::string& text) const {
    std::ofstream(path(name)) << text;
  }
  std::filesystem::path dir_;

 private:
  // "SweepCli" -> "sweep_cli_test", as the test binaries are named.
  static std::string folder_name(const std::string& suite) {
    std::string name;
    for (char ch : suite) {
      if (std::isupper(static_cast<unsigned char>(ch)) && !name.empty()) name += '_';
      name += static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    }
    return name + "_test";
  }
};

}  // namespace flocsim::test
