#include "core/sha256.hpp"

#include <gtest/gtest.h>

#include <string>

#include "core/error.hpp"

namespace hilt {
namespace {

TEST(Sha256, NistVectors) {
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

TEST(Sha256, IncrementalEqualsOneShot) {
  std::string text(1000, 'x');
  for (std::size_t i = 0; i < text.size(); ++i) text[i] = static_cast<char>(i * 7);
  Sha256 pieces;
  for (std::size_t i = 0; i < text.size(); i += 13)
    pieces.update(std::string_view(text).substr(i, 13));
  EXPECT_EQ(pieces.hex_digest(), sha256_hex(text));
}

TEST(Sha256, ACopyIsTheHashSoFarAndTheOriginalRunsOn) {
  Sha256 running;
  running.update(std::string_view("abc"));
  Sha256 so_far = running;
  running.update(std::string_view("dbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"));
  EXPECT_EQ(so_far.hex_digest(), sha256_hex("abc"));
  EXPECT_EQ(running.hex_digest(),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

TEST(Sha256, MissingFileNamesThePath) {
  try {
    sha256_file_hex("/nonexistent/capture.rins");
    FAIL() << "no exception";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/capture.rins"), std::string::npos);
  }
}

}  // namespace
}  // namespace hilt
