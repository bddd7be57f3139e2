#include "g2p/core/fileio.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "g2p/core/error.h"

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
