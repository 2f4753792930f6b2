#include <gtest/gtest.h>

#include <sys/stat.h>

#include <unistd.h>

#include <atomic>
#include <thread>
#include <vector>

#include "recal/core/error.hpp"
#include "recal/io/atomic_file.hpp"
#include "support/test_data.hpp"

namespace recal {
namespace {

namespace fs = std::filesystem;

std::size_t entries(const fs::path& dir) {
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    (void)e;
    ++n;
  }
  return n;
}

TEST(AtomicFile, CreatesAndReplaces) {
  testing::TempDir dir;
  write_file_atomically(dir / "a.txt", "first");
  EXPECT_EQ(testing::read_file(dir / "a.txt"), "first");
  write_file_atomically(dir / "a.txt", std::string(100000, 'x'), false);
  EXPECT_EQ(testing::read_file(dir / "a.txt").size(), 100000u);
  write_file_atomically(dir / "a.txt", "");
  EXPECT_EQ(testing::read_file(dir / "a.txt"), "");
  EXPECT_EQ(entries(dir.path()), 1u);  // no temporary left behind
}

TEST(AtomicFile, ConcurrentReadersSeeOnlyCompleteVersions) {
  testing::TempDir dir;
  const std::string a(200000, 'a'), b(300000, 'b');
  write_file_atomically(dir / "f", a, false);
  std::atomic<bool> stop{false};
  std::atomic<int> torn{0};
  std::thread reader([&] {
    while (!stop) {
      const std::string s = testing::read_file(dir / "f");
      if (s != a && s != b) ++torn;
    }
  });
  for (int i = 0; i < 50; ++i) write_file_atomically(dir / "f", i % 2 ? a : b, false);
  stop = true;
  reader.join();
  EXPECT_EQ(torn.load(), 0);
}

TEST(AtomicFile, FailuresAreRuntimeErrorsNamingTheFileAndLeaveTheOldContent) {
  testing::TempDir dir;
  write_file_atomically(dir / "keep.txt", "old");
  try {
    write_file_atomically(dir / "missing-folder" / "x.txt", "data");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kRuntime);
    EXPECT_NE(std::string(e.what()).find("x.txt"), std::string::npos);
  }
  if (::geteuid() != 0) {  // root ignores directory permissions
    fs::permissions(dir.path(), fs::perms::owner_read | fs::perms::owner_exec);
    EXPECT_THROW(write_file_atomically(dir / "keep.txt", "new"), Error);
    fs::permissions(dir.path(), fs::perms::owner_all);
    EXPECT_EQ(testing::read_file(dir / "keep.txt"), "old");
  }
  EXPECT_THROW(write_file_atomically(dir.path() / "", "x"), Error);
}

TEST(AtomicFile, AWriterInPiecesReplacesOnlyOnCommitAndOtherwiseLeavesTheOldContent) {
  testing::TempDir dir;
  write_file_atomically(dir / "model", "old");
  {
    AtomicFileWriter writer(dir / "model", false);
    writer.write("new ");
    writer.write(std::string(100000, 'x'));
    EXPECT_EQ(testing::read_file(dir / "model"), "old");  // not yet
  }  // abandoned, as when a save throws half way
  EXPECT_EQ(testing::read_file(dir / "model"), "old");
  EXPECT_EQ(entries(dir.path()), 1u);

  AtomicFileWriter writer(dir / "model", false);
  writer.write("new ");
  writer.write("content");
  writer.commit();
  EXPECT_EQ(testing::read_file(dir / "model"), "new content");
  EXPECT_EQ(entries(dir.path()), 1u);
  EXPECT_THROW(writer.write("more"), Error);
}

}  // namespace
}  // namespace recal
