// The checks every reader and writer shares: regular files only, NUL-free paths, atomic
// writes, CRC-32, the PCD layout check and the PNG/JPEG structure checks.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <stdexcept>
#include <string>

#include "io/file_bytes.hpp"
#include "io/image_check.hpp"
#include "io/pcd_header.hpp"

using namespace posemotion::io;
namespace fs = std::filesystem;

namespace {
std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("posemotion-file-checks-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

const std::string kHeader =
    "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ";
}  // namespace

TEST(FileBytes, Crc32MatchesTheStandardCheckValue) {
  // "123456789" -> 0xCBF43926 is the check value of CRC-32/ISO-HDLC.
  EXPECT_EQ(crc32("123456789", 9), 0xCBF43926u);
  EXPECT_EQ(crc32("56789", 5, crc32("1234", 4)), 0xCBF43926u);  // continues across pieces
}

TEST(FileBytes, ReadersRefuseDirectoriesMissingFilesAndNulBytes) {
  const fs::path dir = scratch("a-directory.pcd");
  fs::create_directories(dir);
  EXPECT_NE(message_of([&] { read_file_bytes(dir.string()); }).find("is a directory, not a file"), std::string::npos);
  EXPECT_NE(message_of([&] { read_file_bytes((dir / "missing").string()); }).find("no such file"), std::string::npos);
  EXPECT_NE(message_of([&] { read_file_bytes(std::string("a\0b", 3)); }).find("NUL byte at position 1"),
            std::string::npos);
  EXPECT_NE(message_of([&] { read_file_bytes(""); }).find("empty file name"), std::string::npos);
}

TEST(FileBytes, AtomicWriteReplacesTheWholeFileAndLeavesNoTemporary) {
  const fs::path path = scratch("atomic.bin");
  write_file_atomically(path.string(), std::string(1000, 'a'));
  write_file_atomically(path.string(), std::string("short"));
  EXPECT_EQ(read_file_bytes(path.string()), "short");
  for (const auto& entry : fs::directory_iterator(path.parent_path()))
    EXPECT_EQ(entry.path().string().find(".tmp-"), std::string::npos) << entry.path();
  EXPECT_THROW(write_file_atomically((path.parent_path() / "no-such-dir" / "x").string(), "x"), std::invalid_argument);
  EXPECT_THROW(write_file_atomically(path.parent_path().string(), "x"), std::invalid_argument);
}

TEST(PcdCheck, AcceptsConsistentFilesOfEveryEncoding) {
  const PcdHeader ascii = check_pcd(kHeader + "ascii\n0 0 0\n1 2 3\n", "a.pcd");
  EXPECT_EQ(ascii.points, 2u);
  EXPECT_EQ(ascii.point_bytes, 12u);
  const std::string binary = kHeader + "binary\n" + std::string(24, '\0');
  EXPECT_EQ(check_pcd(binary, "b.pcd").data_offset, binary.size() - 24);
}

TEST(PcdCheck, RefusesWhatWouldMakePclReadPastItsBuffer) {
  EXPECT_NE(message_of([] {
              check_pcd(kHeader + "binary\n" + std::string(23, '\0'), "b.pcd");
            }).find("the data needs 24 bytes after the header, the file has 23"),
            std::string::npos);
  EXPECT_NE(message_of([] { check_pcd("", "e.pcd"); }).find("empty file at byte 0"), std::string::npos);
  std::string sizes = kHeader + "ascii\n0 0 0\n1 2 3\n";
  sizes.replace(sizes.find("SIZE 4 4 4"), 10, "SIZE 4 4 5");
  EXPECT_NE(message_of([&] { check_pcd(sizes, "s.pcd"); }).find("SIZE of field 'z' is 5"), std::string::npos);
  std::string huge = kHeader + "ascii\n";
  huge.replace(huge.find("WIDTH 2"), 7, "WIDTH 99999999999");
  EXPECT_NE(message_of([&] { check_pcd(huge, "h.pcd", 1000); }).find("exceeds 1000"), std::string::npos);
}

TEST(ImageCheck, RefusesTruncatedJpegAndPngWithoutIend) {
  const std::string jpeg =
      std::string("\xFF\xD8\xFF\xE0", 4) + std::string(20, 'x') + std::string("\xFF\xDA", 2) + "scan";
  EXPECT_NE(message_of([&] { check_encoded_image(jpeg, "t.jpg"); }).find("truncated JPEG"), std::string::npos);
  EXPECT_NO_THROW(check_encoded_image(jpeg + std::string("\xFF\xD9", 2), "t.jpg"));
  const std::string png_signature("\x89PNG\r\n\x1a\n", 8);
  EXPECT_NE(message_of([&] { check_encoded_image(png_signature, "t.png"); }).find("no IEND chunk"), std::string::npos);
  EXPECT_NO_THROW(check_encoded_image("BM not checked", "t.bmp"));
}
