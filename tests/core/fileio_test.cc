#include "g2p/core/fileio.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include "g2p/core/canvas.h"
#include "g2p/core/error.h"
#include "g2p_test_support.h"

namespace g2p {
namespace {
namespace fs = std::filesystem;

TEST(FileIo, AtomicWriteCreatesFoldersAndLeavesNoTemporary) {
  const fs::path dir = fs::temp_directory_path() / "g2p_fileio_test" / "a" / "b";
  fs::remove_all(dir.parent_path().parent_path());
  const std::string path = (dir / "out.txt").string();
  WriteFileAtomic(path, "hello");
  EXPECT_EQ(ReadFile(path), "hello");
  EXPECT_FALSE(fs::exists(TempPathFor(path)));
}

TEST(FileIo, FailedWriterKeepsThePreviousFile) {
  const std::string path = (fs::temp_directory_path() / "g2p_fileio_keep.txt").string();
  WriteFileAtomic(path, "old");
  EXPECT_THROW(WriteAtomically(path,
                               [](const std::string& tmp) {
                                 WriteFileAtomic(tmp, "partial");
                                 Fail("writer failed");
                               }),
               Error);
  EXPECT_EQ(ReadFile(path), "old");
  EXPECT_FALSE(fs::exists(TempPathFor(path)));
}

// a full disk: one error naming the file and the cause, the previous file intact, no temporary
// (a PNG too: it is encoded in memory and written the same way)
TEST(FileIo, AFullDiskIsAnErrorThatKeepsThePreviousFile) {
  test_support::SmallTmpfs tmpfs(5);
  if (!tmpfs.ok()) GTEST_SKIP() << tmpfs.why();
  const std::string path = tmpfs.dir() + "/summary.json", png = tmpfs.dir() + "/figure.png";
  WriteFileAtomic(path, "old");
  WritePng(png, Image(8, 8, 3, 7));
  const std::string old_png = ReadFile(png);
  tmpfs.FillLeaving(0);
  std::string e = "<no error>";
  try {
    WriteFileAtomic(path, std::string(1 << 20, 'x'));
  } catch (const Error& err) {
    e = err.what();
  }
  EXPECT_EQ(e, "cannot write '" + path + "': No space left on device");
  e = "<no error>";
  Image noise(256, 256, 3);
  std::mt19937 bits(1);  // noise does not compress: about 200 KB of PNG
  for (auto& p : noise.pixels) p = uint8_t(bits());
  try {
    WritePng(png, noise);
  } catch (const Error& err) {
    e = err.what();
  }
  EXPECT_EQ(e, "cannot write '" + png + "': No space left on device");
  EXPECT_EQ(ReadFile(path), "old");
  EXPECT_TRUE(ReadFile(png) == old_png);
  EXPECT_EQ(test_support::SmallTmpfs::Temporaries(tmpfs.dir()), std::vector<std::string>{});
}

TEST(FileIo, MissingFileErrorNamesPath) {
  try {
    ReadFile("/nonexistent/dir/file.bin");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/file.bin"), std::string::npos);
  }
}

}  // namespace
}  // namespace g2p
