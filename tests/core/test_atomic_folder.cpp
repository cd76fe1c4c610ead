// writeFolderAtomic (core/atomic_file.hpp): a folder appears or is replaced as a whole, a folder of
// other files is never replaced, a failed write leaves the old folder, and what killed writers
// left beside it is cleaned up. writeFileAtomic refuses a folder in a file's place.
#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>

#include "mfcalib/core/atomic_file.hpp"
#include "temp_dir_fixture.hpp"

namespace fs = std::filesystem;
using namespace mfcalib;

namespace {

class AtomicFolderTest : public test::TempDirTest {
 protected:
  AtomicFolderTest() : TempDirTest("atomic_folder") {}
  std::vector<std::string> entries(const fs::path& dir) const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  }
};

void writeCapture(const fs::path& dir, const std::string& tag) {
  writeTextAtomic(dir / "capture.yaml", "tag: " + tag + "\n");
  writeTextAtomic(dir / (tag + ".txt"), tag);
}

}  // namespace

TEST_F(AtomicFolderTest, AFreshFolderAppearsWholeAndAnExistingOneIsReplacedWhole) {
  const fs::path out = dir_ / "cap";
  writeFolderAtomic(out, "capture.yaml", [](const fs::path& tmp) {
    EXPECT_FALSE(fs::exists(tmp.parent_path() / "cap")) << "visible before it was complete";
    writeCapture(tmp, "old");
  });
  EXPECT_EQ(entries(out), (std::vector<std::string>{"capture.yaml", "old.txt"}));
  writeFolderAtomic(out, "capture.yaml", [&](const fs::path& tmp) {
    EXPECT_EQ(readText(out / "capture.yaml"), "tag: old\n") << "the old folder must stay whole while the new is written";
    writeCapture(tmp, "new");
  });
  EXPECT_EQ(entries(out), (std::vector<std::string>{"capture.yaml", "new.txt"}));  // nothing of the old run
  EXPECT_EQ(entries(dir_), std::vector<std::string>{"cap"});                          // no temporary left
}

TEST_F(AtomicFolderTest, AFailedWriteLeavesTheOldFolderAndNamesTheFinalPath) {
  const fs::path out = dir_ / "cap";
  writeFolderAtomic(out, "capture.yaml", [](const fs::path& tmp) { writeCapture(tmp, "old"); });
  try {
    writeFolderAtomic(out, "capture.yaml", [](const fs::path& tmp) {
      writeCapture(tmp, "new");
      throw Error(tmp / "cloud.pcd", "write failed (disk full?)");
    });
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), (out / "cloud.pcd").string() + ": write failed (disk full?)");
  }
  EXPECT_EQ(entries(out), (std::vector<std::string>{"capture.yaml", "old.txt"}));
  EXPECT_EQ(entries(dir_), std::vector<std::string>{"cap"});
}

TEST_F(AtomicFolderTest, AFolderOfOtherFilesIsNeverReplaced) {
  const fs::path mine = dir_ / "mine";
  fs::create_directories(mine);
  write("mine/thesis.tex", "years of work");
  bool called = false;
  expectOneLineError(mine, "other files", [&](const fs::path& d) {
    return writeFolderAtomic(d, "capture.yaml", [&](const fs::path&) { called = true; });
  });
  EXPECT_FALSE(called);
  EXPECT_EQ(entries(mine), std::vector<std::string>{"thesis.tex"});
  expectOneLineError(mine, "other files", [](const fs::path& d) { checkFolderReplaceable(d, "capture.yaml"); return 0; });
  // Not a folder, or no name to replace.
  expectOneLineError(write("file", "x"), "not a folder", [](const fs::path& d) { checkFolderReplaceable(d, "m"); return 0; });
  EXPECT_THROW(checkFolderReplaceable(".", "capture.yaml"), Error);
  EXPECT_THROW(checkFolderReplaceable(dir_ / "..", "capture.yaml"), Error);
  // An empty folder may be filled.
  fs::create_directories(dir_ / "empty");
  EXPECT_NO_THROW(checkFolderReplaceable(dir_ / "empty", "capture.yaml"));
}

TEST_F(AtomicFolderTest, ALinkToAFolderReplacesTheFolderItLeadsTo) {
  writeFolderAtomic(dir_ / "real", "capture.yaml", [](const fs::path& tmp) { writeCapture(tmp, "old"); });
  fs::create_symlink("real", dir_ / "link");
  EXPECT_EQ(writeFolderAtomic(dir_ / "link", "capture.yaml", [](const fs::path& tmp) { writeCapture(tmp, "new"); }),
            fs::canonical(dir_ / "real"));
  EXPECT_TRUE(fs::is_symlink(dir_ / "link"));
  EXPECT_EQ(entries(dir_ / "real"), (std::vector<std::string>{"capture.yaml", "new.txt"}));
}

TEST_F(AtomicFolderTest, WhatKilledWritersLeftIsRemovedAndALiveWritersIsKept) {
  // A pid that does not exist (beyond pid_max) and one that does (our parent).
  const std::string dead = ".cap.partial-2147483646-0", old = ".cap.old-2147483646-3",
                    live = ".cap.partial-" + std::to_string(::getppid()) + "-0";
  for (const auto& d : {dead, old, live}) fs::create_directories(dir_ / d / "sub");
  write(".cap.partial-2147483646-0/sub/cloud.pcd", "half");
  writeFolderAtomic(dir_ / "cap", "capture.yaml", [](const fs::path& tmp) { writeCapture(tmp, "new"); });
  EXPECT_FALSE(fs::exists(dir_ / dead));
  EXPECT_FALSE(fs::exists(dir_ / old));
  EXPECT_TRUE(fs::exists(dir_ / live)) << "another writer's folder, still being written";
}

TEST_F(AtomicFolderTest, AFileIsNotWrittenInAFoldersPlace) {
  fs::create_directories(dir_ / "scene.glb");
  expectOneLineError(dir_ / "scene.glb", "is a folder", [](const fs::path& f) { writeTextAtomic(f, "x"); return 0; });
  EXPECT_TRUE(fs::is_directory(dir_ / "scene.glb"));
}

// A bare file name (`mfcalib bench --json bench.json`) has no parent folder to create: the file
// lands in the working directory.
TEST_F(AtomicFolderTest, AFileNamedWithoutAFolderIsWrittenInTheWorkingDirectory) {
  const fs::path before = fs::current_path();
  fs::current_path(dir_);
  EXPECT_NO_THROW(writeTextAtomic("bench.json", "{}"));
  fs::current_path(before);
  std::ifstream in(dir_ / "bench.json");
  std::string text;
  std::getline(in, text);
  EXPECT_EQ(text, "{}");
}
