#include "experiments/output_dir.h"

#include <fstream>

#include <gtest/gtest.h>

namespace torsomorph {
namespace {

namespace fs = std::filesystem;

fs::path fresh(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("torsomorph_output_dir_test_" + name);
  fs::remove_all(p);
  return p;
}

TEST(OutputDir, NothingAppearsUntilCommit) {
  const fs::path dest = fresh("a");
  {
    OutputDir out(dest);
    out.write("x.txt", "hello");
    EXPECT_FALSE(fs::exists(dest));
  }
  EXPECT_FALSE(fs::exists(dest)) << "abandoned output must not appear";
  for (const auto& e : fs::directory_iterator(dest.parent_path())) {
    EXPECT_EQ(e.path().filename().string().find(".torsomorph_output_dir_test_a.partial"), std::string::npos);
  }
}

TEST(OutputDir, CommitReplacesAnExistingFolder) {
  const fs::path dest = fresh("b");
  fs::create_directories(dest);
  std::ofstream(dest / "old.txt") << "old";
  OutputDir out(dest);
  out.write("sub/new.txt", "new");
  out.commit();
  EXPECT_TRUE(fs::exists(dest / "sub/new.txt"));
  EXPECT_FALSE(fs::exists(dest / "old.txt"));
  fs::remove_all(dest);
}

TEST(OutputDir, RefusesAFileAsDestination) {
  const fs::path dest = fresh("c");
  std::ofstream(dest) << "file";
  EXPECT_THROW(OutputDir{dest}, std::invalid_argument);
  fs::remove(dest);
}

}  // namespace
}  // namespace torsomorph
