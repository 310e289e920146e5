#include "sacrwb/core/data_path.h"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "sacrwb/core/config.h"
#include "sacrwb/core/error.h"

namespace sacrwb {
namespace {
namespace fs = std::filesystem;

// SACRWB_DATA_PATH set for one test, and put back as it was after it.
class DataPathTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (const char* old = std::getenv(kDataPathVariable)) saved_ = old, had_ = true;
    // ctest runs each test as its own process at once with the others: one folder each.
    root_ = fs::path(::testing::TempDir()) / "data_path" /
            ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(root_);
    fs::create_directories(root_ / "first" / "models" / "mine");
    fs::create_directories(root_ / "second" / "configs");
    std::ofstream(root_ / "first" / "models" / "mine" / "config.toml") << "\n";
    std::ofstream(root_ / "second" / "configs" / "tiny.toml") << "[inner]\nrate = 0.25\n";
    fs::create_directories(root_ / "second" / "models" / "mine");  // the first folder's wins
    const std::string folders = (root_ / "first").string() + ":" + (root_ / "second").string();
    ASSERT_EQ(::setenv(kDataPathVariable, folders.c_str(), 1), 0);
  }
  void TearDown() override {
    if (had_)
      ::setenv(kDataPathVariable, saved_.c_str(), 1);
    else
      ::unsetenv(kDataPathVariable);
  }
  fs::path root_;
  std::string saved_;
  bool had_ = false;
};

TEST_F(DataPathTest, ARelativePathMissingHereIsFoundInTheFirstFolderThatHoldsIt) {
  const auto path = data_search_path();
  ASSERT_GE(path.size(), 2u);
  EXPECT_EQ(path[0], (root_ / "first").string());
  EXPECT_EQ(path[1], (root_ / "second").string());
  EXPECT_EQ(find_data("models/mine"), (root_ / "first" / "models" / "mine").string());
  EXPECT_EQ(find_data("configs/tiny.toml"), (root_ / "second" / "configs" / "tiny.toml").string());
  // Missing everywhere, absolute, or present from the working directory: as given.
  EXPECT_EQ(find_data("models/none-such"), "models/none-such");
  EXPECT_EQ(find_data("/no/such/abs"), "/no/such/abs");
  const fs::path here = root_ / "first";
  EXPECT_EQ(find_data(here.string()), here.string());
}

TEST_F(DataPathTest, TheNoteOfAMissingPathNamesEveryFolderSearched) {
  const std::string note = data_search_note("models/none-such");
  EXPECT_NE(note.find("the working directory"), std::string::npos) << note;
  EXPECT_NE(note.find((root_ / "first").string()), std::string::npos) << note;
  EXPECT_NE(note.find((root_ / "second").string()), std::string::npos) << note;
  EXPECT_EQ(data_search_note("/abs/path"), "");
}

struct Tiny {
  double rate = 0.5;
  void visit(config::Visitor& v) {
    v.begin_section("inner", "");
    v.real("rate", rate, 0.0, 1.0, "A rate.");
    v.end_section();
  }
};

TEST_F(DataPathTest, AConfigFileIsReadFromTheSearchPathAndAMissingOneSaysWhereItLooked) {
  Tiny t;
  config::load_toml_file("configs/tiny.toml", [&](config::Visitor& v) { t.visit(v); });
  EXPECT_DOUBLE_EQ(t.rate, 0.25);
  try {
    config::load_toml_file("configs/none-such.toml", [&](config::Visitor& v) { t.visit(v); });
    FAIL() << "a missing config loaded";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find((root_ / "second").string()), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace sacrwb
